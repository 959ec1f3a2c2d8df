#include "mannequin/body/skeleton.h"

namespace mannequin::body {
namespace {

constexpr std::array<std::string_view, kJointCount> kNames = {
    "pelvis",         "left_hip",       "right_hip",   "spine1",      "left_knee",
    "right_knee",     "spine2",         "left_ankle",  "right_ankle", "spine3",
    "left_foot",      "right_foot",     "neck",        "left_collar", "right_collar",
    "head",           "left_shoulder",  "right_shoulder", "left_elbow", "right_elbow",
    "left_wrist",     "right_wrist",    "left_hand",   "right_hand"};

constexpr std::array<int, kJointCount> kParents = {-1, 0,  0,  0,  1,  2,  3,  4,  5,  6,  7,  8,
                                                   9,  9,  9,  12, 13, 14, 16, 17, 18, 19, 20, 21};

}  // namespace

std::string_view jointName(int joint) { return kNames.at(joint); }

int jointParent(int joint) { return kParents.at(joint); }

std::optional<int> jointFromName(std::string_view name) {
  for (int j = 0; j < kJointCount; ++j) {
    if (kNames[j] == name) return j;
  }
  return std::nullopt;
}

Side jointSide(int joint) {
  const std::string_view name = jointName(joint);
  if (name.starts_with("left_")) return Side::kLeft;
  if (name.starts_with("right_")) return Side::kRight;
  return Side::kCenter;
}

int mirroredJoint(int joint) {
  const std::string_view name = jointName(joint);
  std::string other;
  if (name.starts_with("left_")) {
    other = "right_" + std::string(name.substr(5));
  } else if (name.starts_with("right_")) {
    other = "left_" + std::string(name.substr(6));
  } else {
    return joint;
  }
  return *jointFromName(other);
}

}  // namespace mannequin::body
