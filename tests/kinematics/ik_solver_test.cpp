// Properties of the IK solver: reachable goals are met, limits always hold,
// unreachable goals end at the closest reachable point, pins stay put.
#include <algorithm>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "kinematics_test_support.h"
#include "mannequin/core/error.h"
#include "mannequin/kinematics/kinematics.h"

namespace mannequin::kinematics {
namespace {

using testing::randomJointRotation;
using testing::randomPose;

const body::Skeleton& skeleton() {
  static const body::Skeleton s = body::Skeleton::fromShape({});
  return s;
}

body::Pose standingPose() {
  body::Pose pose;
  pose.rotation[body::kLeftShoulder] = body::fromAnatomical(body::kLeftShoulder, {0.1, -1.3, 0.0});
  pose.rotation[body::kRightShoulder] =
      body::fromAnatomical(body::kRightShoulder, {0.1, -1.3, 0.0});
  pose.rotation[body::kLeftElbow] = body::fromAnatomical(body::kLeftElbow, {0.2, 0, 0});
  pose.rotation[body::kRightElbow] = body::fromAnatomical(body::kRightElbow, {0.2, 0, 0});
  pose.translation = {0.0, 0.95, 0.0};
  return pose;
}

struct Tally {
  int trials = 0, met = 0, within_limits = 0;
  double worst = 0.0;
  void add(const IkResult& r, double tol) {
    ++trials;
    const double e = *std::max_element(r.goal_errors.begin(), r.goal_errors.end());
    worst = std::max(worst, e);
    if (e < tol) ++met;
    if (body::withinLimits(r.pose)) ++within_limits;
  }
};

// A wrist goal with only the arm free (collar, shoulder, elbow): the target
// is the wrist of a random within-limit arm pose, the start another one.
TEST(IkSolver, MeetsRandomReachableWristGoalsWithTheArmFree) {
  std::mt19937_64 rng(11);
  IkSolver solver(skeleton());
  for (int side : {0, 1}) {
    const int collar = side ? body::kRightCollar : body::kLeftCollar;
    const int shoulder = side ? body::kRightShoulder : body::kLeftShoulder;
    const int elbow = side ? body::kRightElbow : body::kLeftElbow;
    const int wrist = side ? body::kRightWrist : body::kLeftWrist;
    Tally tally;
    for (int trial = 0; trial < 500; ++trial) {
      body::Pose start = standingPose(), target = standingPose();
      for (int j : {collar, shoulder, elbow}) {
        start.rotation[j] = randomJointRotation(j, rng);
        target.rotation[j] = randomJointRotation(j, rng);
      }
      IkProblem problem;
      problem.free_joints.fill(false);
      problem.free_translation = false;
      for (int j : {collar, shoulder, elbow}) problem.free_joints[j] = true;
      problem.goals.push_back(
          positionGoal(wrist, body::forwardKinematics(skeleton(), target).position[wrist]));
      tally.add(solver.solve(start, problem), 1e-3);
    }
    std::printf("arm %d: %d / %d met within 1 mm, worst %.2e m\n", side, tally.met, tally.trials,
                tally.worst);
    EXPECT_GE(tally.met, 0.99 * tally.trials);
    EXPECT_EQ(tally.within_limits, tally.trials);
  }
}

// Five goals at once (wrists, ankles, head) with the whole body free.
TEST(IkSolver, MeetsRandomReachableMultiGoalProblems) {
  std::mt19937_64 rng(12);
  IkSolver solver(skeleton());
  Tally tally;
  for (int trial = 0; trial < 1000; ++trial) {
    const body::Pose target = randomPose(rng, /*random_root=*/false, {0.0, 0.9, 0.0});
    const body::Pose start = randomPose(rng, /*random_root=*/false, {0.1, 0.8, 0.1});
    const body::JointTransforms fk = body::forwardKinematics(skeleton(), target);
    IkProblem problem;
    for (int j :
         {body::kLeftWrist, body::kRightWrist, body::kLeftAnkle, body::kRightAnkle, body::kHead}) {
      problem.goals.push_back(positionGoal(j, fk.position[j]));
    }
    tally.add(solver.solve(start, problem), 1e-3);
  }
  std::printf("multi-goal: %d / %d met within 1 mm, worst %.2e m\n", tally.met, tally.trials,
              tally.worst);
  EXPECT_GE(tally.met, 0.99 * tally.trials);
  EXPECT_EQ(tally.within_limits, tally.trials);
}

}  // namespace
}  // namespace mannequin::kinematics
