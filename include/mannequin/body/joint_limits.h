// Anatomical joint coordinates and range-of-motion limits.
//
// Each joint's rotation q (parent-relative) is written as swing * twist:
//
//   q = exp(flexion * a1 + abduction * a2) * exp(twist * t)
//
// where t is the joint's twist axis (along the bone in the rest pose) and
// a1, a2 span the plane perpendicular to it; all three are unit vectors in
// the joint's rest-aligned frame. Angles are radians in code and degrees in
// files. What "flexion", "abduction" and "twist" mean anatomically per joint
// (e.g. for the shoulder: forward swing, raise above horizontal, external
// rotation) is listed in docs/joints.md and returned by anatomicalNames().
//
// Limits: the twist lies in [min_twist, max_twist]; the swing lies inside a
// superellipse |f/F|^p + |a/A|^p <= 1 whose semi-axes F, A depend on the
// quadrant (e.g. flexion 120 deg but extension 25 deg). A hinge (knee, elbow)
// has a zero abduction and twist range. Left/centre axes are authored; right
// axes are their mirror images, so a mirrored pose meets the same limits.
// The pelvis (global orientation) is unlimited.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "mannequin/body/pose.h"

namespace mannequin::body {

struct AnatomicalAngles {
  double flexion = 0.0;    // swing about a1, radians
  double abduction = 0.0;  // swing about a2, radians
  double twist = 0.0;      // rotation about t, radians, in (-pi, pi]
};

struct JointAxes {
  Eigen::Vector3d flexion_axis;    // a1
  Eigen::Vector3d abduction_axis;  // a2
  Eigen::Vector3d twist_axis;      // t
};

struct JointRange {
  bool limited = true;  // false for the pelvis
  double min_flexion = 0, max_flexion = 0;      // radians
  double min_abduction = 0, max_abduction = 0;  // radians
  double min_twist = 0, max_twist = 0;          // radians
  double exponent = 4.0;                        // superellipse exponent p of the swing region
};

// The file names of the three coordinates of a joint, e.g. shoulder:
// {"flexion", "elevation", "twist"}; "" where the joint has no such freedom.
struct AnatomicalNames {
  std::string_view flexion, abduction, twist;
};

const JointAxes& jointAxes(int joint);
const JointRange& jointRange(int joint);
AnatomicalNames anatomicalNames(int joint);

AnatomicalAngles toAnatomical(int joint, const Eigen::Quaterniond& rotation);
Eigen::Quaterniond fromAnatomical(int joint, const AnatomicalAngles& angles);

// tolerance in radians.
bool jointWithinLimits(int joint, const Eigen::Quaterniond& rotation, double tolerance = 1e-6);
bool withinLimits(const Pose& pose, double tolerance = 1e-6);
// Names of the joints outside their limits, with by how much (for messages).
std::vector<std::string> limitViolations(const Pose& pose, double tolerance = 1e-6);

// The nearest rotation inside the joint's range, in anatomical coordinates:
// the twist is clamped to its interval and the swing projected onto its
// region. Idempotent; a rotation inside is returned unchanged.
Eigen::Quaterniond clampJointToLimits(int joint, const Eigen::Quaterniond& rotation);
// clampJointToLimits on every joint; the translation is kept.
Pose clampToLimits(const Pose& pose);

}  // namespace mannequin::body
