#include "mannequin/export/pose_json.h"

#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "mannequin/core/error.h"

namespace mannequin::exporter {
namespace {

PoseDocument randomDocument(unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0, 0.7);
  PoseDocument doc;
  for (auto& q : doc.pose.rotation) q = body::axisAngleToQuaternion(Eigen::Vector3d(n(rng), n(rng), n(rng)));
  doc.pose.translation = {n(rng), 1 + n(rng), n(rng)};
  doc.shape.stature = 1.62;
  doc.shape.girth = 1.2;
  doc.image[body::kHead] = Eigen::Vector2d(120.5, 33.25);
  doc.extra["timing_ms"] = {{"total", 12.5}};
  return doc;
}

TEST(PoseJson, ExportThenImportGivesTheSamePose) {
  for (unsigned seed = 0; seed < 20; ++seed) {
    const PoseDocument doc = randomDocument(seed);
    const std::string text = poseToJson(doc).dump();
    const PoseDocument back = poseFromJson(nlohmann::json::parse(text));
    EXPECT_LT(body::maxRotationDifference(doc.pose, back.pose), 1e-6);
    EXPECT_DOUBLE_EQ(back.shape.stature, 1.62);
    ASSERT_TRUE(back.image[body::kHead].has_value());
    EXPECT_EQ(*back.image[body::kHead], *doc.image[body::kHead]);
    EXPECT_EQ(back.extra["timing_ms"]["total"], 12.5);
  }
}

TEST(PoseJson, HasAllJointsWithPositionsRelativeToThePelvis) {
  const PoseDocument doc = randomDocument(3);
  const nlohmann::json j = poseToJson(doc);
  EXPECT_EQ(j["format"], "mannequin-pose/1");
  EXPECT_EQ(j["body_pose"].size(), 69u);
  ASSERT_EQ(j["joints"].size(), 24u);
  const auto fk = body::forwardKinematics(body::Skeleton::fromShape(doc.shape), doc.pose);
  for (int k = 0; k < body::kJointCount; ++k) {
    const auto& p = j["joints"][std::string(body::jointName(k))]["position"];
    const Eigen::Vector3d rel = fk.position[k] - fk.position[0];
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(p[a].get<double>(), rel[a], 1e-12);
  }
}

TEST(PoseJson, BadInputSaysWhatIsWrong) {
  using nlohmann::json;
  const char* bad[] = {
      R"({})",
      R"({"global_orient": [0, 0], "body_pose": []})",
      R"({"global_orient": [0, 0, "x"], "body_pose": []})",
      R"({"format": "smpl", "global_orient": [0, 0, 0]})",
      R"([])",
  };
  for (const char* text : bad) EXPECT_THROW(poseFromJson(json::parse(text)), InputError) << text;
  json j = poseToJson(randomDocument(1));
  j["shape"]["stature"] = 5.0;
  try {
    poseFromJson(j);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("stature"), std::string::npos);
  }
  EXPECT_THROW(readPoseFile("/nonexistent/pose.json"), InputError);
  EXPECT_THROW(writePoseFile("/nonexistent/dir/pose.json", randomDocument(1)), InputError);
}

TEST(PoseJson, ShapeFieldsAreChecked) {
  using nlohmann::json;
  EXPECT_EQ(shapeFromJson(json::parse(R"({"stature": 1.9})")).stature, 1.9);
  EXPECT_THROW(shapeFromJson(json::parse(R"({"height": 1.9})")), InputError);
  EXPECT_THROW(shapeFromJson(json::parse(R"({"stature": "tall"})")), InputError);
  EXPECT_THROW(shapeFromJson(json::parse(R"([1.9])")), InputError);
}

}  // namespace
}  // namespace mannequin::exporter
