#include "mannequin/study/session_metrics.h"

#include <memory>
#include <mutex>
#include <random>

#include "mannequin/eval/metrics.h"
#include "mannequin/export/pose_json.h"

namespace mannequin::study {

namespace {

using nlohmann::json;

std::vector<int> allJoints() {
  std::vector<int> all(body::kJointCount);
  for (int j = 0; j < body::kJointCount; ++j) all[j] = j;
  return all;
}

// The body's primitives and surface sampler, built once per shape: the
// sampler measures every surface chart (about 50 ms), and a study uses one
// shape throughout.
struct SurfaceModel {
  explicit SurfaceModel(const body::BodyShape& s) : shape(s), primitives(body::buildPrimitiveBody(s)), sampler(primitives) {}
  body::BodyShape shape;
  body::PrimitiveBody primitives;
  body::SurfaceSampler sampler;
};

bool sameShape(const body::BodyShape& a, const body::BodyShape& b) {
  return a.stature == b.stature && a.arm_length == b.arm_length && a.leg_length == b.leg_length &&
         a.shoulder_width == b.shoulder_width && a.hip_width == b.hip_width && a.head_size == b.head_size &&
         a.girth == b.girth;
}

std::shared_ptr<const SurfaceModel> surfaceModel(const body::BodyShape& shape) {
  static std::mutex mutex;
  static std::shared_ptr<const SurfaceModel> last;
  std::lock_guard<std::mutex> lock(mutex);
  if (!last || !sameShape(last->shape, shape)) last = std::make_shared<const SurfaceModel>(shape);
  return last;
}

}  // namespace

bool MetricOptions::isValid(std::string* why) const {
  if (surface_samples < 1) {
    if (why) *why = "surface_samples must be at least 1";
    return false;
  }
  return true;
}

json PoseScore::toJson() const { return {{"chamfer", chamfer}, {"joint3d", joint3d}}; }

PoseScore scorePose(const body::Pose& pose, const body::Pose& reference, const body::BodyShape& shape,
                    const MetricOptions& options) {
  MANNEQUIN_CHECK(options.isValid());
  const body::Skeleton skeleton = body::Skeleton::fromShape(shape);
  const body::JointTransforms fp = body::forwardKinematics(skeleton, pose);
  const body::JointTransforms fr = body::forwardKinematics(skeleton, reference);
  const Eigen::MatrixX3d jp = eval::selectJoints(fp.position, allJoints());
  const Eigen::MatrixX3d jr = eval::selectJoints(fr.position, allJoints());
  const eval::Alignment rigid = eval::rigidAlignment(jp, jr);
  PoseScore score;
  score.joint3d = eval::meanDistance(rigid.apply(jp), jr);
  // The same seed for both bodies: the same points on each primitive, so
  // equal poses give equal point sets.
  const std::shared_ptr<const SurfaceModel> model = surfaceModel(shape);
  std::mt19937_64 rng_pose(options.seed), rng_reference(options.seed);
  const Eigen::MatrixX3d sp =
      model->sampler.sample(body::posePrimitives(model->primitives, fp), options.surface_samples, rng_pose);
  const Eigen::MatrixX3d sr =
      model->sampler.sample(body::posePrimitives(model->primitives, fr), options.surface_samples, rng_reference);
  score.chamfer = eval::chamferDistance(rigid.apply(sp), sr);
  return score;
}

PoseScore scorePose(const json& pose, const json& reference, const MetricOptions& options) {
  const exporter::PoseDocument p = exporter::poseFromJson(pose);
  const exporter::PoseDocument r = exporter::poseFromJson(reference);
  return scorePose(p.pose, r.pose, r.shape, options);
}

json SessionMetrics::toJson() const {
  return {{"final", final.toJson()},
          {"canonical", canonical.toJson()},
          {"prediction", prediction ? prediction->toJson() : json(nullptr)},
          {"time", time.toJson()},
          {"events", events},
          {"interpretations", interpretations}};
}

SessionMetrics sessionMetrics(const Session& session, const std::vector<StoredEvent>& events, const json& final_pose,
                              const MetricOptions& options) {
  const exporter::PoseDocument reference = exporter::poseFromJson(session.reference_pose);
  const auto score = [&](const json& pose) {
    return scorePose(exporter::poseFromJson(pose).pose, reference.pose, reference.shape, options);
  };
  SessionMetrics m;
  m.final = score(final_pose);
  m.canonical = scorePose(body::Pose(), reference.pose, reference.shape, options);
  if (session.mode == Mode::kSketch) {
    if (const auto prediction = sketchPrediction(events)) m.prediction = score(*prediction);
  }
  m.time = timeSpent(events, session.mode);
  m.events = static_cast<int>(events.size());
  for (const StoredEvent& e : events) m.interpretations += e.type == "interpret" ? 1 : 0;
  return m;
}

}  // namespace mannequin::study
