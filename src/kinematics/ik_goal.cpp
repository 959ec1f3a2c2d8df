#include "mannequin/kinematics/ik_goal.h"

#include <cmath>
#include <cstdio>

namespace mannequin::kinematics {
namespace {

bool fail(std::string* why, const std::string& message) {
  if (why) *why = message;
  return false;
}

std::string goalLabel(const IkGoal& goal) {
  const char* kind = goal.is_pin                           ? "pin"
                     : goal.kind == GoalKind::kPosition    ? "position goal"
                     : goal.kind == GoalKind::kOrientation ? "orientation goal"
                                                           : "image goal";
  const bool known = goal.joint >= 0 && goal.joint < body::kJointCount;
  return std::string(kind) + " on " +
         (known ? std::string(body::jointName(goal.joint)) : "joint " + std::to_string(goal.joint));
}

}  // namespace

Eigen::Vector2d ImageCamera::project(const Eigen::Vector3d& world) const {
  const Eigen::Vector3d c = rotation * world;
  return {offset.x() + scale * c.x(), offset.y() - scale * c.y()};
}

Eigen::Matrix<double, 2, 3> ImageCamera::projectionJacobian() const {
  Eigen::Matrix<double, 2, 3> j;
  j.row(0) = scale * rotation.row(0);
  j.row(1) = -scale * rotation.row(1);
  return j;
}

bool ImageCamera::isValid(std::string* why) const {
  if (!rotation.allFinite() || !offset.allFinite() || !std::isfinite(scale)) {
    return fail(why, "camera: rotation, scale and offset must be finite");
  }
  if (!(scale > 0)) return fail(why, "camera: scale (pixels per metre) must be > 0");
  if (!(rotation * rotation.transpose()).isApprox(Eigen::Matrix3d::Identity(), 1e-6) ||
      std::abs(rotation.determinant() - 1.0) > 1e-6) {
    return fail(why, "camera: rotation must be a rotation matrix (orthonormal, det +1)");
  }
  return true;
}

bool IkGoal::isValid(std::string* why) const {
  if (joint < 0 || joint >= body::kJointCount) {
    return fail(why, goalLabel(*this) + ": joint index must be in [0, 23]");
  }
  if (!std::isfinite(weight) || !(weight > 0)) {
    return fail(why, goalLabel(*this) + ": weight must be a finite number > 0");
  }
  switch (kind) {
    case GoalKind::kPosition:
      if (!position.allFinite()) return fail(why, goalLabel(*this) + ": target is not finite");
      return true;
    case GoalKind::kOrientation:
      if (!orientation.coeffs().allFinite() || orientation.norm() < 1e-9) {
        return fail(why, goalLabel(*this) + ": target orientation must be a nonzero quaternion");
      }
      return true;
    case GoalKind::kImagePoint: {
      if (!image_point.allFinite())
        return fail(why, goalLabel(*this) + ": target pixel is not finite");
      std::string camera_why;
      if (!camera.isValid(&camera_why)) return fail(why, goalLabel(*this) + ": " + camera_why);
      return true;
    }
  }
  return fail(why, goalLabel(*this) + ": unknown goal kind");
}

IkGoal positionGoal(int joint, const Eigen::Vector3d& target, double weight) {
  IkGoal g;
  g.kind = GoalKind::kPosition;
  g.joint = joint;
  g.position = target;
  g.weight = weight;
  return g;
}

IkGoal orientationGoal(int joint, const Eigen::Quaterniond& target, double weight) {
  IkGoal g;
  g.kind = GoalKind::kOrientation;
  g.joint = joint;
  g.orientation = target;
  g.weight = weight;
  return g;
}

IkGoal imageGoal(int joint, const ImageCamera& camera, const Eigen::Vector2d& target_pixel,
                 double weight) {
  IkGoal g;
  g.kind = GoalKind::kImagePoint;
  g.joint = joint;
  g.camera = camera;
  g.image_point = target_pixel;
  g.weight = weight;
  return g;
}

IkGoal pinGoal(int joint, const Eigen::Vector3d& position, double weight) {
  IkGoal g = positionGoal(joint, position, weight);
  g.is_pin = true;
  return g;
}

std::vector<IkGoal> pinGoals(const body::JointTransforms& transforms,
                             const std::vector<int>& joints, double weight) {
  std::vector<IkGoal> pins;
  pins.reserve(joints.size());
  for (int j : joints) {
    const bool known = j >= 0 && j < body::kJointCount;
    pins.push_back(pinGoal(j, known ? transforms.position[j] : Eigen::Vector3d::Zero(), weight));
  }
  return pins;
}

double goalError(const IkGoal& goal, const body::JointTransforms& transforms) {
  switch (goal.kind) {
    case GoalKind::kPosition:
      return (transforms.position[goal.joint] - goal.position).norm();
    case GoalKind::kOrientation:
      return transforms.rotation[goal.joint].angularDistance(goal.orientation.normalized());
    case GoalKind::kImagePoint:
      return (goal.camera.project(transforms.position[goal.joint]) - goal.image_point).norm();
  }
  return 0.0;
}

}  // namespace mannequin::kinematics
