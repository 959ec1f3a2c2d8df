// The paper's Table 1 metrics for one pose and one session.
#include "mannequin/study/session_metrics.h"

#include <gtest/gtest.h>

#include "study_test_util.h"

namespace mannequin::study {
namespace {

using namespace testing;

const MetricOptions kFast{800, 1};

TEST(StudyMetrics, TheSamePoseScoresZeroEvenMovedAndTurned) {
  const body::Pose reference = referenceBodyPose("archer");
  const body::BodyShape shape;
  const PoseScore same = scorePose(reference, reference, shape, kFast);
  EXPECT_LT(same.chamfer, 1e-12);  // not a sampling noise floor
  EXPECT_LT(same.joint3d, 1e-12);
  // The participant misjudged the figure's turn in depth and its place: the
  // rigid alignment forgives both.
  body::Pose moved = reference;
  moved.rotation[body::kPelvis] =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.2, 1, 0.1).normalized())) * reference.rotation[0];
  moved.translation += Eigen::Vector3d(0.4, -0.2, 1.5);
  const PoseScore turned = scorePose(moved, reference, shape, kFast);
  EXPECT_LT(turned.joint3d, 1e-9);
  EXPECT_LT(turned.chamfer, 1e-9);
}

TEST(StudyMetrics, ErrorsGrowWithTheDifference) {
  const body::Pose reference = referenceBodyPose("stork");
  const body::BodyShape shape;
  double last_joint = 0, last_chamfer = 0;
  for (double degrees : {10.0, 30.0, 60.0, 90.0}) {
    const PoseScore s = scorePose(bent(reference, body::kLeftShoulder, degrees), reference, shape, kFast);
    EXPECT_GT(s.joint3d, last_joint) << degrees;
    EXPECT_GT(s.chamfer, last_chamfer) << degrees;
    last_joint = s.joint3d;
    last_chamfer = s.chamfer;
  }
  // A 90 degree swing of one arm moves elbow, wrist and hand by 0.4 to 0.9 m,
  // about 0.08 m over 24 joints; the least-squares alignment then spreads
  // the error over every joint, which doubles the mean distance.
  EXPECT_GT(last_joint, 0.05);
  EXPECT_LT(last_joint, 0.25);
}

TEST(StudyMetrics, TheChamferDistanceSeesSurfacesTheJointsDoNot) {
  // Curling the fingers (the hand joint) moves no joint but the hand's surface.
  const body::Pose reference = referenceBodyPose("conductor");
  const PoseScore s = scorePose(bent(reference, body::kLeftHand, 80), reference, body::BodyShape(), kFast);
  EXPECT_LT(s.joint3d, 1e-9);
  EXPECT_GT(s.chamfer, 1e-4);
}

TEST(StudyMetrics, PoseJsonInAnyFrameScoresTheSame) {
  const json reference = referencePoseJson(referencePose("victory"));
  const body::Pose pose = bent(referenceBodyPose("victory"), body::kRightKnee, 40);
  body::Pose camera = pose;  // the same pose as an interpretation answers it: camera frame, pelvis at 0
  camera.translation.setZero();
  camera.rotation[0] = Eigen::Quaterniond(Eigen::AngleAxisd(2.0, Eigen::Vector3d::UnitY())) * pose.rotation[0];
  const PoseScore world = scorePose(poseJson(pose), reference, kFast);
  const PoseScore cam = scorePose(poseJson(camera, {}, "camera"), reference, kFast);
  EXPECT_NEAR(world.joint3d, cam.joint3d, 1e-9);
  EXPECT_NEAR(world.chamfer, cam.chamfer, 1e-9);
  EXPECT_GT(world.joint3d, 0.005);
  EXPECT_THROW(scorePose(json{{"body_pose", 3}}, reference, kFast), InputError);
}

TEST(StudyMetrics, SessionMetricsScoreFinalPredictionCanonicalAndTime) {
  Session s;
  s.mode = Mode::kSketch;
  s.reference = "hail_taxi";
  s.reference_pose = referencePoseJson(referencePose("hail_taxi"));
  const body::Pose reference = referenceBodyPose("hail_taxi");
  const json prediction = poseJson(bent(reference, body::kRightShoulder, 50), {}, "camera");
  const json final_pose = poseJson(bent(reference, body::kRightShoulder, 10));
  const std::vector<StoredEvent> events = {
      stored(0, "task_start"), stored(2000, "stroke", {{"stroke", smallSketch()["strokes"][0]}}),
      stored(3000, "interpret", {{"sketch", smallSketch()}, {"result", prediction}}),
      stored(8000, "fk", {{"joint", "right_shoulder"}}), stored(9000, "task_done")};
  const SessionMetrics m = sessionMetrics(s, events, final_pose, kFast);
  ASSERT_TRUE(m.prediction);
  const PoseScore want_prediction = scorePose(prediction, s.reference_pose, kFast);
  const PoseScore want_final = scorePose(final_pose, s.reference_pose, kFast);
  EXPECT_DOUBLE_EQ(m.prediction->joint3d, want_prediction.joint3d);
  EXPECT_DOUBLE_EQ(m.final.chamfer, want_final.chamfer);
  EXPECT_GT(m.prediction->joint3d, m.final.joint3d);
  EXPECT_GT(m.canonical.joint3d, m.prediction->joint3d);  // the T-pose is far from hailing a taxi
  EXPECT_DOUBLE_EQ(m.time.sketching_s, 3.0);
  EXPECT_DOUBLE_EQ(m.time.refining_s, 6.0);
  EXPECT_EQ(m.events, 5);
  EXPECT_EQ(m.interpretations, 1);
  const json j = m.toJson();
  EXPECT_DOUBLE_EQ(j["final"]["joint3d"].get<double>(), m.final.joint3d);
  EXPECT_DOUBLE_EQ(j["time"]["total_s"].get<double>(), 9.0);
  // A manual session has no prediction, whatever its events.
  s.mode = Mode::kManual;
  EXPECT_FALSE(sessionMetrics(s, events, final_pose, kFast).prediction);
  EXPECT_TRUE(sessionMetrics(s, events, final_pose, kFast).toJson()["prediction"].is_null());
}

}  // namespace
}  // namespace mannequin::study
