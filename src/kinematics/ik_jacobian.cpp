#include "mannequin/kinematics/ik_jacobian.h"

#include <array>
#include <cmath>

#include "mannequin/body/joint_limits.h"
#include "mannequin/kinematics/ik_solver.h"

namespace mannequin::kinematics {
namespace {

constexpr int kMaxDofs = 3 + 3 * body::kJointCount;

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

// Rows of d r / d p for an image goal: the camera's x row and its negated y
// row (v points down), already divided by the scale (residual in metres).
Eigen::Matrix<double, 2, 3> imageRows(const ImageCamera& camera) {
  Eigen::Matrix<double, 2, 3> p;
  p.row(0) = camera.rotation.row(0);
  p.row(1) = -camera.rotation.row(1);
  return p;
}

// Orientation residual r = log(R_j R_target^-1), world rotation vector.
Eigen::Vector3d orientationResidual(const Eigen::Quaterniond& current,
                                    const Eigen::Quaterniond& target) {
  return body::quaternionToAxisAngle(current * target.normalized().conjugate());
}

}  // namespace

bool isHingeJoint(int joint) {
  const body::JointRange& r = body::jointRange(joint);
  return r.limited && r.min_abduction == 0.0 && r.max_abduction == 0.0 && r.min_twist == 0.0 &&
         r.max_twist == 0.0;
}

Eigen::Vector3d dofAxis(int joint, int k) {
  if (isHingeJoint(joint)) return body::jointAxes(joint).flexion_axis;
  return Eigen::Vector3d::Unit(k);
}

IkDofLayout IkDofLayout::forProblem(const IkProblem& problem) {
  body::JointArray<bool> moves{};
  bool translates = false;
  for (const IkGoal& goal : problem.goals) {
    if (goal.joint < 0 || goal.joint >= body::kJointCount) continue;
    const bool orientation = goal.kind == GoalKind::kOrientation;
    if (!orientation) translates = true;
    for (int a = orientation ? goal.joint : body::jointParent(goal.joint); a >= 0;
         a = body::jointParent(a)) {
      if (problem.free_joints[a]) moves[a] = true;
    }
  }
  IkDofLayout layout;
  layout.first.fill(-1);
  layout.count.fill(0);
  if (translates && problem.free_translation) {
    layout.translation = 0;
    layout.size = 3;
  }
  for (int j = 0; j < body::kJointCount; ++j) {
    if (!moves[j]) continue;
    layout.first[j] = layout.size;
    layout.count[j] = isHingeJoint(j) ? 1 : 3;
    layout.size += layout.count[j];
  }
  return layout;
}

Eigen::Matrix3d inverseLeftJacobianSO3(const Eigen::Vector3d& r) {
  const double theta = r.norm();
  const Eigen::Matrix3d k = skew(r);
  // 1/theta^2 - (1 + cos theta) / (2 theta sin theta), written with the
  // half angle so that it stays finite up to theta = pi; its series near 0 is 1/12.
  const double c = theta < 1e-4 ? 1.0 / 12.0 + theta * theta / 720.0
                                : 1.0 / (theta * theta) -
                                      std::cos(0.5 * theta) / (2.0 * theta * std::sin(0.5 * theta));
  return Eigen::Matrix3d::Identity() - 0.5 * k + c * k * k;
}

void goalResiduals(const body::JointTransforms& transforms, const std::vector<IkGoal>& goals,
                   Eigen::VectorXd* residual) {
  int m = 0;
  for (const IkGoal& g : goals) m += g.residualSize();
  if (residual->size() != m) residual->resize(m);
  int row = 0;
  for (const IkGoal& g : goals) {
    const Eigen::Vector3d& p = transforms.position[g.joint];
    switch (g.kind) {
      case GoalKind::kPosition:
        residual->segment<3>(row) = p - g.position;
        break;
      case GoalKind::kOrientation:
        residual->segment<3>(row) =
            orientationResidual(transforms.rotation[g.joint], g.orientation);
        break;
      case GoalKind::kImagePoint:
        residual->segment<2>(row) = (g.camera.project(p) - g.image_point) / g.camera.scale;
        break;
    }
    row += g.residualSize();
  }
}

void linearizeGoals(const body::JointTransforms& transforms, const std::vector<IkGoal>& goals,
                    const IkDofLayout& layout, Eigen::VectorXd* residual,
                    Eigen::MatrixXd* jacobian) {
  goalResiduals(transforms, goals, residual);
  const int m = static_cast<int>(residual->size());
  if (jacobian->rows() != m || jacobian->cols() != layout.size) jacobian->resize(m, layout.size);
  jacobian->setZero();

  // World axes of every rotation unknown: w = R_a u.
  std::array<Eigen::Vector3d, kMaxDofs> world_axis;
  for (int a = 0; a < body::kJointCount; ++a) {
    for (int k = 0; k < layout.count[a]; ++k) {
      world_axis[layout.first[a] + k] = transforms.rotation[a] * dofAxis(a, k);
    }
  }

  int row = 0;
  for (const IkGoal& g : goals) {
    const int j = g.joint;
    if (g.kind == GoalKind::kOrientation) {
      const Eigen::Matrix3d jl_inv = inverseLeftJacobianSO3(residual->segment<3>(row));
      for (int a = j; a >= 0; a = body::jointParent(a)) {
        for (int k = 0; k < layout.count[a]; ++k) {
          const int col = layout.first[a] + k;
          jacobian->block<3, 1>(row, col) = jl_inv * world_axis[col];
        }
      }
    } else {
      const Eigen::Vector3d& p = transforms.position[j];
      if (g.kind == GoalKind::kPosition) {
        if (layout.translation >= 0) {
          jacobian->block<3, 3>(row, layout.translation).setIdentity();
        }
        for (int a = body::jointParent(j); a >= 0; a = body::jointParent(a)) {
          const Eigen::Vector3d lever = p - transforms.position[a];
          for (int k = 0; k < layout.count[a]; ++k) {
            const int col = layout.first[a] + k;
            jacobian->block<3, 1>(row, col) = world_axis[col].cross(lever);
          }
        }
      } else {
        const Eigen::Matrix<double, 2, 3> rows = imageRows(g.camera);
        if (layout.translation >= 0) jacobian->block<2, 3>(row, layout.translation) = rows;
        for (int a = body::jointParent(j); a >= 0; a = body::jointParent(a)) {
          const Eigen::Vector3d lever = p - transforms.position[a];
          for (int k = 0; k < layout.count[a]; ++k) {
            const int col = layout.first[a] + k;
            jacobian->block<2, 1>(row, col) = rows * world_axis[col].cross(lever);
          }
        }
      }
    }
    row += g.residualSize();
  }
}

body::Pose applyStep(const body::Pose& pose, const IkDofLayout& layout,
                     const Eigen::VectorXd& step) {
  body::Pose out = pose;
  if (layout.translation >= 0) out.translation += step.segment<3>(layout.translation);
  for (int j = 0; j < body::kJointCount; ++j) {
    if (layout.count[j] == 0) continue;
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    for (int k = 0; k < layout.count[j]; ++k) d += step[layout.first[j] + k] * dofAxis(j, k);
    out.rotation[j] = (out.rotation[j] * body::axisAngleToQuaternion(d)).normalized();
  }
  return out;
}

}  // namespace mannequin::kinematics
