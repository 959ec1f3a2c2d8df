// The SMPL 24-joint layout: joint names, order, parents and left/right
// mirror pairs (see docs/formats.md and ../shared/reference/body.md).
//
// Only the layout is SMPL's; the body built on it is our own.
#pragma once

#include <array>
#include <optional>
#include <string_view>

#include <Eigen/Core>

namespace mannequin::body {

inline constexpr int kJointCount = 24;

enum Joint : int {
  kPelvis = 0,
  kLeftHip = 1,
  kRightHip = 2,
  kSpine1 = 3,
  kLeftKnee = 4,
  kRightKnee = 5,
  kSpine2 = 6,
  kLeftAnkle = 7,
  kRightAnkle = 8,
  kSpine3 = 9,
  kLeftFoot = 10,
  kRightFoot = 11,
  kNeck = 12,
  kLeftCollar = 13,
  kRightCollar = 14,
  kHead = 15,
  kLeftShoulder = 16,
  kRightShoulder = 17,
  kLeftElbow = 18,
  kRightElbow = 19,
  kLeftWrist = 20,
  kRightWrist = 21,
  kLeftHand = 22,
  kRightHand = 23,
};

enum class Side { kCenter, kLeft, kRight };

// One value per joint, indexed by Joint.
template <typename T>
using JointArray = std::array<T, kJointCount>;

// A 3-vector per joint (metres unless stated otherwise).
using JointPositions = JointArray<Eigen::Vector3d>;

// "left_elbow" etc., lower_snake_case as in the layout.
std::string_view jointName(int joint);
// The parent's index, or -1 for the pelvis. Parents always precede children.
int jointParent(int joint);
// The joint of the given name, if any.
std::optional<int> jointFromName(std::string_view name);
// The joint on the other side (left_hip <-> right_hip); centre joints map to themselves.
int mirroredJoint(int joint);
Side jointSide(int joint);

}  // namespace mannequin::body
