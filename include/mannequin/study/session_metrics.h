// The paper's Table 1 metrics for one session (section 4, "Evaluation
// Pipeline"), computed against the session's reference pose:
//
//   Joint3D (MPJPE): the mean distance between the 24 joints of the pose
//     and of the reference, metres, after the rigid alignment (Kabsch, the
//     joints in correspondence; rotation and translation, no scale) of the
//     pose's joints onto the reference's.
//   Chamfer: the symmetric Chamfer distance (eval::chamferDistance: the mean
//     of both directions' mean nearest-neighbour distances, metres) between
//     points sampled area-uniformly on the two posed 3D Primitive Human
//     Bodies, after the same rigid alignment.
//
// Both bodies use the reference's shape, so only the pose is compared (the
// paper fixes the shape and the participant matches a render of that same
// body). The surface samples use the same seed for both bodies, so the
// same pose scores 0 on both metrics, not a sampling noise floor. The rigid
// alignment stands in for the paper's ICP: it forgives a participant who
// misjudged the figure's overall orientation in depth.
#pragma once

#include <optional>
#include <vector>

#include <nlohmann/json.hpp>

#include "mannequin/body/body.h"
#include "mannequin/study/events.h"
#include "mannequin/study/session.h"

namespace mannequin::study {

struct MetricOptions {
  int surface_samples = 2000;  // points per body for the Chamfer distance
  unsigned seed = 1;

  bool isValid(std::string* why = nullptr) const;
};

struct PoseScore {
  double chamfer = 0;  // metres
  double joint3d = 0;  // metres (MPJPE)
  nlohmann::json toJson() const;
};

// Any frames (world or camera: the alignment removes the difference).
PoseScore scorePose(const body::Pose& pose, const body::Pose& reference, const body::BodyShape& shape,
                    const MetricOptions& options = {});
// Pose JSON (mannequin-pose/1) forms; throw InputError for a malformed pose.
PoseScore scorePose(const nlohmann::json& pose, const nlohmann::json& reference, const MetricOptions& options = {});

struct SessionMetrics {
  PoseScore final;                       // the pose sent with /finish
  PoseScore canonical;                   // the T-pose
  std::optional<PoseScore> prediction;   // sketch sessions with an interpretation (events.h)
  TimeSpent time;
  int events = 0;
  int interpretations = 0;
  nlohmann::json toJson() const;
};

// The session's own reference_pose is the reference. Throws InputError for
// a malformed final pose.
SessionMetrics sessionMetrics(const Session& session, const std::vector<StoredEvent>& events,
                              const nlohmann::json& final_pose, const MetricOptions& options = {});

}  // namespace mannequin::study
