// Properties of the IK solver: reachable goals are met, limits always hold,
// unreachable goals end at the closest reachable point, pins stay put.
#include <algorithm>
#include <array>
#include <cmath>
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
using testing::trials;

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
  int count = 0, met = 0, within_limits = 0;
  double worst = 0.0;
  void add(const IkResult& r, double tol) {
    ++count;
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
    for (int trial = 0; trial < trials(500); ++trial) {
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
    std::printf("arm %d: %d / %d met within 1 mm, worst %.2e m\n", side, tally.met, tally.count,
                tally.worst);
    EXPECT_GE(tally.met, 0.99 * tally.count);
    EXPECT_EQ(tally.within_limits, tally.count);
  }
}

// Five goals at once (wrists, ankles, head) with the whole body free.
TEST(IkSolver, MeetsRandomReachableMultiGoalProblems) {
  std::mt19937_64 rng(12);
  IkSolver solver(skeleton());
  Tally tally;
  for (int trial = 0; trial < trials(1000); ++trial) {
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
  std::printf("multi-goal: %d / %d met within 1 mm, worst %.2e m\n", tally.met, tally.count,
              tally.worst);
  EXPECT_GE(tally.met, 0.99 * tally.count);
  EXPECT_EQ(tally.within_limits, tally.count);
}

// Both wrists, elbows, ankles and knees, the neck and the head at once, from
// the T-pose at the origin to a random pose in a random orientation.
TEST(IkSolver, MeetsTenGoalsAtOnceFromTheTPose) {
  std::mt19937_64 rng(13);
  IkSolver solver(skeleton());
  Tally tally;
  for (int trial = 0; trial < trials(500); ++trial) {
    const body::Pose target = randomPose(rng, /*random_root=*/true, {0.2, 0.9, -0.1});
    const body::JointTransforms fk = body::forwardKinematics(skeleton(), target);
    IkProblem problem;
    for (int j : {body::kLeftWrist, body::kRightWrist, body::kLeftElbow, body::kRightElbow,
                  body::kLeftAnkle, body::kRightAnkle, body::kLeftKnee, body::kRightKnee,
                  body::kHead, body::kNeck}) {
      problem.goals.push_back(positionGoal(j, fk.position[j]));
    }
    tally.add(solver.solve(body::Pose(), problem), 1e-3);
  }
  std::printf("ten goals: %d / %d met within 1 mm, worst %.2e m\n", tally.met, tally.count,
              tally.worst);
  EXPECT_GE(tally.met, 0.99 * tally.count);
  EXPECT_EQ(tally.within_limits, tally.count);
}

// Only the shoulder and elbow move; the goal is 2 m away in a direction the
// shoulder can point: the arm ends straight, pointing at the goal.
TEST(IkSolver, UnreachableGoalEndsAtTheClosestReachablePoint) {
  const body::Pose start = standingPose();
  const body::JointTransforms fk0 = body::forwardKinematics(skeleton(), start);
  const Eigen::Vector3d shoulder = fk0.position[body::kLeftShoulder];
  const double arm =
      (skeleton().rest[body::kLeftWrist] - skeleton().rest[body::kLeftShoulder]).norm();
  IkProblem problem;
  problem.free_joints.fill(false);
  problem.free_translation = false;
  problem.free_joints[body::kLeftShoulder] = problem.free_joints[body::kLeftElbow] = true;
  for (const Eigen::Vector3d& direction :
       {Eigen::Vector3d(0.3, 0.5, 1.0), Eigen::Vector3d(1.0, 0.2, 0.3),
        Eigen::Vector3d(0.5, -1.0, 0.4)}) {
    const Eigen::Vector3d goal = shoulder + 2.0 * direction.normalized();
    problem.goals = {positionGoal(body::kLeftWrist, goal)};
    const IkResult result = solveIk(skeleton(), start, problem);
    const body::JointTransforms fk = body::forwardKinematics(skeleton(), result.pose);
    EXPECT_TRUE(body::withinLimits(result.pose));
    EXPECT_NEAR(result.goal_errors[0], 2.0 - arm, 1e-3) << direction.transpose();
    const Eigen::Vector3d wrist_direction = (fk.position[body::kLeftWrist] - shoulder).normalized();
    EXPECT_GT(wrist_direction.dot(direction.normalized()), std::cos(1e-3));
    EXPECT_LT(body::toAnatomical(body::kLeftElbow, result.pose.rotation[body::kLeftElbow]).flexion,
              1e-3);
  }
}

// A goal behind the back, where the limits stop the arm: no pose within the
// limits (found by brute-force sampling) gets closer than the solver's.
TEST(IkSolver, GoalBeyondTheLimitsEndsNoFartherThanAnySampledPose) {
  std::mt19937_64 rng(5);
  const body::Pose start = standingPose();
  IkProblem problem;
  problem.free_joints.fill(false);
  problem.free_translation = false;
  for (int j : {body::kLeftCollar, body::kLeftShoulder, body::kLeftElbow}) {
    problem.free_joints[j] = true;
  }
  const body::JointTransforms fk0 = body::forwardKinematics(skeleton(), start);
  for (const Eigen::Vector3d& offset :
       {Eigen::Vector3d(-0.5, 0.1, -0.4), Eigen::Vector3d(-0.2, 0.6, -0.5),
        Eigen::Vector3d(-0.6, -0.3, -0.1)}) {
    const Eigen::Vector3d goal = fk0.position[body::kLeftShoulder] + offset;
    problem.goals = {positionGoal(body::kLeftWrist, goal)};
    const IkResult result = solveIk(skeleton(), start, problem);
    EXPECT_TRUE(body::withinLimits(result.pose));
    EXPECT_GT(result.goal_errors[0], 0.01) << "the test needs a goal the limits keep out of reach";
    double sampled = 1e9;
    for (int k = 0; k < trials(20000); ++k) {
      body::Pose pose = start;
      for (int j : {body::kLeftCollar, body::kLeftShoulder, body::kLeftElbow}) {
        pose.rotation[j] = randomJointRotation(j, rng);
      }
      sampled = std::min(
          sampled,
          (body::forwardKinematics(skeleton(), pose).position[body::kLeftWrist] - goal).norm());
    }
    EXPECT_LE(result.goal_errors[0], sampled + 1e-3) << offset.transpose();
  }
}

// Feet pinned (ankles and toes), the left wrist pulled to random places,
// reachable or not: the pins move less than 1 mm.
TEST(IkSolver, PinnedJointsStayWithinAMillimetre) {
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> box(-1.2, 1.2);
  IkSolver solver(skeleton());
  const std::vector<int> pinned = {body::kLeftAnkle, body::kRightAnkle, body::kLeftFoot,
                                   body::kRightFoot};
  double worst_pin = 0.0;
  int count = 0;
  for (int trial = 0; trial < trials(150); ++trial) {
    const body::Pose start = randomPose(rng, false, {0.0, 0.9, 0.0});
    const body::JointTransforms fk0 = body::forwardKinematics(skeleton(), start);
    IkProblem problem;
    problem.goals = pinGoals(fk0, pinned);
    problem.goals.push_back(
        positionGoal(body::kLeftWrist,
                     fk0.position[body::kPelvis] + Eigen::Vector3d(box(rng), box(rng), box(rng))));
    const IkResult result = solver.solve(start, problem);
    const body::JointTransforms fk = body::forwardKinematics(skeleton(), result.pose);
    for (int j : pinned) worst_pin = std::max(worst_pin, (fk.position[j] - fk0.position[j]).norm());
    EXPECT_TRUE(body::withinLimits(result.pose));
    ++count;
  }
  std::printf("pins: worst displacement %.2e m over %d trials\n", worst_pin, count);
  EXPECT_LT(worst_pin, 1e-3);
}

// A drag: the wrist moves 3 mm per frame for 300 frames with the feet pinned
// at the positions they had when the drag began; the solver is reused.
TEST(IkSolver, DragFollowsTheGoalWithoutThePinsCreeping) {
  IkOptions options;
  options.restarts = 0;
  IkSolver solver(skeleton(), options);
  body::Pose pose = standingPose();
  const body::JointTransforms fk0 = body::forwardKinematics(skeleton(), pose);
  IkProblem problem;
  problem.goals = pinGoals(fk0, {body::kLeftAnkle, body::kRightAnkle});
  problem.goals.push_back(positionGoal(body::kLeftWrist, fk0.position[body::kLeftWrist]));
  const Eigen::Vector3d direction = Eigen::Vector3d(0.2, 1.0, 0.6).normalized();
  double worst_goal = 0.0, largest_jump = 0.0;
  for (int frame = 1; frame <= 300; ++frame) {
    problem.goals.back().position = fk0.position[body::kLeftWrist] + 0.003 * frame * direction;
    const IkResult result = solver.solve(pose, problem);
    ASSERT_TRUE(body::withinLimits(result.pose)) << "frame " << frame;
    worst_goal = std::max(worst_goal, result.goal_errors.back());
    largest_jump = std::max(largest_jump, body::maxRotationDifference(pose, result.pose));
    pose = result.pose;
  }
  const body::JointTransforms fk = body::forwardKinematics(skeleton(), pose);
  EXPECT_LT((fk.position[body::kLeftAnkle] - fk0.position[body::kLeftAnkle]).norm(), 1e-3);
  EXPECT_LT((fk.position[body::kRightAnkle] - fk0.position[body::kRightAnkle]).norm(), 1e-3);
  EXPECT_LT(worst_goal, 1e-3);
  // Smooth: a 3 mm move never turns a joint by more than a few degrees.
  EXPECT_LT(largest_jump, 0.1);
}

TEST(IkSolver, MeetsReachableOrientationGoals) {
  std::mt19937_64 rng(19);
  IkSolver solver(skeleton());
  int met = 0, count = 0;
  for (int trial = 0; trial < trials(200); ++trial) {
    const body::Pose target = randomPose(rng, false, {0.0, 0.9, 0.0});
    const body::JointTransforms fk = body::forwardKinematics(skeleton(), target);
    IkProblem problem;
    problem.goals.push_back(orientationGoal(body::kLeftHand, fk.rotation[body::kLeftHand]));
    problem.goals.push_back(positionGoal(body::kLeftWrist, fk.position[body::kLeftWrist]));
    problem.goals.push_back(orientationGoal(body::kHead, fk.rotation[body::kHead]));
    const IkResult result = solver.solve(standingPose(), problem);
    EXPECT_TRUE(body::withinLimits(result.pose));
    ++count;
    if (result.goal_errors[0] < 1e-2 && result.goal_errors[1] < 1e-3 &&
        result.goal_errors[2] < 1e-2) {
      ++met;
    }
  }
  EXPECT_GE(met, 0.99 * count);
}

ImageCamera frontCamera() {
  ImageCamera camera;
  camera.rotation = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()).toRotationMatrix();
  camera.scale = 200.0;
  camera.offset = {256.0, 400.0};
  return camera;
}

TEST(ImageCamera, ProjectsWithImageVDown) {
  ImageCamera camera;
  camera.scale = 100;
  camera.offset = {10, 20};
  EXPECT_TRUE(camera.project({1.0, 2.0, 5.0}).isApprox(Eigen::Vector2d(110, -180)));
  const Eigen::Matrix<double, 2, 3> j = frontCamera().projectionJacobian();
  const Eigen::Vector3d p(0.3, -0.2, 0.7), d(1e-3, 2e-3, -1e-3);
  EXPECT_TRUE((frontCamera().project(p + d) - frontCamera().project(p)).isApprox(j * d, 1e-9));
  std::string why;
  camera.scale = 0;
  EXPECT_FALSE(camera.isValid(&why));
  EXPECT_NE(why.find("scale"), std::string::npos);
  camera.scale = 1;
  camera.rotation(0, 0) = 2;
  EXPECT_FALSE(camera.isValid(&why));
}

// The fitting step: 2D goals on all 24 joints (the projections of a random
// pose) from a perturbed start, with the start as the reference.
TEST(IkSolver, MeetsImageGoalsThroughAnOrthographicCamera) {
  std::mt19937_64 rng(23);
  const ImageCamera camera = frontCamera();
  IkSolver solver(skeleton());
  int met = 0, count = 0;
  for (int trial = 0; trial < trials(200); ++trial) {
    const body::Pose target = randomPose(rng, false, {0.0, 0.9, 0.0});
    const body::JointTransforms fk = body::forwardKinematics(skeleton(), target);
    IkProblem problem;
    for (int j = 0; j < body::kJointCount; ++j) {
      problem.goals.push_back(imageGoal(j, camera, camera.project(fk.position[j])));
    }
    // Start: every joint turned 0.15 rad about a random axis, then clamped.
    body::Pose start = target;
    std::normal_distribution<double> normal(0.0, 1.0);
    for (int j = 1; j < body::kJointCount; ++j) {
      const Eigen::Vector3d axis(normal(rng), normal(rng), normal(rng));
      start.rotation[j] = body::clampJointToLimits(
          j, target.rotation[j] * body::axisAngleToQuaternion(0.15 * axis.normalized()));
    }
    const IkResult result = solver.solve(start, problem);
    EXPECT_TRUE(body::withinLimits(result.pose));
    ++count;
    const double worst = *std::max_element(result.goal_errors.begin(), result.goal_errors.end());
    if (worst < 0.2) {
      ++met;
    } else {
      std::printf("image goals, trial %d: worst %.2f px after %d iterations\n", trial, worst,
                  result.iterations);
    }
  }
  EXPECT_GE(met, 0.99 * count);
}

TEST(IkSolver, RegularisationPullsTheFreeDirectionsTowardsTheReference) {
  // The head's image position leaves its depth free; a strong pull towards a
  // reference decides it.
  ImageCamera camera;  // looks along -z: depth is z
  camera.scale = 500.0;
  body::Pose reference = standingPose();
  reference.rotation[body::kSpine2] = body::fromAnatomical(body::kSpine2, {0.3, 0.0, 0.0});
  const body::JointTransforms fk_ref = body::forwardKinematics(skeleton(), reference);
  IkProblem problem;
  problem.free_translation = false;
  problem.goals = {imageGoal(body::kHead, camera, camera.project(fk_ref.position[body::kHead]))};
  problem.reference = reference;
  IkOptions options;
  options.regularization = 1e-2;
  const IkResult pulled = solveIk(skeleton(), standingPose(), problem, options);
  problem.reference.reset();
  const IkResult free = solveIk(skeleton(), standingPose(), problem, options);
  const double depth_ref = fk_ref.position[body::kHead].z();
  const double depth_pulled =
      body::forwardKinematics(skeleton(), pulled.pose).position[body::kHead].z();
  const double depth_free =
      body::forwardKinematics(skeleton(), free.pose).position[body::kHead].z();
  EXPECT_LT(std::abs(depth_pulled - depth_ref), 0.5 * std::abs(depth_free - depth_ref));
}

TEST(IkSolver, KeepsFixedJointsAndClampsAStartOutsideTheLimits) {
  body::Pose start = standingPose();
  start.rotation[body::kLeftElbow] =
      Eigen::Quaterniond(Eigen::AngleAxisd(-0.5, body::jointAxes(body::kLeftElbow).flexion_axis));
  start.rotation[body::kRightKnee] =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()));
  ASSERT_FALSE(body::withinLimits(start));
  IkProblem problem;
  problem.free_joints[body::kSpine1] = false;
  problem.goals = {positionGoal(body::kRightWrist, {-0.3, 1.6, 0.3})};
  const IkResult result = solveIk(skeleton(), start, problem);
  EXPECT_TRUE(body::withinLimits(result.pose));
  EXPECT_LT(result.goal_errors[0], 1e-3);
  EXPECT_TRUE(result.pose.rotation[body::kSpine1].isApprox(start.rotation[body::kSpine1]));
  // Joints that move no goal keep their (clamped) start rotation.
  EXPECT_TRUE(
      result.pose.rotation[body::kLeftShoulder].isApprox(start.rotation[body::kLeftShoulder]));
}

TEST(IkSolver, GoalsAlreadyMetNeedNoIteration) {
  const body::Pose start = standingPose();
  const body::JointTransforms fk = body::forwardKinematics(skeleton(), start);
  IkProblem problem;
  problem.goals = {positionGoal(body::kLeftWrist, fk.position[body::kLeftWrist])};
  const IkResult result = solveIk(skeleton(), start, problem);
  EXPECT_EQ(result.iterations, 0);
  EXPECT_TRUE(result.converged);
  EXPECT_EQ(body::maxRotationDifference(result.pose, start), 0.0);
}

TEST(IkSolver, ReusedSolverGivesTheSameResultAsAFreshOne) {
  std::mt19937_64 rng(29);
  IkSolver reused(skeleton());
  for (int trial = 0; trial < trials(20); ++trial) {
    const body::Pose target = randomPose(rng, false, {0.0, 0.9, 0.0});
    const body::JointTransforms fk = body::forwardKinematics(skeleton(), target);
    IkProblem problem;
    const int goal_count = 1 + trial % 4;
    for (int g = 0; g < goal_count; ++g) {
      const int j =
          std::array{body::kLeftWrist, body::kHead, body::kRightAnkle, body::kRightWrist}[g];
      problem.goals.push_back(positionGoal(j, fk.position[j]));
    }
    const IkResult a = reused.solve(standingPose(), problem);
    const IkResult b = solveIk(skeleton(), standingPose(), problem);
    EXPECT_EQ(body::maxRotationDifference(a.pose, b.pose), 0.0);
    EXPECT_EQ(a.iterations, b.iterations);
  }
}

TEST(IkOptions, ValidatesEveryField) {
  std::string why;
  EXPECT_TRUE(IkOptions{}.isValid(&why)) << why;
  IkOptions o;
  o.max_iterations = 0;
  EXPECT_FALSE(o.isValid(&why));
  EXPECT_NE(why.find("max_iterations"), std::string::npos);
  o = {};
  o.regularization = -1;
  EXPECT_FALSE(o.isValid(&why));
  EXPECT_NE(why.find("regularization"), std::string::npos);
  o = {};
  o.min_damping = 1.0;
  EXPECT_FALSE(o.isValid(&why));
  o = {};
  o.max_step = std::nan("");
  EXPECT_FALSE(o.isValid(&why));
  o = {};
  o.restarts = -1;
  EXPECT_FALSE(o.isValid(&why));
  EXPECT_THROW(IkSolver(skeleton(), o), InputError);
}

TEST(IkProblem, BadGoalsAreInputErrorsThatSayWhatIsWrong) {
  IkSolver solver(skeleton());
  IkProblem problem;
  problem.goals = {positionGoal(24, Eigen::Vector3d::Zero())};
  try {
    solver.solve(body::Pose(), problem);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("joint index"), std::string::npos) << e.what();
  }
  problem.goals = {positionGoal(body::kHead, Eigen::Vector3d::Zero(), 0.0)};
  EXPECT_THROW(solver.solve(body::Pose(), problem), InputError);
  problem.goals = {positionGoal(body::kHead, Eigen::Vector3d(std::nan(""), 0, 0))};
  EXPECT_THROW(solver.solve(body::Pose(), problem), InputError);
  problem.goals = {orientationGoal(body::kHead, Eigen::Quaterniond(0, 0, 0, 0))};
  EXPECT_THROW(solver.solve(body::Pose(), problem), InputError);
  ImageCamera bad;
  bad.scale = -1;
  problem.goals = {imageGoal(body::kHead, bad, Eigen::Vector2d::Zero())};
  EXPECT_THROW(solver.solve(body::Pose(), problem), InputError);
}

}  // namespace
}  // namespace mannequin::kinematics
