#include "mannequin/export/pose_json.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "mannequin/core/error.h"

namespace mannequin::exporter {
namespace {

using nlohmann::json;

struct ShapeField {
  const char* name;
  double body::BodyShape::*field;
};
constexpr ShapeField kShapeFields[] = {
    {"stature", &body::BodyShape::stature},
    {"arm_length", &body::BodyShape::arm_length},
    {"leg_length", &body::BodyShape::leg_length},
    {"shoulder_width", &body::BodyShape::shoulder_width},
    {"hip_width", &body::BodyShape::hip_width},
    {"head_size", &body::BodyShape::head_size},
    {"girth", &body::BodyShape::girth},
};

std::vector<double> readNumbers(const json& j, const char* key, size_t count) {
  if (!j.contains(key)) throw InputError(std::string("pose JSON: missing \"") + key + "\"");
  const json& a = j.at(key);
  if (!a.is_array() || a.size() != count) {
    throw InputError(std::string("pose JSON: \"") + key + "\" must be an array of " +
                     std::to_string(count) + " numbers");
  }
  std::vector<double> out;
  for (const json& v : a) {
    if (!v.is_number() || !std::isfinite(v.get<double>())) {
      throw InputError(std::string("pose JSON: \"") + key + "\" holds a value that is not a finite number");
    }
    out.push_back(v.get<double>());
  }
  return out;
}

json vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

}  // namespace

json shapeToJson(const body::BodyShape& shape) {
  json j = json::object();
  for (const ShapeField& f : kShapeFields) j[f.name] = shape.*(f.field);
  return j;
}

body::BodyShape shapeFromJson(const json& j) {
  if (!j.is_object()) throw InputError("shape must be a JSON object such as {\"stature\": 1.8}");
  body::BodyShape shape;
  for (const auto& [key, value] : j.items()) {
    const ShapeField* match = nullptr;
    for (const ShapeField& f : kShapeFields) {
      if (key == f.name) match = &f;
    }
    if (!match) {
      throw InputError("shape: unknown field \"" + key +
                       "\" (known: stature, arm_length, leg_length, shoulder_width, hip_width, "
                       "head_size, girth)");
    }
    if (!value.is_number()) throw InputError("shape." + key + " must be a number");
    shape.*(match->field) = value.get<double>();
  }
  std::string why;
  if (!shape.isValid(&why)) throw InputError(why);
  return shape;
}

json poseToJson(const PoseDocument& doc) {
  const body::AxisAngleVector aa = body::toAxisAngle(doc.pose);
  json j = doc.extra.is_object() ? doc.extra : json::object();
  j["format"] = "mannequin-pose/1";
  j["skeleton"] = "smpl24";
  j["frame"] = doc.frame;
  j["global_orient"] = json::array({aa[0], aa[1], aa[2]});
  j["body_pose"] = json(std::vector<double>(aa.begin() + 3, aa.end()));
  j["transl"] = vec(doc.pose.translation);
  j["shape"] = shapeToJson(doc.shape);
  const body::JointTransforms fk =
      body::forwardKinematics(body::Skeleton::fromShape(doc.shape), doc.pose);
  json joints = json::object();
  for (int k = 0; k < body::kJointCount; ++k) {
    json joint = {{"position", vec(fk.position[k] - fk.position[body::kPelvis])}};
    if (doc.image[k]) joint["image"] = json::array({doc.image[k]->x(), doc.image[k]->y()});
    joints[std::string(body::jointName(k))] = joint;
  }
  j["joints"] = joints;
  return j;
}

PoseDocument poseFromJson(const json& j) {
  if (!j.is_object()) throw InputError("pose JSON must be an object with global_orient and body_pose");
  if (j.contains("format") && j["format"] != "mannequin-pose/1") {
    throw InputError("pose JSON: format must be \"mannequin-pose/1\"");
  }
  PoseDocument doc;
  const std::vector<double> global = readNumbers(j, "global_orient", 3);
  const std::vector<double> body_pose = readNumbers(j, "body_pose", 3 * (body::kJointCount - 1));
  body::AxisAngleVector aa{};
  std::copy(global.begin(), global.end(), aa.begin());
  std::copy(body_pose.begin(), body_pose.end(), aa.begin() + 3);
  Eigen::Vector3d transl = Eigen::Vector3d::Zero();
  if (j.contains("transl")) {
    const std::vector<double> t = readNumbers(j, "transl", 3);
    transl = {t[0], t[1], t[2]};
  }
  doc.pose = body::fromAxisAngle(aa, transl);
  if (j.contains("shape")) doc.shape = shapeFromJson(j["shape"]);
  if (j.contains("frame")) {
    if (!j["frame"].is_string() || (j["frame"] != "world" && j["frame"] != "camera")) {
      throw InputError("pose JSON: \"frame\" must be \"world\" or \"camera\"");
    }
    doc.frame = j["frame"].get<std::string>();
  }
  if (j.contains("joints") && j["joints"].is_object()) {
    for (const auto& [name, joint] : j["joints"].items()) {
      const auto index = body::jointFromName(name);
      if (!index) throw InputError("pose JSON: unknown joint \"" + name + "\"");
      if (joint.is_object() && joint.contains("image")) {
        const std::vector<double> uv = readNumbers(joint, "image", 2);
        doc.image[*index] = Eigen::Vector2d(uv[0], uv[1]);
      }
    }
  }
  for (const auto& item : j.items()) {
    static const char* kOwn[] = {"format", "skeleton", "frame", "global_orient", "body_pose",
                                 "transl", "shape", "joints"};
    const std::string& key = item.key();
    if (std::none_of(std::begin(kOwn), std::end(kOwn), [&](const char* k) { return key == k; })) {
      doc.extra[key] = item.value();
    }
  }
  return doc;
}

void checkPoseIsUsable(const body::Pose& pose) {
  for (int j = 0; j < body::kJointCount; ++j) {
    const Eigen::Vector4d q = pose.rotation[j].coeffs();
    if (!q.allFinite() || q.norm() < 1e-9)
      throw InputError("pose rotation of " + std::string(body::jointName(j)) +
                       " is not a usable quaternion (zero or not finite)");
  }
  if (!pose.translation.allFinite()) throw InputError("pose translation is not finite");
  // GLB stores positions as 32-bit floats: far beyond this they lose the
  // millimetres of the mesh, and past 3.4e38 they become infinite.
  if (pose.translation.cwiseAbs().maxCoeff() > kMaxTranslation) {
    throw InputError("pose translation (transl) is more than " + std::to_string(static_cast<int>(kMaxTranslation)) +
                     " m from the origin; move the mannequin nearer");
  }
}

json readJsonFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot read " + path + ": no such file or not readable");
  std::stringstream buffer;
  buffer << in.rdbuf();
  try {
    return json::parse(buffer.str());
  } catch (const json::parse_error& e) {
    throw InputError(path + " is not valid JSON: " + e.what());
  }
}

void writeTextFile(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw InputError("cannot write " + path + ": check that the folder exists and is writable");
  out << text;
  out.close();
  if (!out) throw InputError("writing " + path + " failed (disk full?)");
}

PoseDocument readPoseFile(const std::string& path) {
  try {
    return poseFromJson(readJsonFile(path));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": " + e.what());
  }
}

void writePoseFile(const std::string& path, const PoseDocument& document) {
  writeTextFile(path, poseToJson(document).dump(2) + "\n");
}

}  // namespace mannequin::exporter
