// IK budgets (architecture.md section 6): one solve with 4 goals and 2 pins
// starting from the previous frame's pose, as during a drag, under 1 ms.
//
// Reported per benchmark: the usual mean time per solve, plus counters
// median_us / p95_us over the frames (the budget is on the median) and the
// mean iterations and misses, so a faster but worse solver shows.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include <benchmark/benchmark.h>

#include "mannequin/body/body.h"
#include "mannequin/kinematics/kinematics.h"

namespace mannequin::kinematics {
namespace {

// Standing, arms down by the sides, elbows slightly bent, feet on y = 0.
body::Pose standingPose(const body::BodyShape& shape) {
  body::Pose pose;
  for (int j : {body::kLeftShoulder, body::kRightShoulder}) {
    pose.rotation[j] = body::fromAnatomical(j, {0.1, -1.3, 0.0});
  }
  for (int j : {body::kLeftElbow, body::kRightElbow}) {
    pose.rotation[j] = body::fromAnatomical(j, {0.3, 0.0, 0.0});
  }
  pose.translation = {0.0, body::pelvisHeight(shape), 0.0};
  return pose;
}

struct Frames {
  std::vector<double> seconds;
  double iterations = 0, worst_goal_mm = 0;
  int solves = 0;

  void report(benchmark::State& state) {
    std::sort(seconds.begin(), seconds.end());
    state.counters["median_us"] = 1e6 * seconds[seconds.size() / 2];
    state.counters["p95_us"] = 1e6 * seconds[seconds.size() * 95 / 100];
    state.counters["iterations"] = iterations / solves;
    state.counters["worst_miss_mm"] = worst_goal_mm;
  }
};

// The drag: the left wrist follows a circle of radius 15 cm in front of the
// chest at 3 mm per frame; the right wrist, the head and the pelvis hold
// their places; both ankles are pinned. Every frame is reachable. With
// `overreach`, the circle is 25 cm further forward: the wrist cannot get
// there without moving the head, so every frame is a compromise between
// goals (the slow case of a damped least-squares solver).
void dragFrames(benchmark::State& state, bool overreach) {
  const body::BodyShape shape;
  const body::Skeleton skeleton = body::Skeleton::fromShape(shape);
  IkOptions options;
  options.restarts = 0;  // a drag stays continuous (ik_solver.h)
  IkSolver solver(skeleton, options);
  body::Pose pose = standingPose(shape);
  const body::JointTransforms start = body::forwardKinematics(skeleton, pose);

  IkProblem problem;
  const Eigen::Vector3d centre =
      start.position[body::kLeftWrist] + Eigen::Vector3d(0, 0.25, overreach ? 0.55 : 0.3);
  const double radius = 0.15, step = 0.003;
  problem.goals.push_back(positionGoal(body::kLeftWrist, centre + Eigen::Vector3d(radius, 0, 0)));
  for (int j : {body::kRightWrist, body::kHead, body::kPelvis}) {
    problem.goals.push_back(positionGoal(j, start.position[j]));
  }
  for (const IkGoal& pin : pinGoals(start, {body::kLeftAnkle, body::kRightAnkle})) {
    problem.goals.push_back(pin);
  }
  pose = solver.solve(pose, problem).pose;  // onto the circle before timing

  double angle = 0;
  Frames frames;
  for (auto _ : state) {
    angle += step / radius;
    problem.goals[0].position =
        centre + radius * Eigen::Vector3d(std::cos(angle), std::sin(angle), 0.0);
    const auto t0 = std::chrono::steady_clock::now();
    IkResult result = solver.solve(pose, problem);
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(result);
    pose = result.pose;
    frames.seconds.push_back(std::chrono::duration<double>(t1 - t0).count());
    frames.iterations += result.iterations;
    ++frames.solves;
    frames.worst_goal_mm = std::max(frames.worst_goal_mm, 1e3 * result.goal_errors[0]);
  }
  frames.report(state);
}

void BM_DragFrame4Goals2Pins(benchmark::State& state) {
  dragFrames(state, false);
}
BENCHMARK(BM_DragFrame4Goals2Pins)->Unit(benchmark::kMicrosecond);

void BM_DragFrame4Goals2PinsOverreach(benchmark::State& state) {
  dragFrames(state, true);
}
BENCHMARK(BM_DragFrame4Goals2PinsOverreach)->Unit(benchmark::kMicrosecond);

// A one-off solve from the T-pose: both wrists and both ankles to the
// places they have in the standing pose (a large change).
void BM_OneOffSolveFromTPose(benchmark::State& state) {
  const body::BodyShape shape;
  const body::Skeleton skeleton = body::Skeleton::fromShape(shape);
  const body::Pose target = standingPose(shape);
  const body::JointTransforms fk = body::forwardKinematics(skeleton, target);
  IkProblem problem;
  for (int j : {body::kLeftWrist, body::kRightWrist, body::kLeftAnkle, body::kRightAnkle}) {
    problem.goals.push_back(positionGoal(j, fk.position[j]));
  }
  body::Pose start;
  start.translation = target.translation;
  Frames frames;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    IkResult result = solveIk(skeleton, start, problem);
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(result);
    frames.seconds.push_back(std::chrono::duration<double>(t1 - t0).count());
    frames.iterations += result.iterations;
    ++frames.solves;
    frames.worst_goal_mm =
        std::max(frames.worst_goal_mm,
                 1e3 * *std::max_element(result.goal_errors.begin(), result.goal_errors.end()));
  }
  frames.report(state);
}
BENCHMARK(BM_OneOffSolveFromTPose)->Unit(benchmark::kMicrosecond);

// The interpreter's fitting step: 2D goals on all 24 joints through an
// orthographic camera, a pull towards the lifted pose (here: the start).
void BM_Fit24ImageGoals(benchmark::State& state) {
  const body::BodyShape shape;
  const body::Skeleton skeleton = body::Skeleton::fromShape(shape);
  body::Pose target = standingPose(shape);
  target.rotation[body::kLeftHip] = body::fromAnatomical(body::kLeftHip, {0.6, 0.1, 0.0});
  target.rotation[body::kLeftKnee] = body::fromAnatomical(body::kLeftKnee, {0.8, 0.0, 0.0});
  target.rotation[body::kRightShoulder] =
      body::fromAnatomical(body::kRightShoulder, {1.2, -0.3, 0.2});
  const body::JointTransforms fk = body::forwardKinematics(skeleton, target);
  ImageCamera camera;
  camera.rotation = Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitY()).toRotationMatrix();
  camera.scale = 250;
  camera.offset = {256, 300};
  IkProblem problem;
  for (int j = 0; j < body::kJointCount; ++j) {
    problem.goals.push_back(imageGoal(j, camera, camera.project(fk.position[j])));
  }
  const body::Pose start = standingPose(shape);
  IkSolver solver(skeleton);
  Frames frames;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    IkResult result = solver.solve(start, problem);
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(result);
    frames.seconds.push_back(std::chrono::duration<double>(t1 - t0).count());
    frames.iterations += result.iterations;
    ++frames.solves;
    frames.worst_goal_mm = std::max(
        frames.worst_goal_mm,
        *std::max_element(result.goal_errors.begin(), result.goal_errors.end()));  // pixels
  }
  frames.report(state);
}
BENCHMARK(BM_Fit24ImageGoals)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace mannequin::kinematics
