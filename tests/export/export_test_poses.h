// Hand-made poses for the exporter tests and the Node fixture writer (not
// the preset library): each exercises something a file format can get wrong.
#pragma once

#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "mannequin/body/body.h"

namespace mannequin::exporter::testing {

struct NamedPose {
  std::string name;
  body::Pose pose;
  body::BodyShape shape;
};

inline Eigen::Quaterniond about(double degrees, const Eigen::Vector3d& axis) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(degrees * std::numbers::pi / 180, axis.normalized()));
}

// Standing on the floor y = 0: the T-pose lifted by the pelvis height.
inline body::Pose groundedTPose(const body::BodyShape& shape) {
  body::Pose pose;
  pose.translation = Eigen::Vector3d(0, body::pelvisHeight(shape), 0);
  return pose;
}

// Arms hanging at the sides, elbows slightly bent, head turned.
inline body::Pose armsDownPose(const body::BodyShape& shape) {
  body::Pose pose = groundedTPose(shape);
  pose.rotation[body::kLeftShoulder] = about(-80, Eigen::Vector3d::UnitZ());
  pose.rotation[body::kRightShoulder] = about(80, Eigen::Vector3d::UnitZ());
  pose.rotation[body::kLeftElbow] = about(20, -Eigen::Vector3d::UnitY());
  pose.rotation[body::kRightElbow] = about(20, Eigen::Vector3d::UnitY());
  pose.rotation[body::kHead] = about(30, Eigen::Vector3d::UnitY());
  return pose;
}

// A stride, turned and leaning, with the pelvis moved off the origin.
inline body::Pose stridePose(const body::BodyShape& shape) {
  body::Pose pose = groundedTPose(shape);
  pose.translation += Eigen::Vector3d(0.3, -0.05, -0.7);
  pose.rotation[body::kPelvis] =
      about(35, Eigen::Vector3d::UnitY()) * about(10, Eigen::Vector3d::UnitX());
  pose.rotation[body::kLeftHip] = about(-40, Eigen::Vector3d::UnitX());
  pose.rotation[body::kLeftKnee] = about(50, Eigen::Vector3d::UnitX());
  pose.rotation[body::kRightHip] = about(25, Eigen::Vector3d::UnitX());
  pose.rotation[body::kRightAnkle] = about(-15, Eigen::Vector3d::UnitX());
  pose.rotation[body::kSpine2] =
      about(-20, Eigen::Vector3d::UnitY()) * about(8, Eigen::Vector3d::UnitZ());
  pose.rotation[body::kLeftShoulder] =
      about(-70, Eigen::Vector3d::UnitZ()) * about(40, Eigen::Vector3d::UnitY());
  pose.rotation[body::kLeftElbow] = about(90, -Eigen::Vector3d::UnitY());
  pose.rotation[body::kRightShoulder] = about(60, Eigen::Vector3d::UnitZ());
  pose.rotation[body::kRightWrist] = about(30, Eigen::Vector3d(1, 0, 1));
  return pose;
}

// Joints exactly and nearly at the BVH Euler gimbal lock (x = +-90 deg in
// Z-X-Y), upside down, on a non-default body.
inline body::Pose gimbalLockPose(const body::BodyShape& shape) {
  body::Pose pose = groundedTPose(shape);
  const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(),
                        Z = Eigen::Vector3d::UnitZ();
  pose.rotation[body::kPelvis] = about(180, Z) * about(20, Y);
  pose.translation.y() += 0.4;
  pose.rotation[body::kSpine1] = about(30, Z) * about(90, X) * about(-50, Y);
  pose.rotation[body::kNeck] = about(-60, Z) * about(-90, X) * about(25, Y);
  pose.rotation[body::kLeftHip] = about(10, Z) * about(89.99999, X) * about(70, Y);
  pose.rotation[body::kRightHip] = about(-120, Z) * about(-90.00001, X) * about(-40, Y);
  pose.rotation[body::kLeftShoulder] = about(90, X);
  pose.rotation[body::kRightElbow] = about(179.9, Y);
  return pose;
}

// Uniformly random rotations at every joint (not plausible, but any pose
// must survive a round trip).
inline body::Pose randomPose(unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  body::Pose pose;
  for (auto& q : pose.rotation) {
    q = Eigen::Quaterniond(normal(rng), normal(rng), normal(rng), normal(rng)).normalized();
  }
  pose.translation = Eigen::Vector3d(normal(rng), normal(rng) + 1.0, normal(rng));
  return pose;
}

inline body::BodyShape smallRoundShape() {
  body::BodyShape shape;
  shape.stature = 1.55;
  shape.girth = 1.3;
  shape.head_size = 1.2;
  shape.arm_length = 0.9;
  return shape;
}

inline std::vector<NamedPose> exportTestPoses() {
  const body::BodyShape standard;
  const body::BodyShape small = smallRoundShape();
  body::BodyShape tall;
  tall.stature = 2.0;
  tall.leg_length = 1.1;
  tall.shoulder_width = 1.15;
  return {{"tpose", groundedTPose(standard), standard},
          {"arms_down", armsDownPose(standard), standard},
          {"stride", stridePose(tall), tall},
          {"gimbal_lock", gimbalLockPose(small), small},
          {"random", randomPose(7), standard}};
}

}  // namespace mannequin::exporter::testing
