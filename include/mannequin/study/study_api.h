// The study endpoints of the HTTP API as plain functions of parsed JSON, so
// the server only routes to them (docs/study.md has every route, example
// and status):
//
//   GET  /api/study                       -> {"enabled": true, references, event types, ...}
//   POST /api/study/sessions              {"participant", "mode", "reference"}  -> {"id"}
//   GET  /api/study/plan?participant=P    -> the participant's tasks with reference poses
//   POST /api/study/sessions/{id}/events  {"seq", "events"}  -> {"acked": seq}
//   POST /api/study/sessions/{id}/finish  {"pose"}           -> the session's metrics
//   GET  /api/study/sessions/{id}         -> the session, "events": stored events
//
// Every reply is JSON; a refusal is {"error": "..."} with 400 (bad input),
// 404 (no such session) or 409 (finished session, conflicting batch). The
// events reply is sent only after the batch has committed (study_store.h).
#pragma once

#include <memory>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "mannequin/study/session_metrics.h"
#include "mannequin/study/study_store.h"
#include "mannequin/study/task_plan.h"

namespace mannequin::study {

struct ApiReply {
  int status = 200;
  nlohmann::json body;
};

class StudyApi {
 public:
  explicit StudyApi(std::shared_ptr<StudyStore> store, PlanOptions plan = {}, MetricOptions metrics = {});

  ApiReply status();
  ApiReply createSession(const nlohmann::json& body);
  ApiReply plan(std::string_view participant);
  ApiReply appendEvents(std::string_view session_id, const nlohmann::json& body);
  ApiReply finish(std::string_view session_id, const nlohmann::json& body);
  ApiReply session(std::string_view session_id);

  // What every study route answers when the server has no study database.
  static ApiReply disabled();

  StudyStore& store() { return *store_; }

 private:
  std::shared_ptr<StudyStore> store_;
  PlanOptions plan_;
  MetricOptions metrics_;
};

// The JSON plan GET /api/study/plan answers (docs/study.md): the tasks with
// their reference poses, and for each the participant's latest session of
// that task in `store` (if any) so a reloaded page can resume.
nlohmann::json planJson(std::string_view participant, const PlanOptions& options, const StudyStore* store = nullptr);

}  // namespace mannequin::study
