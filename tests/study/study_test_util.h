// Small builders shared by the study tests: valid pose and sketch JSON,
// events and batches.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mannequin/body/body.h"
#include "mannequin/export/pose_json.h"
#include "mannequin/study/events.h"
#include "mannequin/study/reference_poses.h"

namespace mannequin::study::testing {

using nlohmann::json;

inline json poseJson(const body::Pose& pose, const body::BodyShape& shape = {}, const std::string& frame = "world") {
  exporter::PoseDocument document;
  document.pose = pose;
  document.shape = shape;
  document.frame = frame;
  return exporter::poseToJson(document);
}

// The pose with one joint turned by `degrees` about an axis across its bone
// (z for the arms, which lie along x at rest; x for the rest), so that it
// swings the bone rather than rolling it.
inline body::Pose bent(const body::Pose& pose, int joint, double degrees) {
  const std::string name(body::jointName(joint));
  const bool arm = name.find("collar") != std::string::npos || name.find("shoulder") != std::string::npos ||
                   name.find("elbow") != std::string::npos || name.find("wrist") != std::string::npos ||
                   name.find("hand") != std::string::npos;
  const Eigen::Vector3d axis = arm ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
  body::Pose out = pose;
  out.rotation[joint] = out.rotation[joint] * Eigen::Quaterniond(Eigen::AngleAxisd(degrees * 3.14159265358979 / 180.0, axis));
  return out;
}

inline body::Pose referenceBodyPose(const std::string& id) {
  return exporter::poseFromJson(referencePoseJson(referencePose(id))).pose;
}

inline json smallSketch(int strokes = 1) {
  json s = {{"width", 400}, {"height", 300}, {"strokes", json::array()}};
  for (int i = 0; i < strokes; ++i) {
    s["strokes"].push_back({{"points", {{10 + i, 20}, {30 + i, 40}, {50 + i, 45}}}});
  }
  return s;
}

inline json eventJson(double t, const std::string& type, json data = json::object()) {
  return {{"t", t}, {"type", type}, {"data", std::move(data)}};
}

inline StoredEvent stored(double t, const std::string& type, json data = json::object(), std::int64_t seq = 1,
                          int index = 0) {
  StoredEvent e;
  e.t = t;
  e.type = type;
  e.data = std::move(data);
  e.seq = seq;
  e.index = index;
  return e;
}

inline EventBatch batchOf(std::int64_t seq, int events, double t0 = 0) {
  EventBatch b;
  b.seq = seq;
  for (int i = 0; i < events; ++i) {
    Event e;
    e.t = t0 + 10.0 * i;
    e.type = "view";
    e.data = {{"batch", seq}, {"i", i}};
    b.events.push_back(e);
  }
  return b;
}

}  // namespace mannequin::study::testing
