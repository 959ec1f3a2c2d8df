// Body shape parameters of our own (not SMPL's betas) and the rest skeleton
// they produce.
//
// Proportions follow Drillis & Contini (fractions of stature H); radii
// follow adult girth tables. Factors scale the corresponding lengths or
// widths around these means. The rest pose is the T-pose with every joint
// frame aligned with the world (+Y up, the figure faces +Z, its left is +X)
// and the pelvis at the origin; feet stand on y = -floorOffset(shape).
#pragma once

#include <string>

#include "mannequin/body/skeleton.h"

namespace mannequin::body {

struct BodyShape {
  double stature = 1.75;        // metres, head top to floor at neutral factors; [1.40, 2.10]
  double arm_length = 1.0;      // factor on upper arm, forearm and hand; [0.85, 1.15]
  double leg_length = 1.0;      // factor on thigh and shank (changes height); [0.85, 1.15]
  double shoulder_width = 1.0;  // factor on shoulder and chest width; [0.85, 1.20]
  double hip_width = 1.0;       // factor on hip width; [0.85, 1.20]
  double head_size = 1.0;       // factor on the head; [0.85, 1.25]
  double girth = 1.0;           // BMI-like factor on all limb and torso radii; [0.80, 1.40]

  // True when every field is inside its documented range; otherwise *why
  // (if given) names the field, its value and the range.
  bool isValid(std::string* why = nullptr) const;
};

// Rest joint positions (24 x 3, metres, world frame, T-pose, pelvis at origin).
JointPositions restJointPositions(const BodyShape& shape);

// Height of the rest pelvis above the floor the feet stand on (metres).
double pelvisHeight(const BodyShape& shape);

}  // namespace mannequin::body
