// The pose JSON format "mannequin-pose/1" (docs/formats.md), what `infer`,
// `/api/interpret` and `pose --export x.json` write:
//
//   {"format": "mannequin-pose/1", "skeleton": "smpl24", "frame": "world",
//    "global_orient": [3], "body_pose": [69], "transl": [3],
//    "shape": {"stature": 1.75, ...},
//    "joints": {"pelvis": {"position": [x, y, z], "image": [u, v]}, ...}, ...}
//
// global_orient and body_pose are SMPL axis-angle vectors (radians);
// transl is the pelvis position in `frame` (metres). Each joint's
// `position` is relative to the pelvis, metres, in `frame` ("world": +Y up,
// the figure faces +Z; "camera": x right, y up, z toward the viewer).
// `image` (optional) is the joint in the input's own image coordinates
// (pixels, y down). Other top-level keys are kept as they are.
#pragma once

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "mannequin/body/body.h"

namespace mannequin::exporter {

struct PoseDocument {
  body::Pose pose;
  body::BodyShape shape;
  std::string frame = "world";  // "world" or "camera"
  // Per joint: the image position (pixels, y down), if known.
  body::JointArray<std::optional<Eigen::Vector2d>> image;
  // Any other top-level keys (parts, confidence, timing_ms, alternatives, ...).
  nlohmann::json extra = nlohmann::json::object();
};

nlohmann::json shapeToJson(const body::BodyShape& shape);
// Reads the shape fields present (others keep their defaults); throws
// InputError on a wrong type, an unknown field or a value out of range.
body::BodyShape shapeFromJson(const nlohmann::json& json);

nlohmann::json poseToJson(const PoseDocument& document);
// Throws InputError naming what is missing or wrong.
PoseDocument poseFromJson(const nlohmann::json& json);

// Largest |translation| coordinate an exporter accepts, metres.
inline constexpr double kMaxTranslation = 10000.0;

// Throws InputError if a rotation is zero or not finite, or the translation
// is not finite or beyond kMaxTranslation: what every exporter checks
// before writing.
void checkPoseIsUsable(const body::Pose& pose);

// File forms; throw InputError if the file cannot be read, parsed or written.
nlohmann::json readJsonFile(const std::string& path);
void writeTextFile(const std::string& path, const std::string& text);
PoseDocument readPoseFile(const std::string& path);
void writePoseFile(const std::string& path, const PoseDocument& document);

}  // namespace mannequin::exporter
