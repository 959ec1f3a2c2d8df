#include "mannequin/body/forward_kinematics.h"

namespace mannequin::body {

Skeleton Skeleton::fromShape(const BodyShape& shape) {
  Skeleton s;
  s.rest = restJointPositions(shape);
  for (int j = 0; j < kJointCount; ++j) {
    const int parent = jointParent(j);
    s.offset[j] = parent < 0 ? s.rest[j] : Eigen::Vector3d(s.rest[j] - s.rest[parent]);
  }
  return s;
}

JointTransforms forwardKinematics(const Skeleton& skeleton, const Pose& pose) {
  JointTransforms t;
  t.rotation[kPelvis] = pose.rotation[kPelvis].normalized();
  t.position[kPelvis] = skeleton.rest[kPelvis] + pose.translation;
  for (int j = 1; j < kJointCount; ++j) {
    const int parent = jointParent(j);
    t.rotation[j] = (t.rotation[parent] * pose.rotation[j]).normalized();
    t.position[j] = t.position[parent] + t.rotation[parent] * skeleton.offset[j];
  }
  return t;
}

}  // namespace mannequin::body
