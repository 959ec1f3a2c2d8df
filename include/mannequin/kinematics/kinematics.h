// The kinematics module: inverse kinematics with joint limits and the
// forward-kinematics handles of the editor. Depends on body (and Eigen)
// only, so it compiles natively and to WebAssembly (wasm/, docs/kinematics.md).
//
// Where to start:
//
//   #include "mannequin/kinematics/kinematics.h"
//   namespace kin = mannequin::kinematics;
//   const body::Skeleton skeleton = body::Skeleton::fromShape(shape);
//   kin::IkProblem problem;
//   problem.goals.push_back(kin::positionGoal(body::kLeftWrist, {0.5, 0.4, 0.3}));
//   const body::JointTransforms fk = body::forwardKinematics(skeleton, pose);
//   for (const kin::IkGoal& pin : kin::pinGoals(fk, {body::kLeftAnkle, body::kRightAnkle}))
//     problem.goals.push_back(pin);
//   kin::IkResult result = kin::solveIk(skeleton, pose, problem);
//   // result.pose is within limits; result.goal_errors[i] is goal i's miss.
//
// For a drag keep one kin::IkSolver (options.restarts = 0, so the pose stays
// continuous) and call solve() every frame from the previous frame's result,
// with the pins taken once at the start of the drag. The joints' stiffness
// (IkOptions::joint_stiffness) decides how the motion is shared: by default
// the trunk is stiffer than the limbs.
//
//   ik_goal.h      goals (position, orientation, pin, 2D image point) and the
//                  orthographic camera of 2D goals; residual definitions
//   ik_solver.h    IkOptions, IkProblem, IkResult, IkSolver, solveIk: the
//                  damped-least-squares iteration and how limits are kept
//   ik_jacobian.h  the unknowns (3 per joint, 1 per hinge, root translation)
//                  and the analytic Jacobian
//   pose_handles.h rotate a joint about an axis (world, parent or local
//                  frame), mirror, symmetrise, reset
//
// Frames and units everywhere: metres, radians, the pose's world frame
// (+Y up, the figure faces +Z, its left is +X); image goals in pixels with
// v pointing down.
#pragma once

#include "mannequin/kinematics/ik_goal.h"
#include "mannequin/kinematics/ik_jacobian.h"
#include "mannequin/kinematics/ik_solver.h"
#include "mannequin/kinematics/pose_handles.h"
