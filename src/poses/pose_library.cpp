#include "mannequin/poses/pose_library.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <numbers>

#include "mannequin/core/error.h"

namespace mannequin::poses {

// Defined in the generated embedded_poses.cpp: {file name, file text}.
std::vector<std::pair<std::string_view, std::string_view>> embeddedPoseFiles();

namespace {

using nlohmann::json;
constexpr double kDeg = std::numbers::pi / 180.0;

bool isSnakeCase(std::string_view s) {
  return !s.empty() && std::islower(static_cast<unsigned char>(s[0])) &&
         std::all_of(s.begin(), s.end(), [](char c) {
           return std::islower(static_cast<unsigned char>(c)) ||
                  std::isdigit(static_cast<unsigned char>(c)) || c == '_';
         });
}

body::AnatomicalAngles readAngles(const json& fields, int joint, const std::string& where) {
  if (!fields.is_object()) throw InputError(where + ": must be an object of angles in degrees");
  const body::AnatomicalNames names = body::anatomicalNames(joint);
  body::AnatomicalAngles a;
  for (const auto& [key, value] : fields.items()) {
    if (!value.is_number() || !std::isfinite(value.get<double>())) {
      throw InputError(where + "." + key + " must be a number of degrees");
    }
    const double radians = value.get<double>() * kDeg;
    if (!names.flexion.empty() && key == names.flexion) {
      a.flexion = radians;
    } else if (!names.abduction.empty() && key == names.abduction) {
      a.abduction = radians;
    } else if (!names.twist.empty() && key == names.twist) {
      a.twist = radians;
    } else {
      std::string known;
      for (std::string_view n : {names.flexion, names.abduction, names.twist}) {
        if (!n.empty()) known += (known.empty() ? "" : ", ") + std::string(n);
      }
      throw InputError(where + ": unknown field \"" + key + "\" (this joint has: " + known + ")");
    }
  }
  return a;
}

json writeAngles(int joint, const body::AnatomicalAngles& a) {
  const body::AnatomicalNames names = body::anatomicalNames(joint);
  json j = json::object();
  auto put = [&](std::string_view name, double radians) {
    const double deg = std::round(radians / kDeg * 1e4) / 1e4;
    if (!name.empty() && deg != 0.0) j[std::string(name)] = deg;
  };
  put(names.flexion, a.flexion);
  put(names.abduction, a.abduction);
  put(names.twist, a.twist);
  return j;
}

std::vector<KeyPose> parseEmbedded() {
  std::vector<KeyPose> out;
  for (const auto& [file, text] : embeddedPoseFiles()) {
    json j;
    try {
      j = json::parse(text);
    } catch (const json::parse_error& e) {
      throw InputError("data/poses/" + std::string(file) + " is not valid JSON: " + e.what());
    }
    out.push_back(keyPoseFromJson(j, "data/poses/" + std::string(file)));
  }
  std::sort(out.begin(), out.end(), [](const KeyPose& a, const KeyPose& b) { return a.name < b.name; });
  return out;
}

}  // namespace

KeyPose keyPoseFromJson(const json& j, std::string_view source) {
  const std::string where(source);
  if (!j.is_object()) throw InputError(where + ": a key pose must be a JSON object");
  KeyPose k;
  if (!j.contains("name") || !j["name"].is_string() || !isSnakeCase(j["name"].get<std::string>())) {
    throw InputError(where + ": \"name\" must be a lower_snake_case string");
  }
  k.name = j["name"].get<std::string>();
  if (j.contains("description")) {
    if (!j["description"].is_string()) throw InputError(where + ": \"description\" must be a string");
    k.description = j["description"].get<std::string>();
  }
  if (j.contains("tags")) {
    if (!j["tags"].is_array()) throw InputError(where + ": \"tags\" must be an array of strings");
    for (const json& t : j["tags"]) {
      if (!t.is_string()) throw InputError(where + ": \"tags\" must be an array of strings");
      k.tags.push_back(t.get<std::string>());
    }
  }
  if (j.contains("root")) {
    k.pose.rotation[body::kPelvis] =
        body::fromAnatomical(body::kPelvis, readAngles(j["root"], body::kPelvis, where + ": root"));
  }
  if (j.contains("translation")) {
    const json& t = j["translation"];
    if (!t.is_array() || t.size() != 3 || !std::all_of(t.begin(), t.end(), [](const json& v) { return v.is_number(); })) {
      throw InputError(where + ": \"translation\" must be [x, y, z] in metres");
    }
    k.pose.translation = {t[0].get<double>(), t[1].get<double>(), t[2].get<double>()};
    k.grounded = false;
  }
  if (j.contains("joints")) {
    if (!j["joints"].is_object()) throw InputError(where + ": \"joints\" must be an object");
    for (const auto& [name, fields] : j["joints"].items()) {
      const auto joint = body::jointFromName(name);
      if (!joint || *joint == body::kPelvis) {
        throw InputError(where + ": unknown joint \"" + name +
                         "\" (use the SMPL names, e.g. left_elbow; the pelvis is \"root\")");
      }
      k.pose.rotation[*joint] = body::fromAnatomical(*joint, readAngles(fields, *joint, where + ": " + name));
    }
  }
  if (j.contains("set")) {
    const json& set = j["set"];
    if (!set.is_string() || std::none_of(std::begin(kKeyPoseSets), std::end(kKeyPoseSets),
                                         [&](const char* s) { return set.get<std::string>() == s; })) {
      throw InputError(where + ": \"set\" must be \"core\" or \"extended\"");
    }
    k.set = set.get<std::string>();
  }
  for (const auto& item : j.items()) {
    static const char* kKnown[] = {"name", "description", "tags", "root", "translation", "joints", "set"};
    const std::string& key = item.key();
    if (std::none_of(std::begin(kKnown), std::end(kKnown), [&](const char* s) { return key == s; })) {
      throw InputError(where + ": unknown key \"" + key + "\"");
    }
  }
  return k;
}

json keyPoseToJson(const KeyPose& k) {
  json j = {{"name", k.name}, {"description", k.description}, {"tags", k.tags}};
  const json root = writeAngles(body::kPelvis, body::toAnatomical(body::kPelvis, k.pose.rotation[0]));
  if (!root.empty()) j["root"] = root;
  if (!k.grounded) {
    j["translation"] = {k.pose.translation.x(), k.pose.translation.y(), k.pose.translation.z()};
  }
  json joints = json::object();
  for (int joint = 1; joint < body::kJointCount; ++joint) {
    const json angles = writeAngles(joint, body::toAnatomical(joint, k.pose.rotation[joint]));
    if (!angles.empty()) joints[std::string(body::jointName(joint))] = angles;
  }
  j["joints"] = joints;
  if (k.set != "core") j["set"] = k.set;
  return j;
}

const std::vector<KeyPose>& builtinPoses() {
  static const std::vector<KeyPose> poses = parseEmbedded();
  return poses;
}

const KeyPose& builtinPose(std::string_view name) {
  for (const KeyPose& k : builtinPoses()) {
    if (k.name == name) return k;
  }
  throw InputError("unknown preset \"" + std::string(name) + "\"; `mannequin presets` lists the names");
}

KeyPose readKeyPoseFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot read the key pose file (check the path)");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::parse_error& e) {
    throw InputError(path + " is not valid JSON: " + e.what());
  }
  return keyPoseFromJson(j, path);
}

body::Pose groundPose(const body::Pose& pose, const body::BodyShape& shape) {
  body::Pose out = pose;
  out.translation.setZero();
  const body::PrimitiveBody primitives = body::buildPrimitiveBody(shape);
  const double lowest = body::lowestPoint(
      body::posePrimitives(primitives, body::forwardKinematics(body::Skeleton::fromShape(shape), out)));
  out.translation = Eigen::Vector3d(0.0, -lowest, 0.0);
  return out;
}

body::Pose placeKeyPose(const KeyPose& key_pose, const body::BodyShape& shape) {
  return key_pose.grounded ? groundPose(key_pose.pose, shape) : key_pose.pose;
}

}  // namespace mannequin::poses
