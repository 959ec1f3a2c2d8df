// The study's reference poses: a small authored set kept out of the
// presets (data/study_poses/*.json, the key-pose format of pose_library.h,
// embedded in the binary at build time), so no participant has seen them
// as a preset. Each is within the joint limits and differs from every
// preset and its mirror image (tests/study check both).
#pragma once

#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "mannequin/body/body.h"
#include "mannequin/poses/pose_library.h"

namespace mannequin::study {

// Sorted by name.
const std::vector<poses::KeyPose>& referencePoses();
// Throws StudyError (bad input) listing the ids if there is none of this name.
const poses::KeyPose& referencePose(std::string_view id);

// The reference as shown to a participant: mannequin-pose/1 in the world
// frame, placed on the floor for `shape` (the participant's mannequin has
// the same shape), with "name" and "description".
nlohmann::json referencePoseJson(const poses::KeyPose& reference, const body::BodyShape& shape = {});

}  // namespace mannequin::study
