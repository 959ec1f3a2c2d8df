#include "mannequin/study/replay.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "mannequin/body/skeleton.h"

namespace mannequin::study {

namespace {

using nlohmann::json;

Eigen::Vector3d jointPosition(const json& pose, int joint) {
  const std::string name(body::jointName(joint));
  const auto joints = pose.find("joints");
  if (joints == pose.end() || !joints->is_object() || !joints->contains(name) ||
      !(*joints)[name].contains("position")) {
    throw InputError("the pose has no joints." + name + ".position");
  }
  const json& p = (*joints)[name]["position"];
  if (!p.is_array() || p.size() != 3 || !std::all_of(p.begin(), p.end(), [](const json& v) { return v.is_number(); })) {
    throw InputError("joints." + name + ".position must be [x, y, z]");
  }
  return {p[0].get<double>(), p[1].get<double>(), p[2].get<double>()};
}

}  // namespace

double maxJointDistance(const json& a, const json& b) {
  double worst = 0;
  for (int j = 0; j < body::kJointCount; ++j) {
    worst = std::max(worst, (jointPosition(a, j) - jointPosition(b, j)).norm());
  }
  return worst;
}

int ReplayResult::reproducedCount() const {
  return static_cast<int>(std::count_if(steps.begin(), steps.end(), [](const ReplayStep& s) { return s.reproduced; }));
}

bool ReplayResult::allReproduced() const { return reproducedCount() == static_cast<int>(steps.size()); }

ReplayResult replaySession(const StudyStore& store, std::int64_t session, const InterpretFunction& interpret,
                           double tolerance) {
  if (!store.session(session)) {
    throw StudyError(StudyError::Kind::kNotFound,
                     "no study session " + std::to_string(session) + " in " + store.path());
  }
  ReplayResult result;
  result.session = session;
  result.tolerance = tolerance;
  for (const StoredEvent& e : store.events(session)) {
    if (e.type != "interpret") continue;
    ReplayStep step;
    step.seq = e.seq;
    step.index = e.index;
    step.t = e.t;
    if (e.data.contains("model") && e.data["model"].is_string()) step.recorded_model = e.data["model"];
    try {
      const json query = e.data.contains("query") ? e.data["query"] : json::object();
      const json again = interpret(e.data.at("sketch"), query);
      step.max_joint_error = maxJointDistance(e.data.at("result"), again);
      step.reproduced = std::isfinite(step.max_joint_error) && step.max_joint_error <= tolerance;
    } catch (const std::exception& error) {
      step.error = error.what();
      step.max_joint_error = std::numeric_limits<double>::infinity();
    }
    result.steps.push_back(step);
  }
  return result;
}

}  // namespace mannequin::study
