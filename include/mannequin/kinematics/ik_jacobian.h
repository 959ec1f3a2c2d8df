// The unknowns of an IK solve and the analytic Jacobian of the goal
// residuals with respect to them. The solver (ik_solver.h) is built on
// these; they are public so tests can check the derivatives against finite
// differences and so a caller can build another solver on the same maths.
//
// Parametrisation. A step moves each free joint by a small rotation vector
// d_j in the joint's own (child) frame, and the root by a translation t:
//
//   q_j <- q_j * exp(d_j),    translation <- translation + t.
//
// A free joint has 3 unknowns (d_j along its local x, y, z) unless it is a
// hinge (elbow, knee, hand, foot: zero abduction and twist range), which has
// one: the angle about its flexion axis a1, d_j = theta * a1. Since a hinge
// rotation is exp(f * a1) and a1 is fixed by it, this is exactly f <- f + theta.
// Joint 0 (the pelvis) is the global orientation. Only free joints that move
// some goal are unknowns; translation is an unknown when it is free and some
// goal is a position or image goal.
//
// Jacobian columns. With R_a, p_a joint a's world rotation and position and
// u a local unknown axis of a, the world angular velocity is w = R_a u, and
// for a goal on joint j below a (a a strict ancestor of j):
//
//   d p_j / d theta = w x (p_j - p_a)
//   d p_j / d t     = I (translation)
//
// For an orientation goal the joint's own rotation counts too (a = j
// included) and d r / d theta = Jl^-1(r) w, where r = log(R_j R_target^-1)
// and Jl^-1 is the inverse left Jacobian of SO(3):
//
//   Jl^-1(r) = I - [r]x / 2 + (1/|r|^2 - (1 + cos|r|) / (2 |r| sin|r|)) [r]x^2.
//
// For an image goal d r / d p_j = P = [R.row(0); -R.row(1)] (camera rows,
// v flipped), applied to the position columns.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "mannequin/kinematics/ik_goal.h"

namespace mannequin::kinematics {

struct IkProblem;

// Where the unknowns of a problem sit in the step vector (size n).
struct IkDofLayout {
  int size = 0;                 // n
  int translation = -1;         // index of the first of 3 translation unknowns, or -1
  body::JointArray<int> first;  // index of joint j's first unknown, or -1 if it does not move
  body::JointArray<int> count;  // 0, 1 (hinge) or 3

  // The layout for `problem`: translation first (if it moves), then the
  // moving joints in layout order (parents before children).
  static IkDofLayout forProblem(const IkProblem& problem);
};

// True for joints whose limits leave only flexion (elbow, knee, hand, foot).
bool isHingeJoint(int joint);

// Local axis (unit, joint frame) of joint j's k-th unknown: the flexion axis
// of a hinge, else e_k.
Eigen::Vector3d dofAxis(int joint, int k);

// Stacked unweighted residuals of the goals at a posed skeleton (m = sum of
// residualSize(), in goal order, units as in ik_goal.h) and their Jacobian
// (m x n) for `layout`. Outputs are resized only if their size changes, so
// buffers kept across calls are reused.
void linearizeGoals(const body::JointTransforms& transforms, const std::vector<IkGoal>& goals,
                    const IkDofLayout& layout, Eigen::VectorXd* residual,
                    Eigen::MatrixXd* jacobian);

// Only the residuals (m).
void goalResiduals(const body::JointTransforms& transforms, const std::vector<IkGoal>& goals,
                   Eigen::VectorXd* residual);

// The pose after a step (n unknowns, radians and metres) without limits:
// q_j <- q_j * exp(d_j), translation += t.
body::Pose applyStep(const body::Pose& pose, const IkDofLayout& layout,
                     const Eigen::VectorXd& step);

// Inverse left Jacobian of SO(3) at rotation vector r (3 x 3).
Eigen::Matrix3d inverseLeftJacobianSO3(const Eigen::Vector3d& r);

}  // namespace mannequin::kinematics
