#include "mannequin/body/pose.h"

#include <algorithm>
#include <cmath>

namespace mannequin::body {

Pose::Pose() { rotation.fill(Eigen::Quaterniond::Identity()); }

Eigen::Vector3d quaternionToAxisAngle(const Eigen::Quaterniond& q_in) {
  Eigen::Quaterniond q = q_in.normalized();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const double s = q.vec().norm();
  if (s < 1e-12) return 2.0 * q.vec();  // small-angle limit
  const double angle = 2.0 * std::atan2(s, q.w());
  return q.vec() * (angle / s);
}

Eigen::Quaterniond axisAngleToQuaternion(const Eigen::Vector3d& v) {
  const double angle = v.norm();
  if (angle < 1e-12) return Eigen::Quaterniond(1.0, 0.5 * v.x(), 0.5 * v.y(), 0.5 * v.z()).normalized();
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, v / angle));
}

AxisAngleVector toAxisAngle(const Pose& pose) {
  AxisAngleVector out{};
  for (int j = 0; j < kJointCount; ++j) {
    const Eigen::Vector3d v = quaternionToAxisAngle(pose.rotation[j]);
    for (int k = 0; k < 3; ++k) out[3 * j + k] = v[k];
  }
  return out;
}

Pose fromAxisAngle(const AxisAngleVector& axis_angle, const Eigen::Vector3d& translation) {
  Pose pose;
  for (int j = 0; j < kJointCount; ++j) {
    pose.rotation[j] = axisAngleToQuaternion(
        Eigen::Vector3d(axis_angle[3 * j], axis_angle[3 * j + 1], axis_angle[3 * j + 2]));
  }
  pose.translation = translation;
  return pose;
}

Pose mirrorPose(const Pose& pose) {
  // Reflection M = diag(-1, 1, 1): M R M keeps the x component of the
  // rotation axis and negates y and z.
  Pose out;
  for (int j = 0; j < kJointCount; ++j) {
    const Eigen::Quaterniond& q = pose.rotation[j];
    out.rotation[mirroredJoint(j)] = Eigen::Quaterniond(q.w(), q.x(), -q.y(), -q.z());
  }
  out.translation = Eigen::Vector3d(-pose.translation.x(), pose.translation.y(), pose.translation.z());
  return out;
}

double maxRotationDifference(const Pose& a, const Pose& b) {
  double worst = (a.translation - b.translation).norm();
  for (int j = 0; j < kJointCount; ++j) {
    worst = std::max(worst, a.rotation[j].angularDistance(b.rotation[j]));
  }
  return worst;
}

}  // namespace mannequin::body
