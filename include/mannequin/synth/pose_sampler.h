// Random plausible poses without motion capture: the authored key-pose
// library perturbed within the joint limits, mirrored, blended, plus a
// share sampled uniformly within the limits; poses whose primitives
// interpenetrate are rejected. Body shape varies only a little (paper 3.1).
#pragma once

#include <random>
#include <string>

#include "mannequin/body/body.h"

namespace mannequin::synth {

struct PoseSamplerOptions {
  double key_share = 0.55;      // a key pose, perturbed
  double blend_share = 0.25;    // two key poses blended per joint, perturbed
  // The rest: every joint uniform within its limits (upright pelvis).
  double mirror_probability = 0.5;
  double perturb_sigma_deg = 12;   // per limb-joint angle
  double spine_sigma_deg = 5;      // spine, neck, head
  double shape_sigma = 0.025;      // relative spread of the shape factors
  int max_attempts = 50;           // rejections before accepting the last sample
  bool isValid(std::string* why = nullptr) const;
};

struct SampledBody {
  body::Pose pose;  // world frame, grounded (lowest point on y = 0), within limits
  body::BodyShape shape;
  std::string source;  // the key pose(s) it came from, or "uniform"
  int attempts = 1;    // samples drawn until one passed the interpenetration test
};

SampledBody samplePose(const PoseSamplerOptions& options, std::mt19937_64& rng);

// True when two primitives of non-adjacent body parts overlap deeply.
bool primitivesInterpenetrate(const std::vector<body::PosedPrimitive>& primitives);

}  // namespace mannequin::synth
