#include "mannequin/eval/metrics.h"

#include <random>

#include <gtest/gtest.h>

namespace mannequin::eval {
namespace {

Eigen::MatrixX3d randomPoints(int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0, 0.3);
  Eigen::MatrixX3d p(n, 3);
  for (int i = 0; i < n; ++i) p.row(i) << g(rng), g(rng), g(rng);
  return p;
}

TEST(Alignment, RecoversARigidMotionAndAScale) {
  const Eigen::MatrixX3d p = randomPoints(30, 1);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.8, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Vector3d t(0.3, -1, 2);
  const Eigen::MatrixX3d q = ((1.7 * p * R.transpose()).rowwise() + t.transpose());
  const Alignment s = similarityAlignment(p, q);
  EXPECT_NEAR(s.scale, 1.7, 1e-9);
  EXPECT_LT(meanDistance(s.apply(p), q), 1e-9);
  const Eigen::MatrixX3d q_rigid = ((p * R.transpose()).rowwise() + t.transpose());
  EXPECT_LT(meanDistance(rigidAlignment(p, q_rigid).apply(p), q_rigid), 1e-9);
  // A reflection is not a rotation: the rigid fit of a mirrored set leaves an error.
  Eigen::MatrixX3d mirrored = p;
  mirrored.col(0) *= -1;
  EXPECT_GT(meanDistance(rigidAlignment(p, mirrored).apply(p), mirrored), 0.05);
}

TEST(Chamfer, ZeroForTheSameSetAndTheOffsetForAShiftedPoint) {
  const Eigen::MatrixX3d a = randomPoints(200, 2);
  EXPECT_NEAR(chamferDistance(a, a), 0, 1e-12);
  Eigen::MatrixX3d one(1, 3), other(1, 3);
  one << 0, 0, 0;
  other << 0.1, 0, 0;
  EXPECT_NEAR(chamferDistance(one, other), 0.1, 1e-12);
}

TEST(PoseErrors, ZeroForTheSamePoseAndGrowWithTheError) {
  body::Pose a;
  a.rotation[body::kPelvis] = Eigen::Quaterniond(Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitY()));
  a.translation = {1, 2, 3};
  body::Pose same = a;
  same.rotation[body::kPelvis] = Eigen::Quaterniond::Identity();  // a rigid motion away
  same.translation = {0, 0, 0};
  const PoseErrors zero = poseErrors(same, body::BodyShape{}, a, body::BodyShape{}, 400);
  EXPECT_LT(zero.mpjpe, 1e-9);
  EXPECT_LT(zero.mpvpe, 1e-9);
  EXPECT_LT(zero.chamfer, 0.05);  // sampling noise of 400 points only
  body::Pose bent = same;
  bent.rotation[body::kLeftElbow] = body::fromAnatomical(body::kLeftElbow, {1.5, 0, 0});
  const PoseErrors e = poseErrors(bent, body::BodyShape{}, a, body::BodyShape{}, 400);
  EXPECT_GT(e.mpjpe, 0.01);
  EXPECT_GT(e.pa_mpjpe_limbs, 0.02);  // the error sits on a limb
  EXPECT_GT(e.mpvpe, 0.005);
  EXPECT_GT(e.chamfer, zero.chamfer);  // same sampling seed: only the pose differs
}

}  // namespace
}  // namespace mannequin::eval
