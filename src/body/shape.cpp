#include "mannequin/body/shape.h"

#include <cstdio>

namespace mannequin::body {
namespace {

struct Range {
  const char* name;
  double BodyShape::*field;
  double lo, hi;
};

constexpr Range kRanges[] = {
    {"stature", &BodyShape::stature, 1.40, 2.10},
    {"arm_length", &BodyShape::arm_length, 0.85, 1.15},
    {"leg_length", &BodyShape::leg_length, 0.85, 1.15},
    {"shoulder_width", &BodyShape::shoulder_width, 0.85, 1.20},
    {"hip_width", &BodyShape::hip_width, 0.85, 1.20},
    {"head_size", &BodyShape::head_size, 0.85, 1.25},
    {"girth", &BodyShape::girth, 0.80, 1.40},
};

// Landmark fractions of stature (Drillis & Contini; see docs/body.md).
constexpr double kPelvisAboveHip = 0.015;
constexpr double kThigh = 0.245, kShank = 0.246, kAnkleHeight = 0.039;
constexpr double kUpperArm = 0.186, kForearm = 0.146, kWristToKnuckles = 0.045;

}  // namespace

bool BodyShape::isValid(std::string* why) const {
  for (const Range& r : kRanges) {
    const double v = this->*(r.field);
    if (!(v >= r.lo && v <= r.hi)) {  // also rejects NaN
      if (why) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "shape.%s = %g is outside [%g, %g]", r.name, v, r.lo, r.hi);
        *why = buf;
      }
      return false;
    }
  }
  return true;
}

double pelvisHeight(const BodyShape& s) {
  return s.stature * (kPelvisAboveHip + (kThigh + kShank) * s.leg_length + kAnkleHeight);
}

JointPositions restJointPositions(const BodyShape& s) {
  const double H = s.stature;
  const double la = s.arm_length, ll = s.leg_length, sw = s.shoulder_width, hw = s.hip_width;
  JointPositions p;
  auto at = [&](double x, double y, double z) -> Eigen::Vector3d { return Eigen::Vector3d(x, y, z) * H; };
  p[kPelvis] = Eigen::Vector3d::Zero();
  for (int side : {+1, -1}) {
    const bool left = side > 0;
    const Eigen::Vector3d hip = at(side * 0.045 * hw, -kPelvisAboveHip, 0.0);
    const Eigen::Vector3d knee = hip + at(0, -kThigh * ll, 0.0);
    const Eigen::Vector3d ankle = knee + at(0, -kShank * ll, 0.0);
    const Eigen::Vector3d foot = ankle + at(0, -0.029, 0.075);
    const Eigen::Vector3d collar = at(side * 0.040 * sw, 0.255, 0.0);
    const Eigen::Vector3d shoulder = at(side * 0.100 * sw, 0.268, 0.0);
    const Eigen::Vector3d elbow = shoulder + at(side * kUpperArm * la, 0, 0);
    const Eigen::Vector3d wrist = elbow + at(side * kForearm * la, 0, 0);
    const Eigen::Vector3d hand = wrist + at(side * kWristToKnuckles * la, 0, 0);
    p[left ? kLeftHip : kRightHip] = hip;
    p[left ? kLeftKnee : kRightKnee] = knee;
    p[left ? kLeftAnkle : kRightAnkle] = ankle;
    p[left ? kLeftFoot : kRightFoot] = foot;
    p[left ? kLeftCollar : kRightCollar] = collar;
    p[left ? kLeftShoulder : kRightShoulder] = shoulder;
    p[left ? kLeftElbow : kRightElbow] = elbow;
    p[left ? kLeftWrist : kRightWrist] = wrist;
    p[left ? kLeftHand : kRightHand] = hand;
  }
  p[kSpine1] = at(0, 0.060, 0.0);
  p[kSpine2] = at(0, 0.120, 0.0);
  p[kSpine3] = at(0, 0.180, 0.0);
  p[kNeck] = at(0, 0.283, 0.0);
  p[kHead] = at(0, 0.338, 0.008);
  return p;
}

}  // namespace mannequin::body
