// A pose with SMPL semantics: 24 parent-relative rotations applied on top of
// the world-aligned T-pose rest (index 0 is the global orientation of the
// pelvis) plus the world translation of the pelvis.
//
// Inside the library rotations are unit quaternions; the 72-number
// axis-angle vector exists only at the format boundary.
#pragma once

#include <array>

#include <Eigen/Geometry>

#include "mannequin/body/skeleton.h"

namespace mannequin::body {

struct Pose {
  // Rotation of each joint relative to its parent, in the parent's (rest-aligned) frame.
  JointArray<Eigen::Quaterniond> rotation;
  // World position of the pelvis joint (metres). The rest pelvis sits at the origin.
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Pose();  // the T-pose at the origin
};

// 72 numbers: 24 axis-angle vectors (radians), joint-major, as SMPL's pose.
using AxisAngleVector = std::array<double, 3 * kJointCount>;

AxisAngleVector toAxisAngle(const Pose& pose);
Pose fromAxisAngle(const AxisAngleVector& axis_angle,
                   const Eigen::Vector3d& translation = Eigen::Vector3d::Zero());

// Axis-angle vector (radians) <-> quaternion; the angle of the result is in [0, pi].
Eigen::Vector3d quaternionToAxisAngle(const Eigen::Quaterniond& q);
Eigen::Quaterniond axisAngleToQuaternion(const Eigen::Vector3d& axis_angle);

// The pose reflected through the body's sagittal plane (x -> -x): left and
// right joints swap and each rotation is mirrored.
Pose mirrorPose(const Pose& pose);

// Largest rotation angle (radians) between corresponding joints of a and b,
// and the distance between translations (metres); for tests and round trips.
double maxRotationDifference(const Pose& a, const Pose& b);

}  // namespace mannequin::body
