// Shared helpers of the kinematics tests: random poses within the limits.
#pragma once

#include <random>

#include "mannequin/body/body.h"

namespace mannequin::kinematics::testing {

// How many trials a randomised property test runs: all of them in optimised
// builds; a tenth in unoptimised (sanitizer) builds, which run about 100x
// slower and are there to find memory errors, not to measure rates.
inline int trials(int count) {
#ifdef NDEBUG
  return count;
#else
  return count / 10 > 0 ? count / 10 : 1;
#endif
}

// A rotation of joint j drawn uniformly over its anatomical box (flexion,
// abduction, twist) and rejected until it lies inside the swing region.
inline Eigen::Quaterniond randomJointRotation(int joint, std::mt19937_64& rng) {
  const body::JointRange& r = body::jointRange(joint);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  if (!r.limited) {
    // Uniform random rotation (Shoemake).
    const double u1 = unit(rng), u2 = unit(rng), u3 = unit(rng);
    const double a = std::sqrt(1 - u1), b = std::sqrt(u1);
    return Eigen::Quaterniond(a * std::sin(2 * M_PI * u2), a * std::cos(2 * M_PI * u2),
                              b * std::sin(2 * M_PI * u3), b * std::cos(2 * M_PI * u3));
  }
  auto lerp = [&](double lo, double hi) { return lo + (hi - lo) * unit(rng); };
  for (;;) {
    body::AnatomicalAngles angles;
    angles.flexion = lerp(r.min_flexion, r.max_flexion);
    angles.abduction = lerp(r.min_abduction, r.max_abduction);
    angles.twist = lerp(r.min_twist, r.max_twist);
    const Eigen::Quaterniond q = body::fromAnatomical(joint, angles);
    if (body::jointWithinLimits(joint, q, 1e-9)) return q;
  }
}

// Every joint random within its limits; the pelvis orientation random if
// `random_root`, else upright; translation as given.
inline body::Pose randomPose(std::mt19937_64& rng, bool random_root = false,
                             const Eigen::Vector3d& translation = Eigen::Vector3d::Zero()) {
  body::Pose pose;
  for (int j = 1; j < body::kJointCount; ++j) pose.rotation[j] = randomJointRotation(j, rng);
  if (random_root) pose.rotation[0] = randomJointRotation(0, rng);
  pose.translation = translation;
  return pose;
}

}  // namespace mannequin::kinematics::testing
