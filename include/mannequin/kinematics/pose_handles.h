// Forward-kinematics handles of the editor: rotate one joint, mirror,
// reset. Each returns a new pose within the joint limits (the joints it
// touches are clamped with body::clampJointToLimits; others are unchanged).
//
// Rotating joint j by angle theta about a unit axis u:
//
//   kLocal   u in j's own frame:            q_j <- q_j * exp(theta u)
//   kParent  u in the parent's frame:        q_j <- exp(theta u) * q_j
//   kWorld   u in the world:                 q_j <- P^-1 exp(theta u) P q_j
//
// where P is the parent's world rotation (the product of the ancestors'
// rotations; identity for the pelvis, whose parent is the world). Rotations
// turn about the joint's own position, so the joint stays put and its
// subtree swings. None of these need the skeleton's lengths.
#pragma once

#include <Eigen/Geometry>

#include "mannequin/body/pose.h"

namespace mannequin::kinematics {

enum class RotationFrame { kWorld, kParent, kLocal };

// `axis` need not be unit length (it is normalised); a zero axis or a
// non-finite value leaves the pose unchanged. Angle in radians.
body::Pose rotateJoint(const body::Pose& pose, int joint, const Eigen::Vector3d& axis, double angle,
                       RotationFrame frame = RotationFrame::kWorld);

// World rotation of joint j's frame (product of the rotations from the root).
Eigen::Quaterniond worldRotation(const body::Pose& pose, int joint);

// The pose reflected left <-> right through the sagittal plane (x -> -x):
// body::mirrorPose, then clamped (a no-op for poses within limits, since the
// right limits mirror the left ones).
body::Pose mirroredPose(const body::Pose& pose);

// Copies one side onto the other, mirrored (a symmetric pose): for every
// joint on side `source` (kLeft or kRight) the opposite joint gets its
// mirrored rotation; centre joints and the translation are kept.
body::Pose symmetrizedPose(const body::Pose& pose, body::Side source);

// The T-pose (every rotation identity), keeping the translation.
body::Pose resetToTPose(const body::Pose& pose);
// Joint `joint` back to its rest rotation (identity); the others unchanged.
body::Pose resetJoint(const body::Pose& pose, int joint);
// `joint` and every joint below it back to rest (e.g. the whole left arm
// from left_shoulder).
body::Pose resetSubtree(const body::Pose& pose, int joint);

// Is `joint` in the subtree of `ancestor` (ancestor itself included)?
bool isInSubtree(int joint, int ancestor);

}  // namespace mannequin::kinematics
