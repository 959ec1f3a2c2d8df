// The study's event log: which event types exist, what their data holds,
// how a batch is read from the API's JSON, and the two things computed from
// a session's events: the time spent sketching and refining in 3D, and the
// sketch prediction (docs/study.md has the tables).
//
// Types and their activity (what their time counts as):
//
//   sketching: stroke, stroke_erase, sketch_clear, interpret, alternative
//   refining:  fk, ik, pose_reset
//   either:    undo, redo (data.of = "sketch" or "pose"; without it: neutral)
//   neutral:   task_start, view, task_done
//
// Time: the span from t = 0 (the task's start) to the first task_done (or
// the last event) is cut at every event; the piece leading up to an event
// counts for that event's activity, and a neutral event's piece for the
// activity of the last non-neutral event before it (at the start: sketching
// in sketch mode, refining in manual mode). So the time spent drawing a
// stroke counts as sketching, the time spent dragging a handle as refining,
// and turning the view counts for whatever the participant was doing.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mannequin/study/session.h"

namespace mannequin::study {

enum class Activity { kSketching, kRefining, kNeutral };

// Every accepted event type, in the order of the table above.
const std::vector<std::string>& eventTypes();
Activity eventActivity(const Event& event);

// What POST /api/study/sessions/{id}/events carries:
//   {"seq": n, "events": [{"t": ms, "type": "stroke", "data": {...}}, ...]}
struct EventBatch {
  std::int64_t seq = 0;  // 1, 2, 3, ... per session
  std::vector<Event> events;
};

// Most events a batch may hold.
inline constexpr int kMaxEventsPerBatch = 5000;

// Checks everything: seq a whole number >= 1, t a finite number >= 0, a
// known type, data an object (absent: {}) with the keys its type needs
// (interpret: "sketch" a sketch JSON and "result" a pose JSON; alternative:
// "pose"; fk, ik: "joint" a joint name; undo, redo: "of" if present is
// "sketch" or "pose"; any "pose" key a pose JSON). Throws StudyError (bad
// input) naming the event and key.
EventBatch eventBatchFromJson(const nlohmann::json& json);
Event eventFromJson(const nlohmann::json& json, const std::string& where);
nlohmann::json eventToJson(const Event& event);

// Seconds, from the events' t (milliseconds) as described above.
struct TimeSpent {
  double sketching_s = 0;
  double refining_s = 0;
  double total_s = 0;  // sketching_s + refining_s: t = 0 to task_done
  nlohmann::json toJson() const;
};
TimeSpent timeSpent(const std::vector<StoredEvent>& events, Mode mode);

// The sketch prediction: the pose JSON on screen when 3D refinement began,
// i.e. the result of the last interpret (or the pose of a later alternative
// event) before the first fk, ik or pose_reset that follows an
// interpretation; without such a refinement, the last interpretation of the
// session. Empty when the session has no interpretation.
std::optional<nlohmann::json> sketchPrediction(const std::vector<StoredEvent>& events);

}  // namespace mannequin::study
