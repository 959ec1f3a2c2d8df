// mannequin pose (--preset NAME | --file FILE) [--mirror] [--shape FILE] --export FILE(.glb|.bvh|.json|.png)
#include <cstdio>

#include "command.h"
#include "mannequin/core/error.h"
#include "mannequin/export/pose_json.h"
#include "mannequin/export/preview.h"
#include "mannequin/poses/pose_library.h"
#include "mannequin/synth/pose_sampler.h"
#if __has_include("mannequin/export/glb.h")
#include "mannequin/export/bvh.h"
#include "mannequin/export/glb.h"
#define MANNEQUIN_HAVE_GLB 1
#endif

namespace mannequin::cli {
namespace {

bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// A pose being authored must hold within the joint limits, mirrored too (the
// library's tests ask the same). Touching parts are only a warning: a sampler
// with allow_key_pose_contacts (the shipped training config) keeps them, any
// other rejects the pose's samples that still have them.
void checkAuthoredPose(const poses::KeyPose& key, const body::BodyShape& shape) {
  std::vector<std::string> violations = body::limitViolations(key.pose);
  for (const std::string& v : body::limitViolations(body::mirrorPose(key.pose))) violations.push_back(v + " (mirrored)");
  if (!violations.empty()) {
    std::string list;
    for (size_t i = 0; i < violations.size() && i < 5; ++i) list += "\n  " + violations[i];
    throw InputError(key.name + " is outside the joint limits (ranges: docs/joints.md):" + list);
  }
  const synth::BoneContacts contacts = synth::poseContacts(key.pose, shape);
  if (contacts.empty()) return;
  std::string pairs;
  for (const auto& [a, b] : contacts) {
    pairs += (pairs.empty() ? "" : ", ") + std::string(body::jointName(a)) + " and " + std::string(body::jointName(b));
  }
  std::fprintf(stderr,
               "warning: %s: body parts overlap deeply (%s); training keeps such a pose as authored only with "
               "allow_key_pose_contacts, otherwise it skips the samples that still overlap\n",
               key.name.c_str(), pairs.c_str());
}

class PoseCommand : public Command {
 public:
  CLI::App* add(CLI::App& parent) override {
    CLI::App* sub = parent.add_subcommand(
        "pose", "Pose the mannequin from a preset and export it (GLB, BVH, pose JSON or PNG)");
    CLI::Option* preset = sub->add_option("--preset", preset_, "Key pose name (see `mannequin presets`)");
    CLI::Option* file = sub->add_option("--file", key_pose_file_,
                                        "Key pose JSON file instead of a preset, e.g. one being authored "
                                        "(format: docs/formats.md, angle names: docs/joints.md)");
    preset->excludes(file);
    file->excludes(preset);
    sub->add_flag("--mirror", mirror_, "Swap left and right");
    sub->add_option("--shape", shape_file_,
                    "Body shape JSON file, holding e.g. {\"stature\": 1.8, \"girth\": 1.1} (docs/formats.md)");
    sub->add_option("--export", out_, "Output file: .glb, .bvh, .json or .png")->required();
    return sub;
  }

  int run() override {
    if (!(endsWith(out_, ".glb") || endsWith(out_, ".bvh") || endsWith(out_, ".json") ||
          endsWith(out_, ".png"))) {
      throw InputError("--export " + out_ + ": the file name must end in .glb, .bvh, .json or .png");
    }
    if (preset_.empty() == key_pose_file_.empty()) {
      throw InputError("one of --preset NAME (see `mannequin presets`) or --file KEY_POSE.json is required");
    }
    body::BodyShape shape;
    if (!shape_file_.empty()) {
      const nlohmann::json j = exporter::readJsonFile(shape_file_);
      try {
        shape = exporter::shapeFromJson(j.contains("shape") ? j["shape"] : j);
      } catch (const InputError& e) {
        throw InputError(shape_file_ + ": " + e.what());
      }
    }
    const poses::KeyPose key =
        key_pose_file_.empty() ? poses::builtinPose(preset_) : poses::readKeyPoseFile(key_pose_file_);
    if (!key_pose_file_.empty()) checkAuthoredPose(key, shape);
    body::Pose pose = poses::placeKeyPose(key, shape);
    if (mirror_) pose = body::mirrorPose(pose);
    if (endsWith(out_, ".json")) {
      exporter::PoseDocument doc;
      doc.pose = pose;
      doc.shape = shape;
      doc.extra["name"] = key.name + (mirror_ ? "_mirrored" : "");
      exporter::writePoseFile(out_, doc);
    } else if (endsWith(out_, ".png")) {
      exporter::PreviewOptions options;
      options.caption = key.name + (mirror_ ? " (mirrored)" : "");
      exporter::writePosePreview(out_, pose, shape, options);
    } else {
#ifdef MANNEQUIN_HAVE_GLB
      if (endsWith(out_, ".glb")) {
        exporter::writeGlb(out_, pose, shape);
      } else {
        exporter::writeBvh(out_, pose, shape);
      }
#else
      throw InputError("GLB and BVH export are not built in this version");
#endif
    }
    std::fprintf(stderr, "wrote %s (%s%s)\n", out_.c_str(), key.name.c_str(), mirror_ ? ", mirrored" : "");
    return 0;
  }

 private:
  std::string preset_, key_pose_file_, shape_file_, out_;
  bool mirror_ = false;
};

MANNEQUIN_REGISTER_COMMAND(PoseCommand, 20)

}  // namespace
}  // namespace mannequin::cli

