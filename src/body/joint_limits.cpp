#include "mannequin/body/joint_limits.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "mannequin/core/error.h"

namespace mannequin::body {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct JointSpec {
  Eigen::Vector3d a1, a2, t;
  bool limited;
  double min_f, max_f, min_a, max_a, min_t, max_t;  // degrees
  AnatomicalNames names;
};

const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(),
                      Z = Eigen::Vector3d::UnitZ();

// Authored for the left and centre joints from the range-of-motion tables
// (docs/joints.md). Ranges are relative to the T-pose rest.
JointSpec leftOrCentreSpec(int joint) {
  const AnatomicalNames trunk{"flexion", "lateral", "twist"};
  switch (joint) {
    case kPelvis: return {X, -Z, Y, false, 0, 0, 0, 0, 0, 0, trunk};
    case kSpine1: return {X, -Z, Y, true, -10, 30, -12, 12, -10, 10, trunk};
    case kSpine2: return {X, -Z, Y, true, -8, 25, -12, 12, -15, 15, trunk};
    case kSpine3: return {X, -Z, Y, true, -7, 25, -11, 11, -20, 20, trunk};
    case kNeck: return {X, -Z, Y, true, -25, 25, -25, 25, -35, 35, trunk};
    case kHead: return {X, -Z, Y, true, -20, 20, -20, 20, -35, 35, trunk};
    case kLeftCollar:
      return {Z, -Y, X, true, -10, 30, -15, 20, -10, 10, {"elevation", "protraction", "twist"}};
    case kLeftShoulder:
      return {-Y, Z, -X, true, -75, 135, -100, 95, -70, 90, {"flexion", "elevation", "twist"}};
    case kLeftElbow: return {-Y, Z, X, true, 0, 150, 0, 0, 0, 0, {"flexion", "", ""}};
    case kLeftWrist:
      return {-Z, -Y, -X, true, -70, 80, -30, 20, -80, 80, {"flexion", "deviation", "twist"}};
    case kLeftHand: return {-Z, -Y, -X, true, -15, 90, 0, 0, 0, 0, {"flexion", "", ""}};
    case kLeftHip:
      return {-X, Z, -Y, true, -25, 125, -30, 50, -45, 45, {"flexion", "abduction", "twist"}};
    case kLeftKnee: return {X, Z, -Y, true, 0, 150, 0, 0, 0, 0, {"flexion", "", ""}};
    case kLeftAnkle:
      return {X, Y, -Z, true, -25, 50, -20, 20, -15, 35, {"flexion", "abduction", "twist"}};
    case kLeftFoot: return {X, Y, Z, true, -40, 30, 0, 0, 0, 0, {"flexion", "", ""}};
    default: MANNEQUIN_CHECK(false && "not a left or centre joint");
  }
  return {};
}

struct Tables {
  JointArray<JointAxes> axes;
  JointArray<JointRange> ranges;
  JointArray<AnatomicalNames> names;
  Tables() {
    for (int j = 0; j < kJointCount; ++j) {
      const bool right = jointSide(j) == Side::kRight;
      const JointSpec s = leftOrCentreSpec(right ? mirroredJoint(j) : j);
      // Mirror of a rotation by angle about axis u is the same angle about -M u, M = diag(-1,1,1).
      auto mirror = [&](const Eigen::Vector3d& u) {
        return right ? Eigen::Vector3d(u.x(), -u.y(), -u.z()) : u;
      };
      axes[j] = {mirror(s.a1), mirror(s.a2), mirror(s.t)};
      JointRange& r = ranges[j];
      r.limited = s.limited;
      r.min_flexion = s.min_f * kDeg;
      r.max_flexion = s.max_f * kDeg;
      r.min_abduction = s.min_a * kDeg;
      r.max_abduction = s.max_a * kDeg;
      r.min_twist = s.min_t * kDeg;
      r.max_twist = s.max_t * kDeg;
      names[j] = s.names;
    }
  }
};

const Tables& tables() {
  static const Tables t;
  return t;
}

// Semi-axes of the swing region in the quadrant of (f, a).
void quadrantSemiAxes(const JointRange& r, double f, double a, double* F, double* A) {
  *F = f >= 0 ? r.max_flexion : -r.min_flexion;
  *A = a >= 0 ? r.max_abduction : -r.min_abduction;
}

bool swingInside(const JointRange& r, double f, double a, double tol) {
  double F, A;
  quadrantSemiAxes(r, f, a, &F, &A);
  // A zero range (hinges, one-sided ranges at 0) is a segment, not an ellipse.
  if (F <= 0 || A <= 0) return std::abs(f) <= F + tol && std::abs(a) <= A + tol;
  F += tol;
  A += tol;
  if (std::abs(f) > F || std::abs(a) > A) return false;
  return std::pow(std::abs(f) / F, r.exponent) + std::pow(std::abs(a) / A, r.exponent) <= 1.0;
}

// Nearest point of the superellipse |x/F|^p + |y/A|^p = 1 (first quadrant) to (px, py).
void projectToSuperellipse(double F, double A, double p, double px, double py, double* qx,
                           double* qy) {
  auto point = [&](double theta, double* x, double* y) {
    *x = F * std::pow(std::cos(theta), 2.0 / p);
    *y = A * std::pow(std::sin(theta), 2.0 / p);
  };
  auto dist2 = [&](double theta) {
    double x, y;
    point(theta, &x, &y);
    return (x - px) * (x - px) + (y - py) * (y - py);
  };
  constexpr int kGrid = 32;
  const double half_pi = std::numbers::pi / 2;
  int best = 0;
  double best_d = dist2(0.0);
  for (int i = 1; i <= kGrid; ++i) {
    const double d = dist2(half_pi * i / kGrid);
    if (d < best_d) best_d = d, best = i;
  }
  double lo = half_pi * std::max(0, best - 1) / kGrid, hi = half_pi * std::min(kGrid, best + 1) / kGrid;
  const double g = (std::sqrt(5.0) - 1) / 2;
  double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
  double d1 = dist2(x1), d2 = dist2(x2);
  for (int it = 0; it < 60; ++it) {
    if (d1 < d2) {
      hi = x2, x2 = x1, d2 = d1, x1 = hi - g * (hi - lo), d1 = dist2(x1);
    } else {
      lo = x1, x1 = x2, d1 = d2, x2 = lo + g * (hi - lo), d2 = dist2(x2);
    }
  }
  point(0.5 * (lo + hi), qx, qy);
}

void clampSwing(const JointRange& r, double* f, double* a) {
  double F, A;
  quadrantSemiAxes(r, *f, *a, &F, &A);
  if (F <= 0 && A <= 0) {
    *f = *a = 0;
  } else if (F <= 0) {
    *f = 0;
    *a = std::clamp(*a, r.min_abduction, r.max_abduction);
  } else if (A <= 0) {
    *a = 0;
    *f = std::clamp(*f, r.min_flexion, r.max_flexion);
  } else if (!swingInside(r, *f, *a, 0.0)) {
    double qx, qy;
    projectToSuperellipse(F, A, r.exponent, std::abs(*f), std::abs(*a), &qx, &qy);
    *f = std::copysign(qx, *f);
    *a = std::copysign(qy, *a);
  }
}

}  // namespace

const JointAxes& jointAxes(int joint) { return tables().axes.at(joint); }
const JointRange& jointRange(int joint) { return tables().ranges.at(joint); }
AnatomicalNames anatomicalNames(int joint) { return tables().names.at(joint); }

AnatomicalAngles toAnatomical(int joint, const Eigen::Quaterniond& rotation) {
  const JointAxes& ax = jointAxes(joint);
  Eigen::Quaterniond q = rotation.normalized();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const double along = q.vec().dot(ax.twist_axis);
  AnatomicalAngles out;
  Eigen::Quaterniond twist = Eigen::Quaterniond::Identity();
  if (std::hypot(along, q.w()) > 1e-12) {
    out.twist = 2.0 * std::atan2(along, q.w());
    twist = Eigen::Quaterniond(Eigen::AngleAxisd(out.twist, ax.twist_axis));
  }
  const Eigen::Vector3d swing = quaternionToAxisAngle(q * twist.conjugate());
  out.flexion = swing.dot(ax.flexion_axis);
  out.abduction = swing.dot(ax.abduction_axis);
  return out;
}

Eigen::Quaterniond fromAnatomical(int joint, const AnatomicalAngles& angles) {
  const JointAxes& ax = jointAxes(joint);
  const Eigen::Quaterniond swing =
      axisAngleToQuaternion(angles.flexion * ax.flexion_axis + angles.abduction * ax.abduction_axis);
  return swing * Eigen::Quaterniond(Eigen::AngleAxisd(angles.twist, ax.twist_axis));
}

bool jointWithinLimits(int joint, const Eigen::Quaterniond& rotation, double tolerance) {
  const JointRange& r = jointRange(joint);
  if (!r.limited) return true;
  const AnatomicalAngles a = toAnatomical(joint, rotation);
  return a.twist >= r.min_twist - tolerance && a.twist <= r.max_twist + tolerance &&
         swingInside(r, a.flexion, a.abduction, tolerance);
}

bool withinLimits(const Pose& pose, double tolerance) {
  for (int j = 0; j < kJointCount; ++j) {
    if (!jointWithinLimits(j, pose.rotation[j], tolerance)) return false;
  }
  return true;
}

std::vector<std::string> limitViolations(const Pose& pose, double tolerance) {
  std::vector<std::string> out;
  for (int j = 0; j < kJointCount; ++j) {
    if (jointWithinLimits(j, pose.rotation[j], tolerance)) continue;
    const AnatomicalAngles a = toAnatomical(j, pose.rotation[j]);
    const JointRange& r = jointRange(j);
    const AnatomicalNames n = anatomicalNames(j);
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "%s: %s %.1f deg [%.0f, %.0f], %s %.1f deg [%.0f, %.0f], twist %.1f deg [%.0f, %.0f]",
                  std::string(jointName(j)).c_str(), std::string(n.flexion).c_str(),
                  a.flexion / kDeg, r.min_flexion / kDeg, r.max_flexion / kDeg,
                  n.abduction.empty() ? "abduction" : std::string(n.abduction).c_str(),
                  a.abduction / kDeg, r.min_abduction / kDeg, r.max_abduction / kDeg,
                  a.twist / kDeg, r.min_twist / kDeg, r.max_twist / kDeg);
    out.emplace_back(buf);
  }
  return out;
}

Eigen::Quaterniond clampJointToLimits(int joint, const Eigen::Quaterniond& rotation) {
  const JointRange& r = jointRange(joint);
  if (!r.limited || jointWithinLimits(joint, rotation, 1e-9)) return rotation;
  AnatomicalAngles a = toAnatomical(joint, rotation);
  a.twist = std::clamp(a.twist, r.min_twist, r.max_twist);
  clampSwing(r, &a.flexion, &a.abduction);
  return fromAnatomical(joint, a);
}

Pose clampToLimits(const Pose& pose) {
  Pose out = pose;
  for (int j = 0; j < kJointCount; ++j) out.rotation[j] = clampJointToLimits(j, pose.rotation[j]);
  return out;
}

}  // namespace mannequin::body
