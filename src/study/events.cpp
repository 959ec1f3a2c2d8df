#include "mannequin/study/events.h"

#include <algorithm>
#include <cmath>

#include "mannequin/body/skeleton.h"
#include "mannequin/export/pose_json.h"
#include "mannequin/sketch/sketch_json.h"

namespace mannequin::study {

namespace {

using nlohmann::json;

[[noreturn]] void bad(const std::string& message) { throw StudyError(StudyError::Kind::kBadInput, message); }

std::string typeList() {
  std::string list;
  for (const std::string& t : eventTypes()) list += (list.empty() ? "" : ", ") + t;
  return list;
}

// A whole number held by a JSON number (3 or 3.0), if it is one.
std::optional<std::int64_t> wholeNumber(const json& j) {
  if (j.is_number_integer()) return j.get<std::int64_t>();
  if (j.is_number_unsigned()) {
    const auto u = j.get<std::uint64_t>();
    if (u > static_cast<std::uint64_t>(INT64_MAX)) return std::nullopt;
    return static_cast<std::int64_t>(u);
  }
  if (j.is_number_float()) {
    const double d = j.get<double>();
    if (std::isfinite(d) && d == std::floor(d) && std::fabs(d) < 9.0e15) return static_cast<std::int64_t>(d);
  }
  return std::nullopt;
}

void checkPose(const json& data, const char* key, const std::string& where, bool required) {
  const auto it = data.find(key);
  if (it == data.end()) {
    if (required) bad(where + ".data." + key + " is missing: give the pose JSON (mannequin-pose/1)");
    return;
  }
  try {
    exporter::poseFromJson(*it);
  } catch (const InputError& e) {
    bad(where + ".data." + key + " is not a pose JSON (mannequin-pose/1): " + e.what());
  }
}

void checkOptionalIndex(const json& data, const char* key, const std::string& where) {
  const auto it = data.find(key);
  if (it == data.end()) return;
  const auto n = wholeNumber(*it);
  if (!n || *n < 0) bad(where + ".data." + key + " must be a whole number >= 0");
}

void checkData(const std::string& type, const json& data, const std::string& where) {
  if (type == "stroke") {
    const auto stroke = data.find("stroke");
    if (stroke == data.end() || !stroke->is_object() || !stroke->contains("points") ||
        !(*stroke)["points"].is_array()) {
      bad(where + ".data.stroke must be the stroke as sketch JSON has it: {\"points\": [[x, y], ...], \"t\": [...]}");
    }
  } else if (type == "stroke_erase") {
    checkOptionalIndex(data, "index", where);
  } else if (type == "interpret") {
    const auto sketch = data.find("sketch");
    if (sketch == data.end()) bad(where + ".data.sketch is missing: give the sketch JSON sent to /api/interpret");
    try {
      sketch::sketchFromJson(*sketch, where + ".data.sketch");
    } catch (const InputError& e) {
      bad(e.what());
    }
    const auto result = data.find("result");
    if (result == data.end()) bad(where + ".data.result is missing: give the pose JSON /api/interpret answered");
    checkPose(data, "result", where, true);
    const auto query = data.find("query");
    if (query != data.end()) {
      if (!query->is_object()) bad(where + ".data.query must be an object {\"fit\": true, \"alternatives\": 3}");
      if (query->contains("fit") && !(*query)["fit"].is_boolean()) bad(where + ".data.query.fit must be true or false");
      if (query->contains("alternatives")) {
        const auto n = wholeNumber((*query)["alternatives"]);
        if (!n || *n < 0 || *n > 8) bad(where + ".data.query.alternatives must be a whole number from 0 to 8");
      }
    }
    if (data.contains("model") && !data["model"].is_string()) {
      bad(where + ".data.model must be a string: the model's name from /api/health");
    }
  } else if (type == "alternative") {
    checkPose(data, "pose", where, true);
    checkOptionalIndex(data, "index", where);
  } else if (type == "fk" || type == "ik") {
    const auto joint = data.find("joint");
    if (joint == data.end() || !joint->is_string() || !body::jointFromName(joint->get<std::string>())) {
      bad(where + ".data.joint must name the joint the handle moved (an SMPL joint name such as \"left_wrist\")");
    }
  } else if (type == "undo" || type == "redo") {
    const auto of = data.find("of");
    if (of != data.end() && !(of->is_string() && (*of == "sketch" || *of == "pose"))) {
      bad(where + ".data.of must be \"sketch\" or \"pose\" (what the " + type + " changed)");
    }
  }
  if (type != "alternative") checkPose(data, "pose", where, false);
}

}  // namespace

const std::vector<std::string>& eventTypes() {
  static const std::vector<std::string> types = {"stroke", "stroke_erase", "sketch_clear", "interpret",
                                                 "alternative", "fk", "ik", "pose_reset", "undo", "redo",
                                                 "task_start", "view", "task_done"};
  return types;
}

Activity eventActivity(const Event& e) {
  const std::string& t = e.type;
  if (t == "stroke" || t == "stroke_erase" || t == "sketch_clear" || t == "interpret" || t == "alternative") {
    return Activity::kSketching;
  }
  if (t == "fk" || t == "ik" || t == "pose_reset") return Activity::kRefining;
  if (t == "undo" || t == "redo") {
    const auto of = e.data.find("of");
    if (of != e.data.end() && *of == "sketch") return Activity::kSketching;
    if (of != e.data.end() && *of == "pose") return Activity::kRefining;
  }
  return Activity::kNeutral;
}

Event eventFromJson(const json& j, const std::string& where) {
  if (!j.is_object()) bad(where + " must be an object {\"t\": ms, \"type\": \"...\", \"data\": {...}}");
  Event e;
  const auto t = j.find("t");
  if (t == j.end() || !t->is_number() || !std::isfinite(t->get<double>()) || t->get<double>() < 0) {
    bad(where + ".t must be a number >= 0: milliseconds since the task started");
  }
  e.t = t->get<double>();
  const auto type = j.find("type");
  if (type == j.end() || !type->is_string()) bad(where + ".type must be a string, one of " + typeList());
  e.type = type->get<std::string>();
  if (std::find(eventTypes().begin(), eventTypes().end(), e.type) == eventTypes().end()) {
    bad(where + ".type \"" + e.type + "\" is not an event type; use one of " + typeList());
  }
  const auto data = j.find("data");
  if (data != j.end() && !data->is_null()) {
    if (!data->is_object()) bad(where + ".data must be an object");
    e.data = *data;
  }
  checkData(e.type, e.data, where);
  return e;
}

EventBatch eventBatchFromJson(const json& j) {
  if (!j.is_object()) bad("the body must be an object {\"seq\": n, \"events\": [...]}");
  EventBatch batch;
  const auto seq = j.find("seq");
  const auto n = seq == j.end() ? std::nullopt : wholeNumber(*seq);
  if (!n || *n < 1) bad("\"seq\" must be a whole number >= 1: the batch's number, 1 for the session's first");
  batch.seq = *n;
  const auto events = j.find("events");
  if (events == j.end() || !events->is_array()) bad("\"events\" must be an array of {\"t\", \"type\", \"data\"}");
  if (events->size() > static_cast<std::size_t>(kMaxEventsPerBatch)) {
    bad("a batch holds at most " + std::to_string(kMaxEventsPerBatch) + " events, this one " +
        std::to_string(events->size()) + "; send smaller batches");
  }
  batch.events.reserve(events->size());
  for (std::size_t i = 0; i < events->size(); ++i) {
    batch.events.push_back(eventFromJson((*events)[i], "events[" + std::to_string(i) + "]"));
  }
  return batch;
}

json eventToJson(const Event& e) { return {{"t", e.t}, {"type", e.type}, {"data", e.data}}; }

json TimeSpent::toJson() const {
  return {{"sketching_s", sketching_s}, {"refining_s", refining_s}, {"total_s", total_s}};
}

TimeSpent timeSpent(const std::vector<StoredEvent>& events, Mode mode) {
  TimeSpent time;
  Activity phase = mode == Mode::kSketch ? Activity::kSketching : Activity::kRefining;
  double previous = 0;
  for (const StoredEvent& e : events) {
    const Activity activity = eventActivity(e);
    const Activity counted = activity == Activity::kNeutral ? phase : activity;
    // A clock that steps back adds nothing (and is not taken back).
    const double dt = std::max(0.0, e.t - previous) / 1000.0;
    (counted == Activity::kSketching ? time.sketching_s : time.refining_s) += dt;
    previous = std::max(previous, e.t);
    if (activity != Activity::kNeutral) phase = activity;
    if (e.type == "task_done") break;
  }
  time.total_s = time.sketching_s + time.refining_s;
  return time;
}

std::optional<json> sketchPrediction(const std::vector<StoredEvent>& events) {
  std::optional<json> shown;
  for (const StoredEvent& e : events) {
    if (e.type == "interpret") {
      shown = e.data.at("result");
    } else if (e.type == "alternative" && shown) {
      shown = e.data.at("pose");
    } else if (shown && (e.type == "fk" || e.type == "ik" || e.type == "pose_reset")) {
      return shown;
    }
  }
  return shown;
}

}  // namespace mannequin::study
