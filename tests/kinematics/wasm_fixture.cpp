// Native side of the native-vs-WebAssembly comparison: solves a set of IK
// problems and FK-handle operations with the C++ library and writes every
// input and output to a JSON file; tests/kinematics/wasm_parity.mjs runs the
// same inputs through the wasm build and compares (within 1e-6).
//
// Usage: kinematics_wasm_fixture OUT.json
//
// Every number is written with round-trip precision and the native inputs
// are rebuilt from the written numbers (axis-angle -> quaternion exactly as
// the wasm side does), so both sides start from bit-identical inputs.
#include <cstdio>
#include <fstream>
#include <random>
#include <vector>

#include <nlohmann/json.hpp>

#include "mannequin/body/body.h"
#include "mannequin/kinematics/kinematics.h"

namespace {

using nlohmann::json;
namespace body = mannequin::body;
namespace kin = mannequin::kinematics;

constexpr int kGoalStride = 20;

json poseJson(const body::Pose& pose) {
  const body::AxisAngleVector aa = body::toAxisAngle(pose);
  return {{"axisAngle", std::vector<double>(aa.begin(), aa.end())},
          {"translation", {pose.translation.x(), pose.translation.y(), pose.translation.z()}}};
}

// The pose as the wasm side will see it: through its axis-angle numbers.
body::Pose roundTrip(const body::Pose& pose) {
  return body::fromAxisAngle(body::toAxisAngle(pose), pose.translation);
}

std::vector<double> positionsJson(const body::Skeleton& skeleton, const body::Pose& pose) {
  const body::JointTransforms fk = body::forwardKinematics(skeleton, pose);
  std::vector<double> out;
  for (const Eigen::Vector3d& p : fk.position) out.insert(out.end(), {p.x(), p.y(), p.z()});
  return out;
}

// The goal as the C API's record (wasm/mannequin_kinematics_wasm.cpp).
std::vector<double> goalRecord(const kin::IkGoal& g) {
  std::vector<double> r(kGoalStride, 0.0);
  r[1] = g.joint;
  r[2] = g.weight;
  switch (g.kind) {
    case kin::GoalKind::kPosition:
      r[0] = g.is_pin ? 3 : 0;
      r[3] = g.position.x(), r[4] = g.position.y(), r[5] = g.position.z();
      break;
    case kin::GoalKind::kOrientation:
      r[0] = 1;
      r[3] = g.orientation.x(), r[4] = g.orientation.y(), r[5] = g.orientation.z();
      r[6] = g.orientation.w();
      break;
    case kin::GoalKind::kImagePoint:
      r[0] = 2;
      r[3] = g.image_point.x(), r[4] = g.image_point.y();
      for (int i = 0; i < 3; ++i) {
        for (int k = 0; k < 3; ++k) r[5 + 3 * i + k] = g.camera.rotation(i, k);
      }
      r[14] = g.camera.scale;
      r[15] = g.camera.offset.x(), r[16] = g.camera.offset.y();
      break;
  }
  return r;
}

body::Pose randomPose(std::mt19937_64& rng, const Eigen::Vector3d& translation) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  body::Pose pose;
  for (int j = 1; j < body::kJointCount; ++j) {
    const body::JointRange& r = body::jointRange(j);
    const body::AnatomicalAngles a{
        r.min_flexion + unit(rng) * (r.max_flexion - r.min_flexion),
        r.min_abduction + unit(rng) * (r.max_abduction - r.min_abduction),
        r.min_twist + unit(rng) * (r.max_twist - r.min_twist)};
    pose.rotation[j] = body::clampJointToLimits(j, body::fromAnatomical(j, a));
  }
  pose.translation = translation;
  return pose;
}

body::Pose standingPose() {
  body::Pose pose;
  for (int j : {body::kLeftShoulder, body::kRightShoulder}) {
    pose.rotation[j] = body::fromAnatomical(j, {0.1, -1.3, 0.0});
  }
  for (int j : {body::kLeftElbow, body::kRightElbow}) {
    pose.rotation[j] = body::fromAnatomical(j, {0.3, 0.0, 0.0});
  }
  pose.translation = {0.0, 0.95, 0.0};
  return pose;
}

struct Case {
  std::string name;
  body::BodyShape shape;
  body::Pose start;
  kin::IkProblem problem;
  kin::IkOptions options;
  int frames = 1;  // > 1: a drag, goal 0 moves by `drag_step` per frame
  Eigen::Vector3d drag_step = Eigen::Vector3d::Zero();
};

json runCase(Case c) {
  c.start = roundTrip(c.start);
  if (c.problem.reference) c.problem.reference = roundTrip(*c.problem.reference);
  const body::Skeleton skeleton = body::Skeleton::fromShape(c.shape);
  kin::IkSolver solver(skeleton, c.options);
  body::Pose pose = c.start;
  kin::IkResult result;
  const Eigen::Vector3d first_goal = c.problem.goals[0].position;
  for (int frame = 1; frame <= c.frames; ++frame) {
    if (c.frames > 1) c.problem.goals[0].position = first_goal + frame * c.drag_step;
    result = solver.solve(pose, c.problem);
    pose = result.pose;
  }
  json goals = json::array();
  c.problem.goals[0].position = first_goal;
  for (const kin::IkGoal& g : c.problem.goals) goals.push_back(goalRecord(g));
  json j = {
      {"name", c.name},
      {"shape",
       {c.shape.stature, c.shape.arm_length, c.shape.leg_length, c.shape.shoulder_width,
        c.shape.hip_width, c.shape.head_size, c.shape.girth}},
      {"start", poseJson(c.start)},
      {"goals", goals},
      {"freeJoints", std::vector<bool>(c.problem.free_joints.begin(), c.problem.free_joints.end())},
      {"freeTranslation", c.problem.free_translation},
      {"options",
       {{"maxIterations", c.options.max_iterations},
        {"positionTolerance", c.options.position_tolerance},
        {"orientationTolerance", c.options.orientation_tolerance},
        {"imageTolerance", c.options.image_tolerance},
        {"regularization", c.options.regularization},
        {"translationRegularization", c.options.translation_regularization},
        {"initialDamping", c.options.initial_damping},
        {"minDamping", c.options.min_damping},
        {"maxDamping", c.options.max_damping},
        {"maxStep", c.options.max_step},
        {"functionTolerance", c.options.function_tolerance},
        {"restarts", c.options.restarts}}},
      {"frames", c.frames},
      {"dragStep", {c.drag_step.x(), c.drag_step.y(), c.drag_step.z()}},
      {"result", poseJson(result.pose)},
      {"positions", positionsJson(skeleton, result.pose)},
      {"errors", result.goal_errors},
      {"iterations", result.iterations},
      {"converged", result.converged}};
  if (c.problem.reference) j["reference"] = poseJson(*c.problem.reference);
  return j;
}

std::vector<Case> solveCases() {
  std::vector<Case> cases;
  const body::Skeleton skeleton = body::Skeleton::fromShape({});
  std::mt19937_64 rng(2024);

  {  // Drag a wrist for 40 frames with both ankles pinned, the solver reused.
    Case c;
    c.name = "drag_left_wrist_ankles_pinned";
    c.start = standingPose();
    c.options.restarts = 0;
    const body::JointTransforms fk = body::forwardKinematics(skeleton, roundTrip(c.start));
    c.problem.goals.push_back(kin::positionGoal(body::kLeftWrist, fk.position[body::kLeftWrist]));
    for (const kin::IkGoal& pin : kin::pinGoals(fk, {body::kLeftAnkle, body::kRightAnkle})) {
      c.problem.goals.push_back(pin);
    }
    c.frames = 40;
    c.drag_step = {0.001, 0.004, 0.003};
    cases.push_back(c);
  }
  for (int k = 0; k < 4; ++k) {  // Five goals from a random start to a random pose's joints.
    Case c;
    c.name = "multi_goal_" + std::to_string(k);
    c.shape.stature = 1.6 + 0.1 * k;
    c.start = randomPose(rng, {0.1, 0.8, 0.0});
    const body::Skeleton s = body::Skeleton::fromShape(c.shape);
    const body::JointTransforms fk = body::forwardKinematics(s, randomPose(rng, {0.0, 0.9, 0.1}));
    for (int j :
         {body::kLeftWrist, body::kRightWrist, body::kLeftAnkle, body::kRightAnkle, body::kHead}) {
      c.problem.goals.push_back(kin::positionGoal(j, fk.position[j]));
    }
    cases.push_back(c);
  }
  {  // Orientation and image goals, a reference pose, fixed joints, no translation.
    Case c;
    c.name = "orientation_image_reference";
    c.start = standingPose();
    body::Pose target = randomPose(rng, {0.0, 0.95, 0.0});
    target.rotation[body::kSpine1].setIdentity();  // spine1 is fixed below: keep it reachable
    const body::JointTransforms fk = body::forwardKinematics(skeleton, target);
    kin::ImageCamera camera;
    camera.rotation = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitY()).toRotationMatrix();
    camera.scale = 220;
    camera.offset = {256, 380};
    c.problem.goals.push_back(kin::orientationGoal(body::kHead, fk.rotation[body::kHead], 2.0));
    for (int j : {body::kLeftElbow, body::kRightKnee, body::kLeftWrist, body::kRightAnkle}) {
      c.problem.goals.push_back(kin::imageGoal(j, camera, camera.project(fk.position[j]), 0.5));
    }
    // The reference is the target itself: a unique optimum the descent
    // reaches tightly. (Where the optimum is flat, e.g. a reference that
    // disagrees with the goals, where a descent stops depends on rounding,
    // and native and wasm libm round differently in the last bit.)
    c.problem.reference = target;
    c.problem.free_joints[body::kSpine1] = false;
    c.problem.free_translation = false;
    c.options.regularization = 1e-3;
    c.options.joint_stiffness[body::kLeftShoulder] = 3.0;
    c.options.translation_stiffness = 2.0;
    cases.push_back(c);
  }
  {  // An unreachable goal: the arm ends stretched towards it.
    Case c;
    c.name = "unreachable_wrist";
    c.start = standingPose();
    c.problem.free_joints.fill(false);
    for (int j : {body::kRightCollar, body::kRightShoulder, body::kRightElbow}) {
      c.problem.free_joints[j] = true;
    }
    c.problem.free_translation = false;
    c.problem.goals.push_back(kin::positionGoal(body::kRightWrist, {-2.0, 1.5, 1.0}));
    cases.push_back(c);
  }
  return cases;
}

// FK handles: each operation on a fixed pose, in sequence.
json handleCases() {
  std::mt19937_64 rng(77);
  body::Pose pose = roundTrip(randomPose(rng, {0.2, 0.9, -0.1}));
  const body::Pose start = pose;
  json steps = json::array();
  auto record = [&](json op) {
    op["after"] = poseJson(pose);
    steps.push_back(op);
    pose = roundTrip(pose);  // what the next step starts from on the wasm side too
  };
  pose = kin::rotateJoint(pose, body::kLeftShoulder, {0.2, 0.3, 1.0}, -0.4,
                          kin::RotationFrame::kWorld);
  record({{"op", "rotateJoint"},
          {"joint", body::kLeftShoulder},
          {"axis", {0.2, 0.3, 1.0}},
          {"angle", -0.4},
          {"frame", "world"}});
  pose = kin::rotateJoint(pose, body::kSpine2, {0.0, 1.0, 0.0}, 0.1, kin::RotationFrame::kLocal);
  record({{"op", "rotateJoint"},
          {"joint", body::kSpine2},
          {"axis", {0.0, 1.0, 0.0}},
          {"angle", 0.1},
          {"frame", "local"}});
  pose =
      kin::rotateJoint(pose, body::kRightElbow, {0.0, 1.0, 0.0}, 2.0, kin::RotationFrame::kParent);
  record({{"op", "rotateJoint"},
          {"joint", body::kRightElbow},
          {"axis", {0.0, 1.0, 0.0}},
          {"angle", 2.0},
          {"frame", "parent"}});
  pose = kin::mirroredPose(pose);
  record({{"op", "mirror"}});
  pose = kin::symmetrizedPose(pose, body::Side::kRight);
  record({{"op", "symmetrize"}, {"source", "right"}});
  pose = kin::resetSubtree(pose, body::kLeftHip);
  record({{"op", "resetSubtree"}, {"joint", body::kLeftHip}});
  return {{"start", poseJson(start)}, {"steps", steps}};
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUT.json\n", argv[0]);
    return 2;
  }
  json out = {{"format", "mannequin-kinematics-parity/1"}, {"cases", json::array()}};
  for (const Case& c : solveCases()) out["cases"].push_back(runCase(c));
  out["handles"] = handleCases();
  std::ofstream file(argv[1]);
  file << out.dump(1) << "\n";
  if (!file) {
    std::fprintf(stderr, "cannot write %s\n", argv[1]);
    return 1;
  }
  std::printf("wrote %zu IK cases and %zu handle steps to %s\n", out["cases"].size(),
              out["handles"]["steps"].size(), argv[1]);
  return 0;
}
