#include "mannequin/study/reference_poses.h"

#include <algorithm>

#include "mannequin/export/pose_json.h"
#include "mannequin/study/session.h"

namespace mannequin::study {

// Defined in the generated embedded_study_poses.cpp: {file name, file text}.
std::vector<std::pair<std::string_view, std::string_view>> embeddedStudyPoseFiles();

namespace {

std::vector<poses::KeyPose> parseEmbedded() {
  std::vector<poses::KeyPose> out;
  for (const auto& [file, text] : embeddedStudyPoseFiles()) {
    const std::string source = "data/study_poses/" + std::string(file);
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(text);
    } catch (const nlohmann::json::parse_error& e) {
      throw InputError(source + " is not valid JSON: " + e.what());
    }
    out.push_back(poses::keyPoseFromJson(j, source));
  }
  std::sort(out.begin(), out.end(), [](const poses::KeyPose& a, const poses::KeyPose& b) { return a.name < b.name; });
  return out;
}

}  // namespace

const std::vector<poses::KeyPose>& referencePoses() {
  static const std::vector<poses::KeyPose> poses = parseEmbedded();
  return poses;
}

const poses::KeyPose& referencePose(std::string_view id) {
  for (const poses::KeyPose& k : referencePoses()) {
    if (k.name == id) return k;
  }
  std::string ids;
  for (const poses::KeyPose& k : referencePoses()) ids += (ids.empty() ? "" : ", ") + k.name;
  throw StudyError(StudyError::Kind::kBadInput,
                   "\"" + std::string(id) + "\" is not a study reference pose; the references are " + ids);
}

nlohmann::json referencePoseJson(const poses::KeyPose& reference, const body::BodyShape& shape) {
  exporter::PoseDocument document;
  document.pose = poses::placeKeyPose(reference, shape);
  document.shape = shape;
  document.frame = "world";
  document.extra = {{"name", reference.name}, {"description", reference.description}};
  return exporter::poseToJson(document);
}

}  // namespace mannequin::study
