// FK handles: rotate a joint in each frame, limits applied, mirror, reset.
#include <random>

#include <gtest/gtest.h>

#include "kinematics_test_support.h"
#include "mannequin/kinematics/kinematics.h"

namespace mannequin::kinematics {
namespace {

const body::Skeleton& skeleton() {
  static const body::Skeleton s = body::Skeleton::fromShape({});
  return s;
}

body::Pose bentPose() {
  body::Pose pose;
  pose.rotation[body::kSpine2] = body::fromAnatomical(body::kSpine2, {0.2, 0.1, 0.1});
  pose.rotation[body::kLeftCollar] = body::fromAnatomical(body::kLeftCollar, {0.1, 0.0, 0.0});
  pose.rotation[body::kLeftShoulder] = body::fromAnatomical(body::kLeftShoulder, {0.3, -0.5, 0.2});
  pose.rotation[body::kLeftElbow] = body::fromAnatomical(body::kLeftElbow, {0.5, 0, 0});
  pose.translation = {0.1, 0.9, 0.2};
  return pose;
}

TEST(RotateJoint, WorldFrameTurnsTheSubtreeAboutTheJoint) {
  const body::Pose pose = bentPose();
  const Eigen::Vector3d axis = Eigen::Vector3d(0.2, 0.3, 1.0).normalized();
  const double angle = -0.3;
  const body::Pose turned =
      rotateJoint(pose, body::kLeftShoulder, axis, angle, RotationFrame::kWorld);
  ASSERT_TRUE(body::withinLimits(turned));
  const body::JointTransforms before = body::forwardKinematics(skeleton(), pose);
  const body::JointTransforms after = body::forwardKinematics(skeleton(), turned);
  const Eigen::Quaterniond turn(Eigen::AngleAxisd(angle, axis));
  const Eigen::Vector3d pivot = before.position[body::kLeftShoulder];
  EXPECT_LT((after.position[body::kLeftShoulder] - pivot).norm(), 1e-12);
  for (int j : {body::kLeftElbow, body::kLeftWrist, body::kLeftHand}) {
    const Eigen::Vector3d expected = pivot + turn * (before.position[j] - pivot);
    EXPECT_LT((after.position[j] - expected).norm(), 1e-9) << body::jointName(j);
  }
  EXPECT_TRUE(worldRotation(turned, body::kLeftShoulder)
                  .isApprox(turn * worldRotation(pose, body::kLeftShoulder), 1e-12));
  // Joints outside the subtree do not move.
  EXPECT_LT((after.position[body::kRightWrist] - before.position[body::kRightWrist]).norm(), 1e-12);
}

TEST(RotateJoint, LocalAndParentFramesComposeOnTheRightSide) {
  const body::Pose pose = bentPose();
  const Eigen::Vector3d axis = Eigen::Vector3d::UnitY();
  const Eigen::Quaterniond turn(Eigen::AngleAxisd(0.05, axis));
  const Eigen::Quaterniond q = pose.rotation[body::kSpine2];
  EXPECT_TRUE(rotateJoint(pose, body::kSpine2, axis, 0.05, RotationFrame::kLocal)
                  .rotation[body::kSpine2]
                  .isApprox(q * turn, 1e-12));
  EXPECT_TRUE(rotateJoint(pose, body::kSpine2, axis, 0.05, RotationFrame::kParent)
                  .rotation[body::kSpine2]
                  .isApprox(turn * q, 1e-12));
  // The pelvis's parent is the world.
  EXPECT_TRUE(rotateJoint(pose, body::kPelvis, axis, 0.05, RotationFrame::kWorld)
                  .rotation[body::kPelvis]
                  .isApprox(turn * pose.rotation[body::kPelvis], 1e-12));
}

TEST(RotateJoint, StopsAtTheLimit) {
  const body::Pose pose = bentPose();
  const Eigen::Vector3d axis = body::jointAxes(body::kLeftElbow).flexion_axis;
  const body::Pose bent = rotateJoint(pose, body::kLeftElbow, axis, 2.5, RotationFrame::kParent);
  EXPECT_TRUE(body::withinLimits(bent));
  EXPECT_NEAR(body::toAnatomical(body::kLeftElbow, bent.rotation[body::kLeftElbow]).flexion,
              body::jointRange(body::kLeftElbow).max_flexion, 1e-9);
  const body::Pose nothing = rotateJoint(pose, body::kLeftElbow, Eigen::Vector3d::Zero(), 1.0);
  EXPECT_EQ(body::maxRotationDifference(nothing, pose), 0.0);
}

TEST(MirroredPose, ReflectsJointPositionsThroughTheSagittalPlane) {
  std::mt19937_64 rng(31);
  for (int trial = 0; trial < 20; ++trial) {
    const body::Pose pose = testing::randomPose(rng, true, {0.3, 0.9, -0.2});
    const body::Pose mirrored = mirroredPose(pose);
    EXPECT_TRUE(body::withinLimits(mirrored));
    const body::JointTransforms a = body::forwardKinematics(skeleton(), pose);
    const body::JointTransforms b = body::forwardKinematics(skeleton(), mirrored);
    for (int j = 0; j < body::kJointCount; ++j) {
      const Eigen::Vector3d p = a.position[j];
      EXPECT_LT((b.position[body::mirroredJoint(j)] - Eigen::Vector3d(-p.x(), p.y(), p.z())).norm(),
                1e-9);
    }
  }
}

TEST(SymmetrizedPose, CopiesOneSideOntoTheOther) {
  const body::Pose pose = bentPose();
  body::Pose centred = pose;
  centred.translation = {0.0, 0.9, 0.0};
  centred.rotation[body::kSpine2].setIdentity();
  const body::Pose sym = symmetrizedPose(centred, body::Side::kLeft);
  const body::JointTransforms fk = body::forwardKinematics(skeleton(), sym);
  const Eigen::Vector3d left = fk.position[body::kLeftWrist];
  EXPECT_LT(
      (fk.position[body::kRightWrist] - Eigen::Vector3d(-left.x(), left.y(), left.z())).norm(),
      1e-9);
  EXPECT_TRUE(sym.rotation[body::kLeftShoulder].isApprox(pose.rotation[body::kLeftShoulder]));
  EXPECT_FALSE(sym.rotation[body::kRightShoulder].isApprox(pose.rotation[body::kRightShoulder]));
}

TEST(Reset, TPoseJointAndSubtree) {
  const body::Pose pose = bentPose();
  const body::Pose t = resetToTPose(pose);
  EXPECT_EQ(t.translation, pose.translation);
  for (const Eigen::Quaterniond& q : t.rotation)
    EXPECT_TRUE(q.isApprox(Eigen::Quaterniond::Identity()));

  const body::Pose arm = resetSubtree(pose, body::kLeftShoulder);
  EXPECT_TRUE(arm.rotation[body::kLeftShoulder].isApprox(Eigen::Quaterniond::Identity()));
  EXPECT_TRUE(arm.rotation[body::kLeftElbow].isApprox(Eigen::Quaterniond::Identity()));
  EXPECT_TRUE(arm.rotation[body::kLeftCollar].isApprox(pose.rotation[body::kLeftCollar]));
  EXPECT_TRUE(arm.rotation[body::kSpine2].isApprox(pose.rotation[body::kSpine2]));

  const body::Pose one = resetJoint(pose, body::kLeftShoulder);
  EXPECT_TRUE(one.rotation[body::kLeftShoulder].isApprox(Eigen::Quaterniond::Identity()));
  EXPECT_TRUE(one.rotation[body::kLeftElbow].isApprox(pose.rotation[body::kLeftElbow]));

  EXPECT_TRUE(isInSubtree(body::kLeftHand, body::kLeftShoulder));
  EXPECT_TRUE(isInSubtree(body::kLeftShoulder, body::kLeftShoulder));
  EXPECT_FALSE(isInSubtree(body::kLeftCollar, body::kLeftShoulder));
}

}  // namespace
}  // namespace mannequin::kinematics
