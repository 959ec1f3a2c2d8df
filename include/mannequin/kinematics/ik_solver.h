// Damped-least-squares inverse kinematics with joint limits.
//
// Why: the same solver serves the IK handles of the editor (drag a hand
// while the feet stay pinned, 60 frames per second in the browser) and the
// fitting step of the sketch interpreter (make the joints' projections land
// on the predicted 2D joints while staying close to the lifted 3D pose).
//
// Objective over the pose x (joint rotations and root translation):
//
//   C(x) = sum_g w_g |r_g(x)|^2 + rho * sum_j k_j |log(q_ref,j^-1 q_j)|^2
//                                + rho_t * k_t |t - t_ref|^2
//
// with the goal residuals r_g of ik_goal.h, the reference pose (default: the
// start pose), the regularisation weights rho (per radian^2) and rho_t
// (per metre^2) and the joints' stiffness k_j, k_t; the sums run over the
// unknowns of ik_jacobian.h.
//
// Each iteration linearises the residuals (Jacobian J, m x n; weights
// W = diag(w), m x m; deviation from the reference d, n) and takes the
// Levenberg-Marquardt / damped-least-squares step
//
//   dq = (J^T W J + lambda^2 K + rho K)^-1 (J^T W e - rho K d),   e = -r,
//
// (K = diag of the joints' stiffness, 1 for a limb), solved as the n x n
// system when m > n and otherwise through the m x m identity
// dq = D^-1 (h + J^T (W^-1 + J D^-1 J^T)^-1 (e - J D^-1 h)) with
// D = (lambda^2 + rho) K and h = -rho K d (cheap: m is 3 per goal, n at most 59).
// The step is capped at max_step radians per joint and applied
// (q_j <- q_j exp(d_j)). Limits, so that every iterate (and the returned
// pose) is within them:
//   - a joint that sits on a limit (twist at an end of its interval, swing
//     on its superellipse, a hinge at an end) and whose step pushes out of
//     it has the outward normal of that limit held (its unknown in that
//     direction gets an infinite damping): it slides along the limit;
//   - a joint whose step crosses a limit is projected back into its range
//     with body::clampJointToLimits and fixed at that clamped step, and the
//     step of the others is solved again, so the rest of the chain makes up
//     for what the limit refused (up to 4 passes per trial);
//   - every moved joint of the trial pose is clamped.
// A trial that does not lower C is rejected and lambda^2 grows tenfold; an
// accepted one lowers lambda^2 tenfold.
//
// It stops when every goal is within its tolerance (only when no explicit
// reference is given: with one, the pull towards it matters even once the
// goals are met), when C stops decreasing (relative change below
// function_tolerance) or after max_iterations. Joints that move no goal keep
// their start rotation.
//
// The regulariser trades accuracy for naturalness: near a solution a goal
// misses by about rho k / w * (angle from the reference) / (lever arm);
// with the defaults that is at most some tens of micrometres per radian.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mannequin/body/forward_kinematics.h"
#include "mannequin/kinematics/ik_goal.h"

namespace mannequin::kinematics {

// How reluctant each joint is to move (see IkOptions::joint_stiffness): the
// trunk stiffer than the limbs, so a dragged hand moves the arm first.
body::JointArray<double> defaultJointStiffness();

struct IkOptions {
  int max_iterations = 100;
  double position_tolerance = 1e-4;     // metres: a position goal (or pin) closer than this is met
  double orientation_tolerance = 1e-3;  // radians
  double image_tolerance = 0.05;        // pixels
  double regularization = 1e-6;         // rho, pull towards the reference per radian^2
  double translation_regularization = 1e-6;  // rho_t, per metre^2
  double initial_damping = 1e-3;             // lambda^2 at the first iteration
  double min_damping = 1e-9;                 // lambda^2 never goes below this...
  double max_damping = 1e8;                  // ...and the solve gives up above this
  double max_step = 0.5;             // radians per joint (and metres of translation) per iteration
  double function_tolerance = 1e-6;  // stop when an accepted step lowers C by less than this * C
  // When the goals are not met, solve again up to this many times and keep
  // the lowest C (limits make the problem non-convex): from the same start
  // with every joint equally stiff, then from the rest pose of the moving
  // joints, the middle of their ranges and pseudo-random points of the
  // ranges (a fixed sequence: the same on every platform), each with the
  // root moved rigidly onto the position goals; restarts ignore
  // joint_stiffness. Use 0 for a drag, which must stay continuous.
  int restarts = 5;
  // Per joint (index 0: the global orientation) and for the root
  // translation: a factor > 0 on that joint's damping and regularisation.
  // The step is the least-norm one in the metric diag(stiffness), so a
  // stiffer joint takes a smaller share of the motion (a dragged hand moves
  // the arm before the spine). It changes which solution is found, not
  // whether the goals are met.
  body::JointArray<double> joint_stiffness = defaultJointStiffness();
  double translation_stiffness = 20.0;

  // Every number finite and positive, min_damping <= initial_damping <=
  // max_damping, max_iterations >= 1, restarts >= 0. Otherwise *why names the field.
  bool isValid(std::string* why = nullptr) const;
};

struct IkProblem {
  std::vector<IkGoal> goals;
  // The pose the regulariser pulls towards; the start pose when empty.
  std::optional<body::Pose> reference;
  // Which joints may rotate (index 0: the global orientation). All by default.
  body::JointArray<bool> free_joints;
  bool free_translation = true;  // may the root translate?

  IkProblem() { free_joints.fill(true); }
  // Every goal valid (IkGoal::isValid), the reference (if any) finite.
  bool isValid(std::string* why = nullptr) const;
};

struct IkResult {
  body::Pose pose;                  // within limits (body::withinLimits)
  std::vector<double> goal_errors;  // per goal, in order: metres, radians or pixels (ik_goal.h)
  int iterations = 0;               // linearisations, summed over the restarts
  bool converged = false;           // every goal within its tolerance
  double cost = 0.0;                // C at the returned pose
};

// A solver that keeps its Jacobian, normal-equation and FK buffers across
// solves: make one per drag (or per interpreter) and call solve() every
// frame with the previous frame's pose as the start. Not thread-safe; one
// solver per thread.
class IkSolver {
 public:
  // Throws InputError if the options are invalid.
  explicit IkSolver(const body::Skeleton& skeleton, const IkOptions& options = {});
  ~IkSolver();
  IkSolver(IkSolver&&) noexcept;
  IkSolver& operator=(IkSolver&&) noexcept;

  const body::Skeleton& skeleton() const;
  const IkOptions& options() const;
  void setOptions(const IkOptions& options);  // throws InputError if invalid

  // Solves from `start` (first clamped into the limits). Throws InputError
  // if the problem is invalid (IkProblem::isValid).
  IkResult solve(const body::Pose& start, const IkProblem& problem);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// One-off solve (a fresh IkSolver).
IkResult solveIk(const body::Skeleton& skeleton, const body::Pose& start, const IkProblem& problem,
                 const IkOptions& options = {});

}  // namespace mannequin::kinematics
