#include "mannequin/body/forward_kinematics.h"

#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "mannequin/body/joint_limits.h"

namespace mannequin::body {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(Skeleton, JointLayoutMatchesSmpl) {
  EXPECT_EQ(jointName(0), "pelvis");
  EXPECT_EQ(jointName(15), "head");
  EXPECT_EQ(jointName(23), "right_hand");
  EXPECT_EQ(jointParent(kLeftElbow), kLeftShoulder);
  EXPECT_EQ(jointParent(kLeftCollar), kSpine3);
  EXPECT_EQ(jointParent(kLeftFoot), kLeftAnkle);
  for (int j = 1; j < kJointCount; ++j) EXPECT_LT(jointParent(j), j);
  for (int j = 0; j < kJointCount; ++j) {
    EXPECT_EQ(mirroredJoint(mirroredJoint(j)), j);
    EXPECT_EQ(jointFromName(jointName(j)), j);
  }
  EXPECT_EQ(mirroredJoint(kLeftWrist), kRightWrist);
  EXPECT_FALSE(jointFromName("left_thumb").has_value());
}

TEST(Shape, RestProportionsFollowStature) {
  BodyShape shape;
  shape.stature = 1.80;
  const Skeleton s = Skeleton::fromShape(shape);
  const double floor = -pelvisHeight(shape);
  // Drillis & Contini landmark heights (fractions of stature), within 1.5 cm.
  EXPECT_NEAR(s.rest[kLeftKnee].y() - floor, 0.285 * 1.80, 0.015);
  EXPECT_NEAR(s.rest[kLeftHip].y() - floor, 0.530 * 1.80, 0.015);
  EXPECT_NEAR(s.rest[kLeftShoulder].y() - floor, 0.818 * 1.80, 0.015);
  EXPECT_NEAR((s.rest[kLeftElbow] - s.rest[kLeftShoulder]).norm(), 0.186 * 1.80, 1e-9);
  EXPECT_NEAR((s.rest[kLeftKnee] - s.rest[kLeftAnkle]).norm(), 0.246 * 1.80, 1e-9);
  // Left is +X, symmetric.
  EXPECT_GT(s.rest[kLeftShoulder].x(), 0);
  for (int j = 0; j < kJointCount; ++j) {
    const Eigen::Vector3d m = s.rest[mirroredJoint(j)];
    EXPECT_NEAR(s.rest[j].x(), -m.x(), 1e-12);
    EXPECT_NEAR(s.rest[j].y(), m.y(), 1e-12);
  }
}

TEST(Shape, FactorsChangeTheRightLengths) {
  BodyShape longer;
  longer.arm_length = 1.1;
  const Skeleton a = Skeleton::fromShape(BodyShape{}), b = Skeleton::fromShape(longer);
  EXPECT_NEAR(b.offset[kLeftElbow].norm() / a.offset[kLeftElbow].norm(), 1.1, 1e-9);
  EXPECT_NEAR(b.offset[kLeftKnee].norm(), a.offset[kLeftKnee].norm(), 1e-12);
}

TEST(Shape, ValidationNamesTheField) {
  BodyShape s;
  s.girth = 3.0;
  std::string why;
  EXPECT_FALSE(s.isValid(&why));
  EXPECT_NE(why.find("girth"), std::string::npos);
  s.girth = std::nan("");
  EXPECT_FALSE(s.isValid());
  EXPECT_TRUE(BodyShape{}.isValid());
}

TEST(ForwardKinematics, RestPoseGivesRestPositionsPlusTranslation) {
  const Skeleton s = Skeleton::fromShape(BodyShape{});
  Pose pose;
  pose.translation = {0.1, 0.9, -0.2};
  const JointTransforms t = forwardKinematics(s, pose);
  for (int j = 0; j < kJointCount; ++j) {
    EXPECT_LT((t.position[j] - (s.rest[j] + pose.translation)).norm(), 1e-12) << jointName(j);
  }
}

TEST(ForwardKinematics, ElbowFlexionBringsForearmForward) {
  // Hand computation: left elbow flexed 90 degrees about -Y turns the
  // forearm (+X) to point forward (+Z).
  const Skeleton s = Skeleton::fromShape(BodyShape{});
  Pose pose;
  pose.rotation[kLeftElbow] = Eigen::Quaterniond(Eigen::AngleAxisd(kPi / 2, -Eigen::Vector3d::UnitY()));
  const JointTransforms t = forwardKinematics(s, pose);
  const double forearm = s.offset[kLeftWrist].norm();
  const Eigen::Vector3d expected = s.rest[kLeftElbow] + Eigen::Vector3d(0, 0, forearm);
  EXPECT_LT((t.position[kLeftWrist] - expected).norm(), 1e-12);
  EXPECT_TRUE(withinLimits(pose));
}

TEST(ForwardKinematics, KneeFlexionMovesFootBackAndChainsRotations) {
  // Hip flexed 90 (thigh forward, about -X) and knee flexed 90 (about +X):
  // the thigh points +Z and the shank straight down again.
  const Skeleton s = Skeleton::fromShape(BodyShape{});
  Pose pose;
  pose.rotation[kLeftHip] = Eigen::Quaterniond(Eigen::AngleAxisd(kPi / 2, -Eigen::Vector3d::UnitX()));
  pose.rotation[kLeftKnee] = Eigen::Quaterniond(Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitX()));
  const JointTransforms t = forwardKinematics(s, pose);
  const double thigh = s.offset[kLeftKnee].norm(), shank = s.offset[kLeftAnkle].norm();
  const Eigen::Vector3d knee = s.rest[kLeftHip] + Eigen::Vector3d(0, 0, thigh);
  const Eigen::Vector3d ankle = knee + Eigen::Vector3d(0, -shank, 0);
  EXPECT_LT((t.position[kLeftKnee] - knee).norm(), 1e-12);
  EXPECT_LT((t.position[kLeftAnkle] - ankle).norm(), 1e-12);
  EXPECT_TRUE(withinLimits(pose));
}

TEST(ForwardKinematics, GlobalOrientationRotatesTheWholeBody) {
  const Skeleton s = Skeleton::fromShape(BodyShape{});
  Pose pose;
  pose.rotation[kPelvis] = Eigen::Quaterniond(Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitY()));
  const JointTransforms t = forwardKinematics(s, pose);
  // Turned to its left: the left shoulder (+X) goes to -Z.
  const Eigen::Vector3d expected(s.rest[kLeftShoulder].z(), s.rest[kLeftShoulder].y(), -s.rest[kLeftShoulder].x());
  EXPECT_LT((t.position[kLeftShoulder] - expected).norm(), 1e-12);
}

TEST(Pose, AxisAngleRoundTrip) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n(0, 1.0);
  for (int trial = 0; trial < 100; ++trial) {
    Pose pose;
    for (auto& q : pose.rotation) q = axisAngleToQuaternion(Eigen::Vector3d(n(rng), n(rng), n(rng)));
    pose.translation = {n(rng), n(rng), n(rng)};
    const Pose back = fromAxisAngle(toAxisAngle(pose), pose.translation);
    EXPECT_LT(maxRotationDifference(pose, back), 1e-9);
  }
}

TEST(Pose, MirrorSwapsSidesAndReflectsPositions) {
  const Skeleton s = Skeleton::fromShape(BodyShape{});
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0, 0.5);
  Pose pose;
  for (auto& q : pose.rotation) q = axisAngleToQuaternion(Eigen::Vector3d(n(rng), n(rng), n(rng)));
  pose.translation = {0.2, 1.0, 0.1};
  const Pose mirrored = mirrorPose(pose);
  EXPECT_LT(maxRotationDifference(mirrorPose(mirrored), pose), 1e-12);
  const JointTransforms a = forwardKinematics(s, pose), b = forwardKinematics(s, mirrored);
  for (int j = 0; j < kJointCount; ++j) {
    const Eigen::Vector3d p = a.position[j], m = b.position[mirroredJoint(j)];
    EXPECT_LT((Eigen::Vector3d(-p.x(), p.y(), p.z()) - m).norm(), 1e-12) << jointName(j);
  }
}

}  // namespace
}  // namespace mannequin::body
