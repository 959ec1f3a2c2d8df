// The library of authored key poses (data/poses/*.json, embedded in the
// binary at build time) and their readable file format:
//
//   {"name": "walk", "description": "...", "tags": ["locomotion"],
//    "root": {"flexion": 0, "lateral": 0, "twist": 0},
//    "translation": [x, y, z],                // optional; default: grounded
//    "joints": {"left_hip": {"flexion": 25}, "right_knee": {"flexion": 15}, ...},
//    "set": "extended"}                       // optional; default: "core"
//
// Angles are degrees in each joint's anatomical coordinates (names per
// joint from body::anatomicalNames, listed in docs/joints.md); omitted
// joints and fields are 0 (the T-pose). "root" rotates the pelvis (global
// orientation). Without "translation" the pose is grounded: centred over
// the origin with its lowest point on the floor y = 0. "set" groups the
// library so that a training config can choose what it samples from:
// "core" holds the first 78 poses (every model up to interpreter-v20
// trained on these alone), "extended" the poses added later.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "mannequin/body/body.h"

namespace mannequin::poses {

struct KeyPose {
  std::string name;  // lower_snake_case
  std::string description;
  std::vector<std::string> tags;
  body::Pose pose;  // rotations; translation is used only when !grounded
  bool grounded = true;
  std::string set = "core";  // one of kKeyPoseSets
};

// The sets a key pose may belong to.
inline constexpr const char* kKeyPoseSets[] = {"core", "extended"};

// Throws InputError naming the file (source), joint and field on any error
// (unknown joint or field, non-numeric value, bad name).
KeyPose keyPoseFromJson(const nlohmann::json& json, std::string_view source);
nlohmann::json keyPoseToJson(const KeyPose& key_pose);

// The embedded library, sorted by name.
const std::vector<KeyPose>& builtinPoses();
// Throws InputError listing how to see the names if there is no such preset.
const KeyPose& builtinPose(std::string_view name);
// A key pose file (the format above), e.g. one being authored; throws
// InputError naming the file on any error.
KeyPose readKeyPoseFile(const std::string& path);

// The key pose placed for a body shape: grounded poses get the translation
// that puts the lowest point of the mannequin on y = 0 with the pelvis over
// the origin (x = z = 0).
body::Pose placeKeyPose(const KeyPose& key_pose, const body::BodyShape& shape);
// Same for any pose: keeps its rotations, grounds it.
body::Pose groundPose(const body::Pose& pose, const body::BodyShape& shape);

}  // namespace mannequin::poses
