// Pose JSON parsing (exporter::poseFromJson: mannequin-pose/1, what
// /api/interpret answers and the exporters read), and the exporters on every
// usable pose.
#include "fuzz_target.h"

#include <nlohmann/json.hpp>

#include "mannequin/body/pose.h"
#include "mannequin/core/error.h"
#include "mannequin/export/bvh.h"
#include "mannequin/export/glb.h"
#include "mannequin/export/pose_json.h"

using namespace mannequin;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // Not JSON at all is the JSON library's business; a JSON value of any
  // shape must be read or refused by ours.
  const nlohmann::json json = nlohmann::json::parse(fuzz::asText(data, size), nullptr, /*allow_exceptions=*/false);
  if (json.is_discarded()) return 0;
  exporter::PoseDocument document;
  try {
    document = exporter::poseFromJson(json);
    exporter::checkPoseIsUsable(document.pose);
  } catch (const InputError&) {
    return 0;
  }
  // A usable pose reads back the same from what we write, and exports.
  const exporter::PoseDocument again = exporter::poseFromJson(exporter::poseToJson(document));
  fuzz::expect(body::maxRotationDifference(again.pose, document.pose) < 1e-6,
               "pose JSON round trip changed a rotation");
  fuzz::expect(!exporter::bvhText(document.pose, document.shape).empty(), "an empty BVH for a usable pose");
  fuzz::expect(!exporter::glbBytes(document.pose, document.shape).empty(), "an empty GLB for a usable pose");
  return 0;
}
