// The analytic Jacobian of every goal kind against central finite differences.
#include <random>

#include <gtest/gtest.h>

#include "kinematics_test_support.h"
#include "mannequin/kinematics/kinematics.h"

namespace mannequin::kinematics {
namespace {

using testing::randomPose;

ImageCamera tiltedCamera() {
  ImageCamera camera;
  camera.rotation = (Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitY()) *
                     Eigen::AngleAxisd(-0.3, Eigen::Vector3d::UnitX()))
                        .toRotationMatrix();
  camera.scale = 300.0;
  camera.offset = {256.0, 300.0};
  return camera;
}

// Goals of all three kinds on joints spread over the whole tree.
IkProblem mixedProblem(const body::JointTransforms& fk, std::mt19937_64& rng) {
  std::normal_distribution<double> noise(0.0, 0.1);
  auto jitter = [&] { return Eigen::Vector3d(noise(rng), noise(rng), noise(rng)); };
  IkProblem problem;
  for (int j : {body::kLeftWrist, body::kRightAnkle, body::kHead, body::kPelvis}) {
    problem.goals.push_back(positionGoal(j, fk.position[j] + jitter(), 1.0));
  }
  for (int j : {body::kRightHand, body::kLeftFoot, body::kNeck}) {
    const Eigen::Quaterniond off = body::axisAngleToQuaternion(5 * jitter());
    problem.goals.push_back(orientationGoal(j, off * fk.rotation[j], 2.0));
  }
  const ImageCamera camera = tiltedCamera();
  for (int j : {body::kLeftElbow, body::kRightKnee, body::kRightHand}) {
    problem.goals.push_back(imageGoal(j, camera, camera.project(fk.position[j] + jitter()), 0.5));
  }
  return problem;
}

TEST(IkJacobian, MatchesCentralFiniteDifferences) {
  std::mt19937_64 rng(7);
  const body::Skeleton skeleton = body::Skeleton::fromShape({});
  for (int trial = 0; trial < 20; ++trial) {
    const body::Pose pose = randomPose(rng, /*random_root=*/true, {0.1, 0.9, -0.2});
    const body::JointTransforms fk = body::forwardKinematics(skeleton, pose);
    const IkProblem problem = mixedProblem(fk, rng);
    const IkDofLayout layout = IkDofLayout::forProblem(problem);
    // Translation, 13 ball joints and 6 hinges move some goal (the head's own
    // rotation, for one, moves no goal).
    ASSERT_EQ(layout.size, 3 + 13 * 3 + 6);

    Eigen::VectorXd residual;
    Eigen::MatrixXd jacobian;
    linearizeGoals(fk, problem.goals, layout, &residual, &jacobian);
    ASSERT_EQ(jacobian.rows(), 4 * 3 + 3 * 3 + 3 * 2);

    const double h = 1e-6;
    Eigen::MatrixXd numeric(jacobian.rows(), jacobian.cols());
    for (int i = 0; i < layout.size; ++i) {
      Eigen::VectorXd step = Eigen::VectorXd::Zero(layout.size);
      step[i] = h;
      Eigen::VectorXd plus, minus;
      goalResiduals(body::forwardKinematics(skeleton, applyStep(pose, layout, step)), problem.goals,
                    &plus);
      step[i] = -h;
      goalResiduals(body::forwardKinematics(skeleton, applyStep(pose, layout, step)), problem.goals,
                    &minus);
      numeric.col(i) = (plus - minus) / (2 * h);
    }
    const double worst = (numeric - jacobian).cwiseAbs().maxCoeff();
    EXPECT_LT(worst, 1e-6) << "trial " << trial;
    // The test would be vacuous if the Jacobian were mostly zero.
    EXPECT_GT(jacobian.cwiseAbs().maxCoeff(), 0.5);
  }
}

TEST(IkJacobian, InverseLeftJacobianLinearisesTheLogOfAComposition) {
  // log(exp(w) exp(r)) = r + Jl^-1(r) w + O(|w|^2)
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::Vector3d r(normal(rng), normal(rng), normal(rng));
    if (r.norm() > 3.0) r *= 3.0 / r.norm();
    const Eigen::Vector3d w = 1e-7 * Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
    const Eigen::Vector3d composed = body::quaternionToAxisAngle(body::axisAngleToQuaternion(w) *
                                                                 body::axisAngleToQuaternion(r));
    const Eigen::Vector3d predicted = r + inverseLeftJacobianSO3(r) * w;
    EXPECT_LT((composed - predicted).norm(), 1e-12 + 1e-5 * w.norm()) << r.transpose();
  }
}

TEST(IkJacobian, HingesHaveOneUnknownAboutTheirFlexionAxis) {
  for (int j : {body::kLeftKnee, body::kRightKnee, body::kLeftElbow, body::kRightElbow,
                body::kLeftHand, body::kRightHand, body::kLeftFoot, body::kRightFoot}) {
    EXPECT_TRUE(isHingeJoint(j)) << body::jointName(j);
    EXPECT_TRUE(dofAxis(j, 0).isApprox(body::jointAxes(j).flexion_axis));
  }
  for (int j : {body::kPelvis, body::kLeftShoulder, body::kLeftHip, body::kLeftAnkle,
                body::kLeftWrist, body::kNeck}) {
    EXPECT_FALSE(isHingeJoint(j)) << body::jointName(j);
  }
}

TEST(IkJacobian, LayoutHasOnlyTheJointsThatMoveSomeGoal) {
  IkProblem problem;
  problem.goals.push_back(positionGoal(body::kLeftWrist, Eigen::Vector3d::Zero()));
  IkDofLayout layout = IkDofLayout::forProblem(problem);
  // Translation, pelvis, spine1..3, left collar, shoulder (3 each) and the elbow (1).
  EXPECT_EQ(layout.size, 3 + 6 * 3 + 1);
  EXPECT_EQ(layout.count[body::kLeftWrist], 0);  // its own rotation does not move it
  EXPECT_EQ(layout.count[body::kRightShoulder], 0);
  EXPECT_EQ(layout.count[body::kLeftElbow], 1);

  problem.free_translation = false;
  problem.free_joints.fill(false);
  problem.free_joints[body::kLeftShoulder] = true;
  layout = IkDofLayout::forProblem(problem);
  EXPECT_EQ(layout.size, 3);
  EXPECT_EQ(layout.translation, -1);
  EXPECT_EQ(layout.first[body::kLeftShoulder], 0);

  // An orientation goal moves its own joint too.
  problem.goals = {orientationGoal(body::kLeftWrist, Eigen::Quaterniond::Identity())};
  problem.free_joints.fill(true);
  layout = IkDofLayout::forProblem(problem);
  EXPECT_EQ(layout.count[body::kLeftWrist], 3);
  EXPECT_EQ(layout.translation, -1);  // translation turns nothing
}

}  // namespace
}  // namespace mannequin::kinematics
