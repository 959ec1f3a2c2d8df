#include "mannequin/poses/pose_library.h"

#include <set>

#include <gtest/gtest.h>

#include "mannequin/core/error.h"

namespace mannequin::poses {
namespace {

TEST(PoseLibrary, HasTheRequiredPosesWithUniqueSnakeCaseNames) {
  const auto& poses = builtinPoses();
  EXPECT_GE(poses.size(), 60u);
  std::set<std::string> names;
  for (const KeyPose& k : poses) {
    EXPECT_TRUE(names.insert(k.name).second) << "duplicate " << k.name;
    EXPECT_FALSE(k.description.empty()) << k.name;
  }
  for (const char* required : {"t_pose", "stand", "walk", "run", "sit_chair", "kneel"}) {
    EXPECT_TRUE(names.count(required)) << "missing preset " << required;
  }
}

TEST(PoseLibrary, EveryPoseIsWithinTheJointLimits) {
  for (const KeyPose& k : builtinPoses()) {
    const auto violations = body::limitViolations(k.pose);
    EXPECT_TRUE(violations.empty()) << k.name << ": " << (violations.empty() ? "" : violations.front());
    EXPECT_TRUE(body::withinLimits(body::mirrorPose(k.pose))) << k.name << " mirrored";
  }
}

TEST(PoseLibrary, GroundedPosesStandOnTheFloor) {
  const body::BodyShape shape;
  const body::PrimitiveBody primitives = body::buildPrimitiveBody(shape);
  const body::Skeleton skeleton = body::Skeleton::fromShape(shape);
  for (const KeyPose& k : builtinPoses()) {
    if (!k.grounded) continue;
    const body::Mesh mesh = body::posedMesh(primitives, skeleton, placeKeyPose(k, shape));
    EXPECT_NEAR(mesh.vertices.col(1).minCoeff(), 0.0, 0.01) << k.name;
  }
  // The T-pose pelvis is at standing height, about 0.55 of the stature.
  const body::Pose t = placeKeyPose(builtinPose("t_pose"), shape);
  EXPECT_NEAR(t.translation.y(), 0.55 * shape.stature, 0.03);
}

TEST(PoseLibrary, FileFormatRoundTripsAndRejectsMistakes) {
  const KeyPose& walk = builtinPose("walk");
  const KeyPose back = keyPoseFromJson(keyPoseToJson(walk), "round trip");
  EXPECT_LT(body::maxRotationDifference(walk.pose, back.pose), 1e-6);
  EXPECT_THROW(builtinPose("moonwalk"), InputError);
  KeyPose added = walk;
  added.set = "extended";
  EXPECT_EQ(keyPoseFromJson(keyPoseToJson(added), "round trip").set, "extended");
  EXPECT_EQ(keyPoseFromJson(keyPoseToJson(walk), "round trip").set, "core");
  using nlohmann::json;
  const json bad[] = {
      json::parse(R"({"name": "Bad Name"})"),
      json::parse(R"({"name": "x", "joints": {"left_thumb": {"flexion": 10}}})"),
      json::parse(R"({"name": "x", "joints": {"left_knee": {"abduction": 10}}})"),
      json::parse(R"({"name": "x", "joints": {"left_knee": {"flexion": "ten"}}})"),
      json::parse(R"({"name": "x", "translation": [0, 1]})"),
      json::parse(R"({"name": "x", "colour": "red"})"),
      json::parse(R"({"name": "x", "set": "mine"})"),
      json::parse(R"([1, 2, 3])"),
  };
  for (const json& j : bad) EXPECT_THROW(keyPoseFromJson(j, "test"), InputError) << j.dump();
}

TEST(PoseLibrary, AnglesMeanWhatTheDocsSay) {
  // walk: the left thigh swings forward (+Z), the right one back.
  const body::BodyShape shape;
  const auto fk = body::forwardKinematics(body::Skeleton::fromShape(shape), placeKeyPose(builtinPose("walk"), shape));
  EXPECT_GT(fk.position[body::kLeftKnee].z(), fk.position[body::kLeftHip].z() + 0.05);
  EXPECT_LT(fk.position[body::kRightAnkle].z(), fk.position[body::kRightHip].z() - 0.05);
}

}  // namespace
}  // namespace mannequin::poses
