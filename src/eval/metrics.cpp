#include "mannequin/eval/metrics.h"

#include <Eigen/SVD>

#include <limits>
#include <random>

#include "mannequin/core/error.h"

namespace mannequin::eval {
namespace {

Alignment align(const Eigen::MatrixX3d& p, const Eigen::MatrixX3d& q, bool with_scale) {
  MANNEQUIN_CHECK(p.rows() == q.rows() && p.rows() >= 3);
  const Eigen::RowVector3d mp = p.colwise().mean(), mq = q.colwise().mean();
  const Eigen::MatrixX3d a = p.rowwise() - mp, b = q.rowwise() - mq;
  const Eigen::Matrix3d cov = b.transpose() * a;  // sum q_i p_i^T
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) d(2, 2) = -1;
  Alignment out;
  out.rotation = svd.matrixU() * d * svd.matrixV().transpose();
  if (with_scale) {
    const double var = a.squaredNorm();
    out.scale = var > 1e-15 ? (svd.singularValues().asDiagonal() * d).trace() / var : 1.0;
  }
  out.translation = mq.transpose() - out.scale * out.rotation * mp.transpose();
  return out;
}

}  // namespace

Eigen::MatrixX3d Alignment::apply(const Eigen::MatrixX3d& points) const {
  return ((scale * points * rotation.transpose()).rowwise() + translation.transpose());
}

Alignment rigidAlignment(const Eigen::MatrixX3d& p, const Eigen::MatrixX3d& q) { return align(p, q, false); }
Alignment similarityAlignment(const Eigen::MatrixX3d& p, const Eigen::MatrixX3d& q) { return align(p, q, true); }

double meanDistance(const Eigen::MatrixX3d& a, const Eigen::MatrixX3d& b) {
  MANNEQUIN_CHECK(a.rows() == b.rows() && a.rows() > 0);
  return (a - b).rowwise().norm().mean();
}

double chamferDistance(const Eigen::MatrixX3d& a, const Eigen::MatrixX3d& b) {
  auto directed = [](const Eigen::MatrixX3d& from, const Eigen::MatrixX3d& to) {
    double sum = 0;
    for (int i = 0; i < from.rows(); ++i) {
      sum += std::sqrt((to.rowwise() - from.row(i)).rowwise().squaredNorm().minCoeff());
    }
    return sum / from.rows();
  };
  MANNEQUIN_CHECK(a.rows() > 0 && b.rows() > 0);
  return 0.5 * (directed(a, b) + directed(b, a));
}

const std::vector<int>& limbJoints() {
  using namespace body;
  static const std::vector<int> joints = {kLeftShoulder, kRightShoulder, kLeftElbow, kRightElbow,
                                          kLeftWrist,    kRightWrist,    kLeftHip,   kRightHip,
                                          kLeftKnee,     kRightKnee,     kLeftAnkle, kRightAnkle};
  return joints;
}

Eigen::MatrixX3d selectJoints(const body::JointPositions& joints, const std::vector<int>& which) {
  Eigen::MatrixX3d out(which.size(), 3);
  for (size_t i = 0; i < which.size(); ++i) out.row(i) = joints[which[i]].transpose();
  return out;
}

PoseErrors poseErrors(const body::Pose& predicted, const body::BodyShape& predicted_shape, const body::Pose& truth,
                      const body::BodyShape& truth_shape, int samples, unsigned seed) {
  const body::Skeleton sp = body::Skeleton::fromShape(predicted_shape), st = body::Skeleton::fromShape(truth_shape);
  const body::JointTransforms fp = body::forwardKinematics(sp, predicted), ft = body::forwardKinematics(st, truth);
  std::vector<int> all(body::kJointCount);
  for (int j = 0; j < body::kJointCount; ++j) all[j] = j;
  const Eigen::MatrixX3d jp = selectJoints(fp.position, all), jt = selectJoints(ft.position, all);
  PoseErrors e;
  const Alignment rigid = rigidAlignment(jp, jt);
  e.mpjpe = meanDistance(rigid.apply(jp), jt);
  e.pa_mpjpe = meanDistance(similarityAlignment(jp, jt).apply(jp), jt);
  const Eigen::MatrixX3d lp = selectJoints(fp.position, limbJoints()), lt = selectJoints(ft.position, limbJoints());
  e.limb_joint_distances = (similarityAlignment(lp, lt).apply(lp) - lt).rowwise().norm();
  e.pa_mpjpe_limbs = e.limb_joint_distances.mean();
  const body::PrimitiveBody bp = body::buildPrimitiveBody(predicted_shape), bt = body::buildPrimitiveBody(truth_shape);
  const body::MeshOptions coarse{12, 8};
  const body::Mesh mp = body::posedMesh(bp, sp, predicted, coarse), mt = body::posedMesh(bt, st, truth, coarse);
  e.mpvpe = meanDistance(rigid.apply(mp.vertices), mt.vertices);
  if (samples > 0) {
    std::mt19937_64 rng(seed);
    const Eigen::MatrixX3d a = body::sampleSurface(bp, body::posePrimitives(bp, fp), samples, rng);
    const Eigen::MatrixX3d b = body::sampleSurface(bt, body::posePrimitives(bt, ft), samples, rng);
    e.chamfer = chamferDistance(rigid.apply(a), b);
  }
  return e;
}

}  // namespace mannequin::eval
