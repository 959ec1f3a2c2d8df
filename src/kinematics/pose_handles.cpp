#include "mannequin/kinematics/pose_handles.h"

#include <cmath>

#include "mannequin/body/joint_limits.h"

namespace mannequin::kinematics {

Eigen::Quaterniond worldRotation(const body::Pose& pose, int joint) {
  Eigen::Quaterniond r = Eigen::Quaterniond::Identity();
  for (int a = joint; a >= 0; a = body::jointParent(a)) r = pose.rotation[a] * r;
  return r.normalized();
}

body::Pose rotateJoint(const body::Pose& pose, int joint, const Eigen::Vector3d& axis, double angle,
                       RotationFrame frame) {
  body::Pose out = pose;
  const double length = axis.norm();
  if (!(length > 0) || !std::isfinite(length) || !std::isfinite(angle)) return out;
  const Eigen::Quaterniond turn(Eigen::AngleAxisd(angle, axis / length));
  Eigen::Quaterniond& q = out.rotation[joint];
  switch (frame) {
    case RotationFrame::kLocal:
      q = q * turn;
      break;
    case RotationFrame::kParent:
      q = turn * q;
      break;
    case RotationFrame::kWorld: {
      const int parent = body::jointParent(joint);
      const Eigen::Quaterniond p =
          parent < 0 ? Eigen::Quaterniond::Identity() : worldRotation(pose, parent);
      q = p.conjugate() * turn * p * q;
      break;
    }
  }
  q = body::clampJointToLimits(joint, q.normalized());
  return out;
}

body::Pose mirroredPose(const body::Pose& pose) {
  return body::clampToLimits(body::mirrorPose(pose));
}

body::Pose symmetrizedPose(const body::Pose& pose, body::Side source) {
  body::Pose out = pose;
  if (source == body::Side::kCenter) return out;
  const body::Pose mirrored = body::mirrorPose(pose);
  for (int j = 0; j < body::kJointCount; ++j) {
    // Joints on the other side take the mirror image of their counterpart.
    if (body::jointSide(j) != body::Side::kCenter && body::jointSide(j) != source) {
      out.rotation[j] = body::clampJointToLimits(j, mirrored.rotation[j]);
    }
  }
  return out;
}

body::Pose resetToTPose(const body::Pose& pose) {
  body::Pose out;
  out.translation = pose.translation;
  return out;
}

body::Pose resetJoint(const body::Pose& pose, int joint) {
  body::Pose out = pose;
  out.rotation[joint] = Eigen::Quaterniond::Identity();
  return out;
}

bool isInSubtree(int joint, int ancestor) {
  for (int a = joint; a >= 0; a = body::jointParent(a)) {
    if (a == ancestor) return true;
  }
  return false;
}

body::Pose resetSubtree(const body::Pose& pose, int joint) {
  body::Pose out = pose;
  for (int j = 0; j < body::kJointCount; ++j) {
    if (isInSubtree(j, joint)) out.rotation[j] = Eigen::Quaterniond::Identity();
  }
  return out;
}

}  // namespace mannequin::kinematics
