// Forward kinematics on the rest skeleton of a BodyShape.
//
// World transform of joint j: R_j = R_parent * q_j, p_j = p_parent +
// R_parent * (rest_j - rest_parent); the root uses q_0 and the pose's
// translation. A point x in joint j's rest-aligned local frame (origin at
// the joint) maps to world as R_j * x + p_j.
#pragma once

#include "mannequin/body/pose.h"
#include "mannequin/body/shape.h"

namespace mannequin::body {

struct Skeleton {
  JointPositions rest;    // 24 x 3 rest joint positions, metres, world, pelvis at origin
  JointPositions offset;  // rest[j] - rest[parent(j)]; offset[0] = rest[0]

  static Skeleton fromShape(const BodyShape& shape);
};

struct JointTransforms {
  JointArray<Eigen::Quaterniond> rotation;  // world rotation of each joint's local frame
  JointPositions position;                  // world joint positions, metres

  Eigen::Vector3d toWorld(int joint, const Eigen::Vector3d& local) const {
    return rotation[joint] * local + position[joint];
  }
};

JointTransforms forwardKinematics(const Skeleton& skeleton, const Pose& pose);

}  // namespace mannequin::body
