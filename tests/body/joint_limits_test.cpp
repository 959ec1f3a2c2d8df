#include "mannequin/body/joint_limits.h"

#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

namespace mannequin::body {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Pose randomPose(std::mt19937_64& rng, double sigma) {
  std::normal_distribution<double> n(0, sigma);
  Pose pose;
  for (auto& q : pose.rotation) q = axisAngleToQuaternion(Eigen::Vector3d(n(rng), n(rng), n(rng)));
  return pose;
}

TEST(JointLimits, AxesAreOrthonormalAndRightSideMirrorsLeft) {
  for (int j = 0; j < kJointCount; ++j) {
    const JointAxes& a = jointAxes(j);
    EXPECT_NEAR(a.flexion_axis.norm(), 1, 1e-12);
    EXPECT_NEAR(a.flexion_axis.dot(a.abduction_axis), 0, 1e-12);
    EXPECT_NEAR(a.flexion_axis.dot(a.twist_axis), 0, 1e-12);
    EXPECT_NEAR(a.abduction_axis.dot(a.twist_axis), 0, 1e-12);
  }
  // Reference conventions: right elbow flexion about +Y, left about -Y; knees about +X.
  EXPECT_LT((jointAxes(kRightElbow).flexion_axis - Eigen::Vector3d::UnitY()).norm(), 1e-12);
  EXPECT_LT((jointAxes(kLeftElbow).flexion_axis + Eigen::Vector3d::UnitY()).norm(), 1e-12);
  EXPECT_LT((jointAxes(kLeftKnee).flexion_axis - Eigen::Vector3d::UnitX()).norm(), 1e-12);
}

TEST(JointLimits, AnatomicalRoundTrip) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.2, 1.2);
  for (int j = 0; j < kJointCount; ++j) {
    for (int trial = 0; trial < 50; ++trial) {
      const AnatomicalAngles a{u(rng), u(rng), u(rng)};
      const AnatomicalAngles b = toAnatomical(j, fromAnatomical(j, a));
      EXPECT_NEAR(a.flexion, b.flexion, 1e-9);
      EXPECT_NEAR(a.abduction, b.abduction, 1e-9);
      EXPECT_NEAR(a.twist, b.twist, 1e-9);
    }
  }
}

TEST(JointLimits, KneeAndElbowAreHinges) {
  EXPECT_TRUE(jointWithinLimits(kLeftKnee, fromAnatomical(kLeftKnee, {120 * kDeg, 0, 0})));
  EXPECT_FALSE(jointWithinLimits(kLeftKnee, fromAnatomical(kLeftKnee, {-20 * kDeg, 0, 0})));  // hyperextension
  EXPECT_FALSE(jointWithinLimits(kLeftKnee, fromAnatomical(kLeftKnee, {30 * kDeg, 10 * kDeg, 0})));
  EXPECT_FALSE(jointWithinLimits(kRightElbow, fromAnatomical(kRightElbow, {90 * kDeg, 0, 20 * kDeg})));
  EXPECT_FALSE(jointWithinLimits(kRightElbow, fromAnatomical(kRightElbow, {160 * kDeg, 0, 0})));
  // Zero tolerance works on hinges too (a zero range is a segment, not 0/0).
  EXPECT_TRUE(jointWithinLimits(kLeftKnee, fromAnatomical(kLeftKnee, {0.5, 0, 0}), 0.0));
  EXPECT_TRUE(jointWithinLimits(kLeftKnee, Eigen::Quaterniond::Identity(), 0.0));
  // A clamped hyperextended knee is straight.
  const Eigen::Quaterniond straight = clampJointToLimits(kLeftKnee, fromAnatomical(kLeftKnee, {-20 * kDeg, 0, 0}));
  EXPECT_LT(straight.angularDistance(Eigen::Quaterniond::Identity()), 1e-9);
}

TEST(JointLimits, RangesFollowTheTables) {
  // Hip flexion 120 is allowed, extension 40 is not; abduction 40 yes, 60 no.
  EXPECT_TRUE(jointWithinLimits(kRightHip, fromAnatomical(kRightHip, {120 * kDeg, 0, 0})));
  EXPECT_FALSE(jointWithinLimits(kRightHip, fromAnatomical(kRightHip, {-40 * kDeg, 0, 0})));
  EXPECT_TRUE(jointWithinLimits(kLeftHip, fromAnatomical(kLeftHip, {0, 40 * kDeg, 0})));
  EXPECT_FALSE(jointWithinLimits(kLeftHip, fromAnatomical(kLeftHip, {0, 60 * kDeg, 0})));
  // Head turned 70 degrees over neck + head is possible, 70 at the head alone is not.
  EXPECT_FALSE(jointWithinLimits(kHead, fromAnatomical(kHead, {0, 0, 70 * kDeg})));
  // Spine: the three joints together reach the whole-trunk flexion of 80 degrees.
  const double trunk = (jointRange(kSpine1).max_flexion + jointRange(kSpine2).max_flexion +
                        jointRange(kSpine3).max_flexion) / kDeg;
  EXPECT_NEAR(trunk, 80, 1e-9);
  // The global orientation is free.
  EXPECT_TRUE(jointWithinLimits(kPelvis, fromAnatomical(kPelvis, {3.0, 0, 0})));
}

TEST(JointLimits, ClampIsIdempotentAndLandsInside) {
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 300; ++trial) {
    const Pose wild = randomPose(rng, 1.5);
    const Pose once = clampToLimits(wild);
    EXPECT_TRUE(withinLimits(once)) << limitViolations(once).front();
    const Pose twice = clampToLimits(once);
    EXPECT_EQ(maxRotationDifference(once, twice), 0.0);
  }
}

TEST(JointLimits, ClampMovesAnInsidePoseByNothing) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(0, 1);
  for (int trial = 0; trial < 200; ++trial) {
    Pose p;
    for (int j = 1; j < kJointCount; ++j) {
      const JointRange& r = jointRange(j);
      // Uniform in the box of the ranges, kept when inside the swing region.
      for (;;) {
        const AnatomicalAngles a{r.min_flexion + u(rng) * (r.max_flexion - r.min_flexion),
                                 r.min_abduction + u(rng) * (r.max_abduction - r.min_abduction),
                                 r.min_twist + u(rng) * (r.max_twist - r.min_twist)};
        p.rotation[j] = fromAnatomical(j, a);
        if (jointWithinLimits(j, p.rotation[j])) break;
      }
    }
    ASSERT_TRUE(withinLimits(p));
    EXPECT_EQ(maxRotationDifference(clampToLimits(p), p), 0.0);
  }
}

TEST(JointLimits, ClampFindsTheNearestSwingOnTheBoundary) {
  // Hip flexed 150 (over the 125 limit) with no abduction: nearest is exactly 125.
  const Eigen::Quaterniond q = clampJointToLimits(kLeftHip, fromAnatomical(kLeftHip, {150 * kDeg, 0, 0}));
  const AnatomicalAngles a = toAnatomical(kLeftHip, q);
  EXPECT_NEAR(a.flexion, 125 * kDeg, 1e-6);
  EXPECT_NEAR(a.abduction, 0, 1e-6);
  // Brute force: no point of the boundary is closer than the projection.
  const AnatomicalAngles outside{110 * kDeg, 45 * kDeg, 0};
  const AnatomicalAngles proj = toAnatomical(kLeftHip, clampJointToLimits(kLeftHip, fromAnatomical(kLeftHip, outside)));
  const double d = std::hypot(proj.flexion - outside.flexion, proj.abduction - outside.abduction);
  for (double f = 0; f <= 125; f += 0.5) {
    for (double ab = 0; ab <= 50; ab += 0.5) {
      if (!jointWithinLimits(kLeftHip, fromAnatomical(kLeftHip, {f * kDeg, ab * kDeg, 0}))) continue;
      EXPECT_GE(std::hypot(f * kDeg - outside.flexion, ab * kDeg - outside.abduction), d - 1e-3);
    }
  }
}

TEST(JointLimits, MirroredPoseMeetsTheSameLimits) {
  std::mt19937_64 rng(13);
  for (int trial = 0; trial < 300; ++trial) {
    const Pose p = randomPose(rng, 0.6);
    EXPECT_EQ(withinLimits(p), withinLimits(mirrorPose(p)));
  }
}

TEST(JointLimits, ViolationsNameTheJoint) {
  Pose p;
  p.rotation[kLeftKnee] = fromAnatomical(kLeftKnee, {-30 * kDeg, 0, 0});
  const auto v = limitViolations(p);
  ASSERT_EQ(v.size(), 1u);
  EXPECT_NE(v[0].find("left_knee"), std::string::npos);
}

}  // namespace
}  // namespace mannequin::body
