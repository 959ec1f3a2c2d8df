// Random plausible poses without motion capture: the authored key-pose
// library perturbed within the joint limits, mirrored, blended, plus a
// share sampled uniformly within the limits; poses whose primitives
// interpenetrate are rejected (optionally except the contacts the key pose
// itself has). Body shape varies only a little (paper 3.1).
#pragma once

#include <random>
#include <string>
#include <vector>

#include "mannequin/body/body.h"
#include "mannequin/poses/pose_library.h"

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
  // Which key poses the key and blend shares draw from: "core" (the first
  // 78, what every model up to interpreter-v20 saw) or "all" (core and
  // extended; poses::KeyPose::set). key_poses, when not empty, names the
  // poses to use instead (e.g. to test on held-out ones); held_out_poses
  // are left out of either (e.g. to train without them).
  std::string key_pose_set = "core";
  std::vector<std::string> key_poses;
  std::vector<std::string> held_out_poses;
  // How many times as often each core key pose is drawn as each extended
  // one, in the key and blend shares. 1 draws every chosen pose alike (and
  // the same samples as before the option existed). As the extended set
  // grows, the core poses, the everyday ones people draw most, get a
  // smaller share of training; a weight above 1 keeps them from fading.
  double core_pose_weight = 1;
  // Keep the contacts a key pose has as authored (a hand on the head, legs
  // crossed, knees hugged to the chest) in the samples drawn from it, so
  // that only new contacts reject a sample. Off, such a pose survives only
  // when the perturbation happens to pull the parts apart: hands_behind_head
  // then comes up 6% as often as a pose without contacts, and never with its
  // hands on the head. Off is what every split and model up to
  // interpreter-v23 used.
  bool allow_key_pose_contacts = false;
  // Checks the names too: every name must be a built-in pose, and some key
  // pose must remain.
  bool isValid(std::string* why = nullptr) const;
};

struct SampledBody {
  body::Pose pose;  // world frame, grounded (lowest point on y = 0), within limits
  body::BodyShape shape;
  std::string source;  // the key pose(s) it came from, or "uniform"
  int attempts = 1;    // samples drawn until one passed the interpenetration test
};

// The built-in key poses the options draw from, by name.
std::vector<const poses::KeyPose*> keyPoseChoices(const PoseSamplerOptions& options);

SampledBody samplePose(const PoseSamplerOptions& options, std::mt19937_64& rng);

// Pairs of bones (joint indices, the smaller first, sorted) whose
// primitives overlap.
using BoneContacts = std::vector<std::pair<int, int>>;

// The bone pairs of non-adjacent body parts whose primitives overlap deeply.
BoneContacts interpenetratingBones(const std::vector<body::PosedPrimitive>& primitives);

// True when two primitives of non-adjacent body parts overlap deeply, other
// than the pairs in `allowed`.
bool primitivesInterpenetrate(const std::vector<body::PosedPrimitive>& primitives,
                              const BoneContacts& allowed = {});

// The bone pairs whose primitives overlap deeply when a body of `shape`
// takes `pose` (its translation does not matter). It builds the body on each
// call: for checking one pose, not for a sampling loop.
BoneContacts poseContacts(const body::Pose& pose, const body::BodyShape& shape = {});

// The contacts a key pose has as authored, on the mean body.
BoneContacts keyPoseContacts(const poses::KeyPose& pose);

}  // namespace mannequin::synth
