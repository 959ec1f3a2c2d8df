#include "mannequin/study/study_api.h"

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "mannequin/export/pose_json.h"
#include "mannequin/study/reference_poses.h"

namespace mannequin::study {

namespace {

using nlohmann::json;
using Kind = StudyError::Kind;

int statusOf(Kind kind) {
  switch (kind) {
    case Kind::kNotFound:
      return 404;
    case Kind::kConflict:
      return 409;
    case Kind::kBadInput:
      break;
  }
  return 400;
}

ApiReply error(int status, const std::string& message) { return {status, json{{"error", message}}}; }

// Runs an endpoint; study and input errors become their 4xx reply. Anything
// else (a database failure) is the server's and goes up to become a 500.
template <class Endpoint>
ApiReply answer(Endpoint&& endpoint) {
  try {
    return endpoint();
  } catch (const StudyError& e) {
    return error(statusOf(e.kind()), e.what());
  } catch (const InputError& e) {
    return error(400, e.what());
  }
}

std::int64_t sessionId(std::string_view text) {
  const bool digits = !text.empty() && text.size() <= 18 &&
                      std::all_of(text.begin(), text.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)); });
  if (!digits) {
    throw StudyError(Kind::kNotFound, "no study session \"" + std::string(text) + "\" (session ids are numbers)");
  }
  return std::stoll(std::string(text));
}

std::string requireString(const json& body, const char* key, const char* hint) {
  const auto it = body.find(key);
  if (it == body.end() || !it->is_string()) {
    throw StudyError(Kind::kBadInput, std::string("\"") + key + "\" must be a string: " + hint);
  }
  return it->get<std::string>();
}

}  // namespace

StudyApi::StudyApi(std::shared_ptr<StudyStore> store, PlanOptions plan, MetricOptions metrics)
    : store_(std::move(store)), plan_(plan), metrics_(metrics) {
  MANNEQUIN_CHECK(store_ != nullptr);
  std::string why;
  if (!plan_.isValid(&why)) throw InputError("study plan options: " + why);
  if (!metrics_.isValid(&why)) throw InputError("study metric options: " + why);
}

ApiReply StudyApi::disabled() {
  return error(404,
               "study mode is off: this server has no study database; start it with "
               "`mannequin serve --study-db FILE` (e.g. --study-db study.db) to record study sessions");
}

ApiReply StudyApi::status() {
  return answer([&] {
    json references = json::array();
    for (const poses::KeyPose& k : referencePoses()) {
      references.push_back({{"id", k.name}, {"description", k.description}});
    }
    return ApiReply{200, json{{"enabled", true},
                              {"database", std::filesystem::path(store_->path()).filename().string()},
                              {"modes", {"manual", "sketch"}},
                              {"rounds", plan_.rounds},
                              {"time_limit_s", plan_.time_limit_s},
                              {"references", references},
                              {"event_types", eventTypes()}}};
  });
}

ApiReply StudyApi::createSession(const json& body) {
  return answer([&] {
    if (!body.is_object()) {
      throw StudyError(Kind::kBadInput, "the body must be an object {\"participant\", \"mode\", \"reference\"}");
    }
    NewSession s;
    s.participant = requireString(body, "participant", "the participant's id, e.g. \"P01\"");
    checkParticipantId(s.participant);
    s.mode = modeFromName(requireString(body, "mode", "\"manual\" or \"sketch\""));
    s.reference = requireString(body, "reference", "the id of a reference pose from GET /api/study/plan");
    const poses::KeyPose& reference = referencePose(s.reference);
    if (body.contains("practice")) {
      if (!body["practice"].is_boolean()) throw StudyError(Kind::kBadInput, "\"practice\" must be true or false");
      s.practice = body["practice"].get<bool>();
    }
    const std::int64_t id = store_->createSession(s, referencePoseJson(reference));
    return ApiReply{200, json{{"id", id},
                              {"participant", s.participant},
                              {"mode", modeName(s.mode)},
                              {"reference", s.reference},
                              {"practice", s.practice}}};
  });
}

ApiReply StudyApi::plan(std::string_view participant) {
  return answer([&] {
    if (participant.empty()) {
      throw StudyError(Kind::kBadInput, "say whose plan: GET /api/study/plan?participant=P01");
    }
    return ApiReply{200, planJson(participant, plan_, store_.get())};
  });
}

ApiReply StudyApi::appendEvents(std::string_view session_id, const json& body) {
  return answer([&] {
    const std::int64_t id = sessionId(session_id);
    if (!store_->session(id)) throw StudyError(Kind::kNotFound, "no study session " + std::to_string(id));
    const EventBatch batch = eventBatchFromJson(body);
    const bool stored = store_->appendBatch(id, batch);
    return ApiReply{200, json{{"acked", batch.seq}, {"duplicate", !stored}}};
  });
}

ApiReply StudyApi::finish(std::string_view session_id, const json& body) {
  return answer([&] {
    const std::int64_t id = sessionId(session_id);
    if (!store_->session(id)) throw StudyError(Kind::kNotFound, "no study session " + std::to_string(id));
    if (!body.is_object() || !body.contains("pose")) {
      throw StudyError(Kind::kBadInput, "the body must be {\"pose\": pose JSON (mannequin-pose/1)}: the final pose");
    }
    const json& pose = body["pose"];
    try {
      exporter::checkPoseIsUsable(exporter::poseFromJson(pose).pose);
    } catch (const InputError& e) {
      throw StudyError(Kind::kBadInput, std::string("\"pose\" is not a usable pose JSON: ") + e.what());
    }
    json metrics = store_->finishSession(id, pose, [&](const Session& s, const std::vector<StoredEvent>& events) {
      return sessionMetrics(s, events, pose, metrics_).toJson();
    });
    metrics["session"] = id;
    return ApiReply{200, metrics};
  });
}

ApiReply StudyApi::session(std::string_view session_id) {
  return answer([&] {
    const std::int64_t id = sessionId(session_id);
    const std::optional<Session> s = store_->session(id);
    if (!s) throw StudyError(Kind::kNotFound, "no study session " + std::to_string(id));
    return ApiReply{200, sessionToJson(*s)};
  });
}

json planJson(std::string_view participant, const PlanOptions& options, const StudyStore* store) {
  const std::vector<Task> tasks = taskPlan(participant, options);
  std::vector<Session> mine;
  if (store) {
    for (Session& s : store->sessions()) {
      if (s.participant == participant && !s.practice) mine.push_back(std::move(s));
    }
  }
  const body::BodyShape shape;
  json list = json::array();
  for (const Task& task : tasks) {
    const poses::KeyPose& reference = referencePose(task.reference);
    json latest = nullptr;
    for (const Session& s : mine) {
      if (s.mode == task.mode && s.reference == task.reference) {
        latest = {{"id", s.id}, {"finished", s.finished.has_value()}};
      }
    }
    list.push_back({{"task", task.number},
                    {"mode", modeName(task.mode)},
                    {"reference", task.reference},
                    {"description", reference.description},
                    {"pose", referencePoseJson(reference, shape)},
                    {"session", latest}});
  }
  json references = json::array();
  for (const poses::KeyPose& k : referencePoses()) references.push_back(k.name);
  return {{"participant", std::string(participant)},
          {"time_limit_s", options.time_limit_s},
          {"shape", exporter::shapeToJson(shape)},
          {"tasks", list},
          {"references", references}};
}

}  // namespace mannequin::study
