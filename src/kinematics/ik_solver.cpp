#include "mannequin/kinematics/ik_solver.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include <Eigen/Cholesky>
#include <Eigen/SVD>

#include "mannequin/body/joint_limits.h"
#include "mannequin/core/error.h"
#include "mannequin/kinematics/ik_jacobian.h"

namespace mannequin::kinematics {
namespace {

bool fail(std::string* why, const std::string& message) {
  if (why) *why = message;
  return false;
}

bool positiveFinite(double v) {
  return std::isfinite(v) && v > 0;
}

// splitmix64 mapped to [0, 1): a generator whose sequence is the same in
// every standard library (native and WebAssembly give the same restarts).
double unitRandom(std::uint64_t* state) {
  std::uint64_t z = (*state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) * 0x1.0p-53;
}

double tolerance(const IkOptions& options, const IkGoal& goal) {
  switch (goal.kind) {
    case GoalKind::kPosition:
      return options.position_tolerance;
    case GoalKind::kOrientation:
      return options.orientation_tolerance;
    case GoalKind::kImagePoint:
      return options.image_tolerance;
  }
  return 0.0;
}

}  // namespace

body::JointArray<double> defaultJointStiffness() {
  body::JointArray<double> s;
  s.fill(1.0);  // limbs: shoulders, elbows, wrists, hands
  s[body::kPelvis] = 20.0;
  for (int j : {body::kSpine1, body::kSpine2, body::kSpine3}) s[j] = 10.0;
  for (int j : {body::kNeck, body::kHead}) s[j] = 3.0;
  for (int j : {body::kLeftCollar, body::kRightCollar}) s[j] = 4.0;
  for (int j : {body::kLeftHip, body::kRightHip}) s[j] = 4.0;
  for (int j : {body::kLeftKnee, body::kRightKnee}) s[j] = 2.0;
  for (int j : {body::kLeftAnkle, body::kRightAnkle, body::kLeftFoot, body::kRightFoot}) s[j] = 4.0;
  return s;
}

bool IkOptions::isValid(std::string* why) const {
  if (max_iterations < 1) return fail(why, "IkOptions.max_iterations must be >= 1");
  if (restarts < 0) return fail(why, "IkOptions.restarts must be >= 0");
  const struct {
    const char* name;
    double value;
  } positive[] = {{"position_tolerance", position_tolerance},
                  {"orientation_tolerance", orientation_tolerance},
                  {"image_tolerance", image_tolerance},
                  {"regularization", regularization},
                  {"translation_regularization", translation_regularization},
                  {"initial_damping", initial_damping},
                  {"min_damping", min_damping},
                  {"max_damping", max_damping},
                  {"max_step", max_step},
                  {"function_tolerance", function_tolerance}};
  for (const auto& p : positive) {
    if (!positiveFinite(p.value)) {
      return fail(why, std::string("IkOptions.") + p.name + " = " + std::to_string(p.value) +
                           " must be a finite number > 0");
    }
  }
  for (int j = 0; j < body::kJointCount; ++j) {
    if (!positiveFinite(joint_stiffness[j])) {
      return fail(why, "IkOptions.joint_stiffness[" + std::string(body::jointName(j)) +
                           "] must be a finite number > 0");
    }
  }
  if (!positiveFinite(translation_stiffness)) {
    return fail(why, "IkOptions.translation_stiffness must be a finite number > 0");
  }
  if (!(min_damping <= initial_damping && initial_damping <= max_damping)) {
    return fail(why, "IkOptions: need min_damping <= initial_damping <= max_damping");
  }
  return true;
}

bool IkProblem::isValid(std::string* why) const {
  for (size_t i = 0; i < goals.size(); ++i) {
    std::string goal_why;
    if (!goals[i].isValid(&goal_why)) {
      return fail(why, "goal " + std::to_string(i) + " (" + goal_why + ")");
    }
  }
  if (reference) {
    bool finite = reference->translation.allFinite();
    for (const Eigen::Quaterniond& q : reference->rotation) {
      finite = finite && q.coeffs().allFinite() && q.norm() > 1e-9;
    }
    if (!finite) return fail(why, "reference pose: rotations must be nonzero and finite");
  }
  return true;
}

struct IkSolver::Impl {
  body::Skeleton skeleton;
  IkOptions options;

  // Buffers kept across solves (resized only when the problem's size changes).
  IkDofLayout layout;
  Eigen::VectorXd residual, trial_residual;  // m
  Eigen::VectorXd row_weight;                // m: each goal's weight on its rows
  Eigen::MatrixXd jacobian;                  // m x n, unknowns along dofAxis()
  Eigen::VectorXd rho;                       // n: regularisation weight per unknown
  Eigen::VectorXd step_metric;               // n: K, each unknown's joint stiffness (or 1)
  body::JointArray<double> joint_reg{};      // rho k_j per joint
  double translation_reg = 0.0;              // rho_t k_t
  Eigen::VectorXd deviation;                 // n: d, from the reference
  Eigen::VectorXd h;                         // n: -rho d

  // The step is solved in a per-joint orthonormal basis of each ball joint's
  // three unknowns whose last held[j] directions are held (may not move in
  // this trial): the directions in which the limits cut the previous trial.
  body::JointArray<Eigen::Matrix3d> basis;
  body::JointArray<int> held;
  // Joints whose unknowns are fixed at fixed_step in this trial (the limits
  // cut their step in an earlier pass).
  body::JointArray<bool> fixed{};
  bool any_fixed = false;
  Eigen::VectorXd fixed_step;          // n
  Eigen::VectorXd effective_residual;  // m: r + J fixed_step
  Eigen::MatrixXd basis_jacobian;      // m x n: J with each ball joint's block times its basis
  Eigen::VectorXd basis_h;             // n
  Eigen::VectorXd damping_inverse;     // n: D^-1, 0 for held unknowns
  Eigen::VectorXd basis_step, step;    // n
  Eigen::MatrixXd scaled_jacobian;     // m x n: J D^-1
  Eigen::MatrixXd small_system;        // m x m: W^-1 + J D^-1 J^T
  Eigen::MatrixXd normal_system;       // n x n: J^T W J + D
  Eigen::VectorXd rhs_small, rhs_normal;
  Eigen::LLT<Eigen::MatrixXd> small_llt, normal_llt;
  body::JointArray<Eigen::Vector3d> hinge_axis;  // flexion axis of hinge unknowns
  // Limits the current pose sits on (findActiveLimits).
  body::JointArray<std::array<Eigen::Vector3d, 2>> active_normal;
  body::JointArray<int> active_count{};
  body::JointArray<std::array<int, 1>> limit_side{};
  static constexpr double kOnLimit = 1e-7;  // radians: "on the limit"

  double cost(const body::Pose& pose, const body::Pose& reference, const Eigen::VectorXd& r) const {
    double c = (row_weight.array() * r.array().square()).sum();
    if (layout.translation >= 0) {
      c += translation_reg * (pose.translation - reference.translation).squaredNorm();
    }
    for (int j = 0; j < body::kJointCount; ++j) {
      if (layout.count[j] == 0) continue;
      const Eigen::Vector3d v =
          body::quaternionToAxisAngle(reference.rotation[j].conjugate() * pose.rotation[j]);
      c += joint_reg[j] *
           (layout.count[j] == 1 ? std::pow(v.dot(hinge_axis[j]), 2) : v.squaredNorm());
    }
    return c;
  }

  // K = the joints' stiffness (or 1 for every joint) in the damping, the
  // regulariser and the cost.
  void useStiffness(bool stiff) {
    translation_reg =
        options.translation_regularization * (stiff ? options.translation_stiffness : 1.0);
    if (layout.translation >= 0) {
      step_metric.segment<3>(layout.translation)
          .setConstant(stiff ? options.translation_stiffness : 1.0);
      rho.segment<3>(layout.translation).setConstant(translation_reg);
    }
    for (int j = 0; j < body::kJointCount; ++j) {
      const double k = stiff ? options.joint_stiffness[j] : 1.0;
      joint_reg[j] = options.regularization * k;
      if (layout.count[j] == 0) continue;
      step_metric.segment(layout.first[j], layout.count[j]).setConstant(k);
      rho.segment(layout.first[j], layout.count[j]).setConstant(joint_reg[j]);
    }
  }

  void computeDeviation(const body::Pose& pose, const body::Pose& reference) {
    if (layout.translation >= 0) {
      deviation.segment<3>(layout.translation) = pose.translation - reference.translation;
    }
    for (int j = 0; j < body::kJointCount; ++j) {
      if (layout.count[j] == 0) continue;
      const Eigen::Vector3d v =
          body::quaternionToAxisAngle(reference.rotation[j].conjugate() * pose.rotation[j]);
      if (layout.count[j] == 1) {
        deviation[layout.first[j]] = v.dot(hinge_axis[j]);
      } else {
        deviation.segment<3>(layout.first[j]) = v;
      }
    }
    h = -(rho.array() * deviation.array()).matrix();
  }

  void releaseAll() {
    for (int j = 0; j < body::kJointCount; ++j) {
      basis[j].setIdentity();
      held[j] = 0;
      fixed[j] = false;
    }
    any_fixed = false;
    fixed_step.setZero(layout.size);
  }

  // Holds joint j's unknowns along `direction` (local frame) from now on in this trial.
  void hold(int j, const Eigen::Vector3d& direction) {
    if (layout.count[j] == 1) {
      held[j] = 1;
      return;
    }
    if (held[j] >= 3) return;
    // Directions already held are the last held[j] columns; orthogonalise against them.
    Eigen::Vector3d d = direction;
    for (int c = 3 - held[j]; c < 3; ++c) d -= basis[j].col(c).dot(d) * basis[j].col(c);
    if (d.norm() < 1e-9 * std::max(1.0, direction.norm())) return;
    d.normalize();
    Eigen::Matrix3d b;
    int column = 2 - held[j];  // the new held direction goes just before the old ones
    for (int c = column + 1; c < 3; ++c) b.col(c) = basis[j].col(c);
    b.col(column) = d;
    // Complete the free columns with Gram-Schmidt over the unit vectors.
    int free_column = 0;
    for (int k = 0; k < 3 && free_column < column; ++k) {
      Eigen::Vector3d e = Eigen::Vector3d::Unit(k);
      for (int c = column; c < 3; ++c) e -= b.col(c).dot(e) * b.col(c);
      for (int c = 0; c < free_column; ++c) e -= b.col(c).dot(e) * b.col(c);
      if (e.norm() > 1e-6) b.col(free_column++) = e.normalized();
    }
    basis[j] = b;
    ++held[j];
  }

  // dq = (J^T W J + D)^-1 (J^T W e + h), e = -r, in the current bases,
  // with the unknowns of fixed joints set to fixed_step (their effect moved
  // to the right-hand side: e <- -(r + J_fixed dq_fixed)).
  void solveStep(double lambda2) {
    const int m = static_cast<int>(residual.size());
    const int n = layout.size;
    basis_jacobian = jacobian;
    basis_h = h;
    effective_residual = residual;
    if (any_fixed) effective_residual.noalias() += jacobian * fixed_step;
    damping_inverse = (rho.array() + lambda2 * step_metric.array()).inverse();
    for (int j = 0; j < body::kJointCount; ++j) {
      const int f = layout.first[j];
      if (layout.count[j] == 0) continue;
      if (fixed[j]) {
        damping_inverse.segment(f, layout.count[j]).setZero();
        basis_h.segment(f, layout.count[j]).setZero();
      } else if (layout.count[j] == 3) {
        basis_jacobian.middleCols<3>(f) = jacobian.middleCols<3>(f) * basis[j];
        basis_h.segment<3>(f) = basis[j].transpose() * h.segment<3>(f);
        for (int c = 3 - held[j]; c < 3; ++c) damping_inverse[f + c] = 0.0;
      } else if (held[j] > 0) {
        damping_inverse[f] = 0.0;
      }
    }
    if (m <= n) {
      scaled_jacobian = basis_jacobian * damping_inverse.asDiagonal();
      small_system.noalias() = scaled_jacobian * basis_jacobian.transpose();
      small_system.diagonal() += row_weight.cwiseInverse();
      rhs_small = -effective_residual;
      rhs_small.noalias() -= scaled_jacobian * basis_h;
      small_llt.compute(small_system);
      rhs_small = small_llt.solve(rhs_small);
      basis_step = basis_h;
      basis_step.noalias() += basis_jacobian.transpose() * rhs_small;
      basis_step.array() *= damping_inverse.array();
    } else {
      normal_system.noalias() =
          basis_jacobian.transpose() * row_weight.asDiagonal() * basis_jacobian;
      rhs_normal = basis_h;
      rhs_normal.noalias() -=
          basis_jacobian.transpose() * (row_weight.asDiagonal() * effective_residual);
      for (int i = 0; i < n; ++i) {
        if (damping_inverse[i] == 0.0) {
          normal_system.row(i).setZero();
          normal_system.col(i).setZero();
          normal_system(i, i) = 1.0;
          rhs_normal[i] = 0.0;
        } else {
          normal_system(i, i) += 1.0 / damping_inverse[i];
        }
      }
      normal_llt.compute(normal_system);
      basis_step = normal_llt.solve(rhs_normal);
    }
    step = basis_step;
    for (int j = 0; j < body::kJointCount; ++j) {
      if (layout.count[j] == 3 && !fixed[j]) {
        step.segment<3>(layout.first[j]) = basis[j] * basis_step.segment<3>(layout.first[j]);
      }
    }
    if (any_fixed) step += fixed_step;
  }

  // Scales the step so that no joint turns (and the root moves) more than max_step.
  void capStep() {
    double largest = 0.0;
    if (layout.translation >= 0) largest = step.segment<3>(layout.translation).norm();
    for (int j = 0; j < body::kJointCount; ++j) {
      if (layout.count[j] == 0) continue;
      largest = std::max(largest, step.segment(layout.first[j], layout.count[j]).norm());
    }
    if (largest > options.max_step) step *= options.max_step / largest;
  }

  // The step applied and every moved joint clamped into its range. A joint
  // whose step the limits cut is fixed at the step it could take, so the
  // next solve lets the rest of the body make up for it. Returns true if it
  // fixed a joint.
  bool takeStep(const body::Pose& pose, body::Pose* trial) {
    *trial = applyStep(pose, layout, step);
    bool newly_fixed = false;
    for (int j = 0; j < body::kJointCount; ++j) {
      if (layout.count[j] == 0) continue;
      const Eigen::Quaterniond raw = trial->rotation[j];
      trial->rotation[j] = body::clampJointToLimits(j, raw);
      if (fixed[j] || raw.angularDistance(trial->rotation[j]) < 1e-12) continue;
      const Eigen::Vector3d kept =
          body::quaternionToAxisAngle(pose.rotation[j].conjugate() * trial->rotation[j]);
      const int f = layout.first[j];
      if (layout.count[j] == 1) {
        fixed_step[f] = kept.dot(hinge_axis[j]);
      } else {
        fixed_step.segment<3>(f) = kept;
      }
      fixed[j] = true;
      any_fixed = newly_fixed = true;
    }
    return newly_fixed;
  }

  // Active-set step: for every joint on the boundary of its range whose step
  // would push it out, hold the outward normal direction and solve again, so
  // the joint slides along its limit and the rest of the chain takes up the
  // motion the limit refuses. Returns true if it held a new direction.
  bool holdPushedLimits() {
    bool newly_held = false;
    for (int j = 0; j < body::kJointCount; ++j) {
      const int f = layout.first[j];
      if (fixed[j]) continue;
      if (layout.count[j] == 1) {
        if (held[j] == 0 && step[f] * limit_side[j][0] > 0) {
          held[j] = 1;
          newly_held = true;
        }
        continue;
      }
      if (layout.count[j] != 3) continue;
      for (int c = 0; c < active_count[j]; ++c) {
        const Eigen::Vector3d& normal = active_normal[j][c];
        if (normal.dot(step.segment<3>(f)) <= 1e-12 * normal.norm()) continue;
        const int before = held[j];
        hold(j, normal);
        newly_held = newly_held || held[j] > before;
      }
    }
    return newly_held;
  }

  // Outward normals (in the joint's local step coordinates) of the limits a
  // joint's current rotation sits on: twist at an end of its interval, swing
  // on its superellipse. For hinges, the end it sits at (-1, +1 or 0).
  void findActiveLimits(const body::Pose& pose) {
    for (int j = 0; j < body::kJointCount; ++j) {
      active_count[j] = 0;
      limit_side[j][0] = 0;
      if (layout.count[j] == 0) continue;
      const body::JointRange& range = body::jointRange(j);
      if (!range.limited) continue;
      const Eigen::Quaterniond& q = pose.rotation[j];
      const body::AnatomicalAngles angles = body::toAnatomical(j, q);
      if (layout.count[j] == 1) {
        if (angles.flexion <= range.min_flexion + kOnLimit) limit_side[j][0] = -1;
        if (angles.flexion >= range.max_flexion - kOnLimit) limit_side[j][0] = +1;
        continue;
      }
      Eigen::Vector3d anatomical_normal[2];
      int count = 0;
      if (angles.twist >= range.max_twist - kOnLimit) anatomical_normal[count++] = {0, 0, 1};
      if (angles.twist <= range.min_twist + kOnLimit) anatomical_normal[count++] = {0, 0, -1};
      const double F = angles.flexion >= 0 ? range.max_flexion : -range.min_flexion;
      const double A = angles.abduction >= 0 ? range.max_abduction : -range.min_abduction;
      if (F > 0 && A > 0 && count < 2) {
        const double p = range.exponent;
        const double uf = std::abs(angles.flexion) / F, ua = std::abs(angles.abduction) / A;
        if (std::pow(uf, p) + std::pow(ua, p) >= 1.0 - 1e-6) {
          anatomical_normal[count++] = {
              std::copysign(p * std::pow(uf, p - 1) / F, angles.flexion),
              std::copysign(p * std::pow(ua, p - 1) / A, angles.abduction), 0.0};
        }
      }
      if (count == 0) continue;
      // d(flexion, abduction, twist) / d(local step), by forward differences.
      Eigen::Matrix3d d_angles;
      constexpr double kStep = 1e-7;
      for (int k = 0; k < 3; ++k) {
        const body::AnatomicalAngles moved = body::toAnatomical(
            j, q * body::axisAngleToQuaternion(kStep * Eigen::Vector3d::Unit(k)));
        d_angles.col(k) =
            Eigen::Vector3d(moved.flexion - angles.flexion, moved.abduction - angles.abduction,
                            moved.twist - angles.twist) /
            kStep;
      }
      for (int c = 0; c < count; ++c) {
        active_normal[j][active_count[j]++] = d_angles.transpose() * anatomical_normal[c];
      }
    }
  }

  void fillErrors(const body::JointTransforms& fk, const std::vector<IkGoal>& goals,
                  IkResult* result) const {
    result->goal_errors.resize(goals.size());
    result->converged = true;
    for (size_t i = 0; i < goals.size(); ++i) {
      result->goal_errors[i] = goalError(goals[i], fk);
      if (result->goal_errors[i] > tolerance(options, goals[i])) result->converged = false;
    }
  }

  IkResult solve(const body::Pose& start, const IkProblem& problem) {
    std::string why;
    if (!problem.isValid(&why)) throw InputError("IK problem: " + why);
    const std::vector<IkGoal>& goals = problem.goals;
    const body::Pose clamped_start = body::clampToLimits(start);
    const body::Pose reference = problem.reference ? *problem.reference : clamped_start;

    layout = IkDofLayout::forProblem(problem);
    const int n = layout.size;
    int m = 0;
    for (const IkGoal& g : goals) m += g.residualSize();
    row_weight.resize(m);
    for (int row = 0; const IkGoal& g : goals) {
      row_weight.segment(row, g.residualSize()).setConstant(g.weight);
      row += g.residualSize();
    }
    rho.resize(n);
    step_metric.resize(n);
    deviation.resize(n);
    for (int j = 0; j < body::kJointCount; ++j) {
      if (layout.count[j] == 1) hinge_axis[j] = body::jointAxes(j).flexion_axis;
    }

    // With an explicit reference the pull towards it matters even once the
    // goals are met, so the descent runs until C stops decreasing.
    const bool stop_when_met = !problem.reference.has_value();
    useStiffness(true);
    IkResult best = descend(clamped_start, reference, goals, stop_when_met);
    // Restarts, only when the goals were not met: from the same start
    // without the stiffness, then from the rest rotation of every moving
    // joint, the middle of each one's range and random points of the ranges,
    // each with the root moved rigidly onto the position goals.
    std::uint64_t random_state = 0x9E3779B97F4A7C15ull;  // the same seeds on every platform
    for (int restart = 1; restart <= options.restarts && !best.converged; ++restart) {
      body::Pose seed = clamped_start;
      for (int j = 0; j < body::kJointCount && restart > 1; ++j) {
        if (layout.count[j] == 0 || !body::jointRange(j).limited) continue;
        const body::JointRange& r = body::jointRange(j);
        if (restart == 2) {
          seed.rotation[j] = Eigen::Quaterniond::Identity();
        } else {
          // The middle of the range, then random points of the anatomical box.
          const double u = restart == 3 ? 0.5 : unitRandom(&random_state);
          const double v = restart == 3 ? 0.5 : unitRandom(&random_state);
          const double w = restart == 3 ? 0.5 : unitRandom(&random_state);
          seed.rotation[j] = body::clampJointToLimits(
              j, body::fromAnatomical(j, {r.min_flexion + u * (r.max_flexion - r.min_flexion),
                                          r.min_abduction + v * (r.max_abduction - r.min_abduction),
                                          r.min_twist + w * (r.max_twist - r.min_twist)}));
        }
      }
      if (restart > 1) alignRootRigidly(goals, &seed);
      // A restart looks for any solution: its steps ignore the stiffness
      // (which shapes the path from a given start), so stiff joints such as
      // the trunk move as freely as the limbs.
      useStiffness(false);
      IkResult candidate = descend(body::clampToLimits(seed), reference, goals, stop_when_met);
      // Compared by the objective with the stiffness, as the first descent.
      useStiffness(true);
      goalResiduals(body::forwardKinematics(skeleton, candidate.pose), goals, &trial_residual);
      candidate.cost = cost(candidate.pose, reference, trial_residual);
      candidate.iterations += best.iterations;
      if (candidate.cost < best.cost) {
        best = std::move(candidate);
      } else {
        best.iterations = candidate.iterations;
      }
    }
    return best;
  }

  // The rigid motion of the whole body (root rotation and translation, when
  // both are unknowns) that best maps the position goals' joints onto their
  // targets in the weighted least-squares sense (Kabsch), applied to `pose`.
  // Needs three position goals that are not collinear.
  void alignRootRigidly(const std::vector<IkGoal>& goals, body::Pose* pose) const {
    if (layout.translation < 0 || layout.count[body::kPelvis] != 3) return;
    const body::JointTransforms fk = body::forwardKinematics(skeleton, *pose);
    double total = 0.0;
    Eigen::Vector3d from_mean = Eigen::Vector3d::Zero(), to_mean = Eigen::Vector3d::Zero();
    int count = 0;
    for (const IkGoal& g : goals) {
      if (g.kind != GoalKind::kPosition) continue;
      total += g.weight;
      from_mean += g.weight * fk.position[g.joint];
      to_mean += g.weight * g.position;
      ++count;
    }
    if (count < 3) return;
    from_mean /= total;
    to_mean /= total;
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
    for (const IkGoal& g : goals) {
      if (g.kind != GoalKind::kPosition) continue;
      covariance +=
          g.weight * (g.position - to_mean) * (fk.position[g.joint] - from_mean).transpose();
    }
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(covariance,
                                                Eigen::ComputeFullU | Eigen::ComputeFullV);
    if (svd.singularValues()[1] < 1e-9 * std::max(1.0, svd.singularValues()[0])) return;
    Eigen::Matrix3d fix = Eigen::Matrix3d::Identity();
    fix(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
    const Eigen::Matrix3d turn = svd.matrixU() * fix * svd.matrixV().transpose();
    const Eigen::Vector3d pelvis = fk.position[body::kPelvis];
    pose->rotation[body::kPelvis] =
        (Eigen::Quaterniond(turn) * pose->rotation[body::kPelvis]).normalized();
    pose->translation += to_mean + turn * (pelvis - from_mean) - pelvis;
  }

  // Levenberg-Marquardt descent from `start` (within limits).
  IkResult descend(const body::Pose& start, const body::Pose& reference,
                   const std::vector<IkGoal>& goals, bool stop_when_met) {
    const int n = layout.size;
    IkResult result;
    result.pose = start;
    body::JointTransforms fk = body::forwardKinematics(skeleton, result.pose);
    goalResiduals(fk, goals, &residual);
    double current_cost = cost(result.pose, reference, residual);
    fillErrors(fk, goals, &result);
    double lambda2 = options.initial_damping;
    body::Pose trial;
    constexpr int kPasses = 4;  // re-solves per trial as limits hold or cut more joints

    while (!(stop_when_met && result.converged) && n > 0 &&
           result.iterations < options.max_iterations) {
      ++result.iterations;
      linearizeGoals(fk, goals, layout, &residual, &jacobian);
      computeDeviation(result.pose, reference);
      findActiveLimits(result.pose);
      bool accepted = false;
      while (!accepted && lambda2 <= options.max_damping) {
        releaseAll();
        for (int pass = 0; pass < kPasses; ++pass) {
          solveStep(lambda2);
          for (int hold = 1; hold < kPasses && holdPushedLimits(); ++hold) solveStep(lambda2);
          capStep();
          if (!takeStep(result.pose, &trial)) break;
        }
        if (!(step.lpNorm<Eigen::Infinity>() > 1e-15)) break;  // nothing can move
        const body::JointTransforms trial_fk = body::forwardKinematics(skeleton, trial);
        goalResiduals(trial_fk, goals, &trial_residual);
        const double trial_cost = cost(trial, reference, trial_residual);
        if (trial_cost < current_cost) {
          accepted = true;
          const double decrease = current_cost - trial_cost;
          const double previous_cost = current_cost;
          result.pose = trial;
          fk = trial_fk;
          std::swap(residual, trial_residual);
          current_cost = trial_cost;
          lambda2 = std::max(lambda2 * 0.1, options.min_damping);
          fillErrors(fk, goals, &result);
          if (decrease < options.function_tolerance * previous_cost) {
            result.cost = current_cost;
            return result;
          }
        } else {
          lambda2 *= 10.0;
        }
      }
      if (!accepted) break;
    }
    result.cost = current_cost;
    fillErrors(fk, goals, &result);
    return result;
  }
};

IkSolver::IkSolver(const body::Skeleton& skeleton, const IkOptions& options)
    : impl_(std::make_unique<Impl>()) {
  impl_->skeleton = skeleton;
  setOptions(options);
}

IkSolver::~IkSolver() = default;
IkSolver::IkSolver(IkSolver&&) noexcept = default;
IkSolver& IkSolver::operator=(IkSolver&&) noexcept = default;

const body::Skeleton& IkSolver::skeleton() const {
  return impl_->skeleton;
}
const IkOptions& IkSolver::options() const {
  return impl_->options;
}

void IkSolver::setOptions(const IkOptions& options) {
  std::string why;
  if (!options.isValid(&why)) throw InputError(why);
  impl_->options = options;
}

IkResult IkSolver::solve(const body::Pose& start, const IkProblem& problem) {
  return impl_->solve(start, problem);
}

IkResult solveIk(const body::Skeleton& skeleton, const body::Pose& start, const IkProblem& problem,
                 const IkOptions& options) {
  IkSolver solver(skeleton, options);
  return solver.solve(start, problem);
}

}  // namespace mannequin::kinematics
