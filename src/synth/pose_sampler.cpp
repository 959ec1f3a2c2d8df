#include "mannequin/synth/pose_sampler.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <numbers>

#include "mannequin/core/error.h"

namespace mannequin::synth {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

bool isTrunk(int j) {
  return j == body::kSpine1 || j == body::kSpine2 || j == body::kSpine3 || j == body::kNeck ||
         j == body::kHead;
}

// Bones whose primitives may touch: the same bone, parent and child, the
// trunk pieces among themselves, and the hips with the lower trunk.
bool adjacentBones(int a, int b) {
  if (a == b || body::jointParent(a) == b || body::jointParent(b) == a) return true;
  auto trunk = [](int j) { return j == body::kPelvis || j == body::kSpine1 || j == body::kSpine2 || j == body::kSpine3 || j == body::kNeck; };
  if (trunk(a) && trunk(b)) return true;
  auto hip = [](int j) { return j == body::kLeftHip || j == body::kRightHip; };
  return (hip(a) && b == body::kSpine1) || (hip(b) && a == body::kSpine1);
}

body::Pose perturb(const body::Pose& pose, const PoseSamplerOptions& o, std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  body::Pose out = pose;
  for (int j = 1; j < body::kJointCount; ++j) {
    const double sigma = (isTrunk(j) ? o.spine_sigma_deg : o.perturb_sigma_deg) * kDeg;
    body::AnatomicalAngles a = body::toAnatomical(j, pose.rotation[j]);
    a.flexion += sigma * normal(rng);
    a.abduction += sigma * normal(rng);
    a.twist += 0.6 * sigma * normal(rng);
    out.rotation[j] = body::clampJointToLimits(j, body::fromAnatomical(j, a));
  }
  return out;
}

body::Pose uniformPose(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  body::Pose pose;
  for (int j = 1; j < body::kJointCount; ++j) {
    const body::JointRange& r = body::jointRange(j);
    for (int attempt = 0; attempt < 20; ++attempt) {
      const body::AnatomicalAngles a{r.min_flexion + unit(rng) * (r.max_flexion - r.min_flexion),
                                     r.min_abduction + unit(rng) * (r.max_abduction - r.min_abduction),
                                     r.min_twist + unit(rng) * (r.max_twist - r.min_twist)};
      pose.rotation[j] = body::fromAnatomical(j, a);
      if (body::jointWithinLimits(j, pose.rotation[j])) break;
      pose.rotation[j] = body::clampJointToLimits(j, pose.rotation[j]);
    }
  }
  return pose;
}

body::BodyShape sampleShape(double sigma, std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  auto factor = [&](double lo, double hi) { return std::clamp(1.0 + sigma * normal(rng), lo, hi); };
  body::BodyShape s;
  s.stature = std::clamp(1.75 * (1.0 + sigma * normal(rng)), 1.55, 1.95);
  s.arm_length = factor(0.9, 1.1);
  s.leg_length = factor(0.9, 1.1);
  s.shoulder_width = factor(0.9, 1.1);
  s.hip_width = factor(0.9, 1.1);
  s.head_size = factor(0.9, 1.1);
  s.girth = std::clamp(1.0 + 2 * sigma * normal(rng), 0.85, 1.25);
  return s;
}

}  // namespace

bool PoseSamplerOptions::isValid(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (key_share < 0 || blend_share < 0 || key_share + blend_share > 1) {
    return fail("pose sampler: key_share and blend_share must be >= 0 with a sum <= 1");
  }
  if (mirror_probability < 0 || mirror_probability > 1) return fail("pose sampler: mirror_probability must be in [0, 1]");
  if (!(perturb_sigma_deg >= 0 && spine_sigma_deg >= 0 && shape_sigma >= 0 && shape_sigma <= 0.1)) {  // NaN too
    return fail("pose sampler: sigmas must be >= 0 (shape_sigma <= 0.1)");
  }
  if (max_attempts < 1) return fail("pose sampler: max_attempts must be >= 1");
  if (!(core_pose_weight > 0 && core_pose_weight <= 100)) {  // NaN too
    return fail("pose sampler: core_pose_weight must be in (0, 100]");
  }
  if (key_pose_set != "core" && key_pose_set != "all") return fail("pose sampler: key_pose_set must be core or all");
  for (const auto* names : {&key_poses, &held_out_poses}) {
    for (const std::string& name : *names) {
      if (std::none_of(poses::builtinPoses().begin(), poses::builtinPoses().end(),
                       [&](const poses::KeyPose& k) { return k.name == name; })) {
        if (why) *why = "pose sampler: unknown key pose \"" + name + "\" (`mannequin presets` lists the names)";
        return false;
      }
    }
  }
  if (keyPoseChoices(*this).empty()) return fail("pose sampler: no key pose is left to sample from");
  return true;
}

std::vector<const poses::KeyPose*> keyPoseChoices(const PoseSamplerOptions& o) {
  auto named = [](const std::vector<std::string>& names, const poses::KeyPose& k) {
    return std::find(names.begin(), names.end(), k.name) != names.end();
  };
  std::vector<const poses::KeyPose*> out;
  for (const poses::KeyPose& k : poses::builtinPoses()) {
    const bool chosen = o.key_poses.empty() ? (o.key_pose_set == "all" || k.set == "core") : named(o.key_poses, k);
    if (chosen && !named(o.held_out_poses, k)) out.push_back(&k);
  }
  return out;
}

namespace {

// Calls on_contact(a, b) for each deep overlap of primitives of the
// non-adjacent bones a and b; stops when it returns true.
template <typename OnContact>
void visitInterpenetrations(const std::vector<body::PosedPrimitive>& primitives, OnContact&& on_contact) {
  // Sample points along each limb cylinder's axis; a point deep inside a
  // primitive of a non-adjacent bone is an interpenetration.
  for (const body::PosedPrimitive& a : primitives) {
    const body::Primitive& pa = *a.primitive;
    if (pa.kind != body::PrimitiveKind::kTaperedCylinder && pa.kind != body::PrimitiveKind::kEllipsoid) continue;
    for (int k = 0; k < 5; ++k) {
      const double v = (k + 0.5) / 5.0;
      const Eigen::Vector3d p = pa.kind == body::PrimitiveKind::kTaperedCylinder
                                    ? a.world * Eigen::Vector3d(0, v * pa.length, 0)
                                    : a.world * Eigen::Vector3d(0, (v - 0.5) * pa.radii.y(), 0);
      for (const body::PosedPrimitive& b : primitives) {
        if (adjacentBones(pa.bone, b.primitive->bone)) continue;
        if (body::containsPoint(b, p, -0.01) && on_contact(pa.bone, b.primitive->bone)) return;
      }
    }
  }
}

std::pair<int, int> bonePair(int a, int b) { return {std::min(a, b), std::max(a, b)}; }

BoneContacts mirroredContacts(const BoneContacts& contacts) {
  BoneContacts out;
  for (const auto& [a, b] : contacts) out.push_back(bonePair(body::mirroredJoint(a), body::mirroredJoint(b)));
  std::sort(out.begin(), out.end());
  return out;
}

BoneContacts unionOf(const BoneContacts& a, const BoneContacts& b) {
  BoneContacts out;
  std::set_union(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(out));
  return out;
}

}  // namespace

BoneContacts poseContacts(const body::Pose& pose, const body::BodyShape& shape) {
  const body::Skeleton skeleton = body::Skeleton::fromShape(shape);
  const body::PrimitiveBody primitives = body::buildPrimitiveBody(shape);  // the posed primitives point into it
  return interpenetratingBones(body::posePrimitives(primitives, body::forwardKinematics(skeleton, pose)));
}

BoneContacts interpenetratingBones(const std::vector<body::PosedPrimitive>& primitives) {
  BoneContacts out;
  visitInterpenetrations(primitives, [&](int a, int b) {
    out.push_back(bonePair(a, b));
    return false;
  });
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

bool primitivesInterpenetrate(const std::vector<body::PosedPrimitive>& primitives, const BoneContacts& allowed) {
  bool found = false;
  visitInterpenetrations(primitives, [&](int a, int b) {
    found = !std::binary_search(allowed.begin(), allowed.end(), bonePair(a, b));
    return found;
  });
  return found;
}

BoneContacts keyPoseContacts(const poses::KeyPose& pose) {
  // The built-in poses' contacts are found once (all threads share them).
  static const std::vector<BoneContacts> builtin = [] {
    std::vector<BoneContacts> out;
    for (const poses::KeyPose& k : poses::builtinPoses()) out.push_back(poseContacts(k.pose));
    return out;
  }();
  const std::vector<poses::KeyPose>& library = poses::builtinPoses();
  if (&pose >= library.data() && &pose < library.data() + library.size()) return builtin[&pose - library.data()];
  return poseContacts(pose.pose);
}

SampledBody samplePose(const PoseSamplerOptions& o, std::mt19937_64& rng) {
  const std::vector<const poses::KeyPose*> library = keyPoseChoices(o);
  if (library.empty()) throw InputError("pose sampler: no key pose is left to sample from");
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  // Uniform when every weight is 1, so that splits and configs written
  // before core_pose_weight draw the same samples.
  std::uniform_int_distribution<size_t> uniform_pick(0, library.size() - 1);
  std::vector<double> weights;
  for (const poses::KeyPose* k : library) weights.push_back(k->set == "core" ? o.core_pose_weight : 1.0);
  std::discrete_distribution<size_t> weighted_pick(weights.begin(), weights.end());
  auto pick = [&](std::mt19937_64& r) { return o.core_pose_weight == 1 ? uniform_pick(r) : weighted_pick(r); };
  SampledBody out;
  out.shape = sampleShape(o.shape_sigma, rng);
  const body::PrimitiveBody primitives = body::buildPrimitiveBody(out.shape);
  const body::Skeleton skeleton = body::Skeleton::fromShape(out.shape);
  for (int attempt = 0; attempt < o.max_attempts; ++attempt) {
    const double mode = unit(rng);
    body::Pose pose;
    BoneContacts allowed;  // the contacts of the key pose(s) the sample comes from, if kept
    if (mode < o.key_share) {
      const poses::KeyPose& k = *library[pick(rng)];
      pose = perturb(k.pose, o, rng);
      out.source = k.name;
      if (o.allow_key_pose_contacts) allowed = keyPoseContacts(k);
    } else if (mode < o.key_share + o.blend_share) {
      const poses::KeyPose& a = *library[pick(rng)];
      const poses::KeyPose& b = *library[pick(rng)];
      const double t = unit(rng);
      for (int j = 0; j < body::kJointCount; ++j) pose.rotation[j] = a.pose.rotation[j].slerp(t, b.pose.rotation[j]);
      pose = perturb(pose, o, rng);
      out.source = a.name + "+" + b.name;
      if (o.allow_key_pose_contacts) allowed = unionOf(keyPoseContacts(a), keyPoseContacts(b));
    } else {
      pose = uniformPose(rng);
      out.source = "uniform";
    }
    if (unit(rng) < o.mirror_probability) {
      pose = body::mirrorPose(pose);
      out.source += " (mirrored)";
      allowed = mirroredContacts(allowed);
    }
    out.pose = body::clampToLimits(pose);
    out.pose.translation.setZero();
    const auto posed = body::posePrimitives(primitives, body::forwardKinematics(skeleton, out.pose));
    if (!primitivesInterpenetrate(posed, allowed) || attempt + 1 == o.max_attempts) {
      out.pose.translation = Eigen::Vector3d(0, -body::lowestPoint(posed), 0);
      out.attempts = attempt + 1;
      break;
    }
  }
  return out;
}

}  // namespace mannequin::synth
