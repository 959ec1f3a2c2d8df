// Pose-accuracy metrics of the paper (Table 1 and 2) and their alignments.
//
// Point sets are N x 3 matrices (metres, any common frame), rows in
// correspondence where a metric needs it. "Rigid" alignment is the
// least-squares rotation + translation (Kabsch); "similarity" (Procrustes,
// for PA-MPJPE) adds a uniform scale. Alignment moves the prediction onto
// the ground truth.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "mannequin/body/body.h"

namespace mannequin::eval {

struct Alignment {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  double scale = 1.0;
  Eigen::MatrixX3d apply(const Eigen::MatrixX3d& points) const;  // N x 3 -> N x 3
};

// Aligns `predicted` onto `target` (same N, N >= 3).
Alignment rigidAlignment(const Eigen::MatrixX3d& predicted, const Eigen::MatrixX3d& target);
Alignment similarityAlignment(const Eigen::MatrixX3d& predicted, const Eigen::MatrixX3d& target);

// Mean Euclidean distance of corresponding rows (metres).
double meanDistance(const Eigen::MatrixX3d& a, const Eigen::MatrixX3d& b);
// Symmetric Chamfer distance: the mean of both directions' mean nearest-neighbour distances (metres).
double chamferDistance(const Eigen::MatrixX3d& a, const Eigen::MatrixX3d& b);

// The 12 limb joints of the accuracy target: shoulders, elbows, wrists, hips, knees, ankles.
const std::vector<int>& limbJoints();

// Rows of `joints` (24 x 3) for the given joint indices.
Eigen::MatrixX3d selectJoints(const body::JointPositions& joints, const std::vector<int>& which);

struct PoseErrors {
  double mpjpe = 0;          // metres, after rigid alignment on all 24 joints
  double pa_mpjpe = 0;       // metres, after similarity alignment on all 24 joints
  double pa_mpjpe_limbs = 0; // metres, similarity alignment on the 12 limb joints
  // The 12 limb joints' distances after that alignment, metres, in
  // limbJoints() order (their mean is pa_mpjpe_limbs).
  Eigen::VectorXd limb_joint_distances;
  double mpvpe = 0;          // metres, mesh vertices after the joints' rigid alignment
  double chamfer = 0;        // metres, surface samples after the joints' rigid alignment
};

// Compares a predicted posed body with the ground truth (both any frame;
// shapes may differ). `samples` surface points per body for the Chamfer distance.
PoseErrors poseErrors(const body::Pose& predicted, const body::BodyShape& predicted_shape,
                      const body::Pose& truth, const body::BodyShape& truth_shape, int samples = 1500,
                      unsigned seed = 1);

}  // namespace mannequin::eval
