// A study session: one participant posing the mannequin to match one
// reference pose in one mode, and the events recorded while they did
// (docs/study.md). The records the StudyStore keeps and the API answers.
//
// The paper's user study (section 4): in "manual" mode the participant
// starts from the T-pose and refines with FK/IK handles only; in "sketch"
// mode they sketch, take the interpretation, then refine.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "mannequin/core/error.h"

namespace mannequin::study {

enum class Mode { kManual, kSketch };

std::string_view modeName(Mode mode);  // "manual" or "sketch"
// Throws StudyError (bad input) for anything but "manual" or "sketch".
Mode modeFromName(std::string_view name);

// What went wrong with a study request, so the server can answer the
// matching status: bad input 400, no such session 404, a conflict with what
// is stored (finished session, batch resent with other events) 409.
class StudyError : public InputError {
 public:
  enum class Kind { kBadInput, kNotFound, kConflict };
  StudyError(Kind kind, const std::string& message) : InputError(message), kind_(kind) {}
  Kind kind() const { return kind_; }

 private:
  Kind kind_;
};

// One recorded action. `t` is milliseconds since the task started on the
// participant's device (the client's clock); `data` is a JSON object whose
// keys depend on `type` (events.h lists the types).
struct Event {
  double t = 0;
  std::string type;
  nlohmann::json data = nlohmann::json::object();
};

// An event as stored: the batch it came in (seq) and its place in it.
struct StoredEvent : Event {
  std::int64_t seq = 0;
  int index = 0;
};

struct NewSession {
  std::string participant;  // 1..100 printable characters
  Mode mode = Mode::kManual;
  std::string reference;    // id of a study reference pose (reference_poses.h)
  bool practice = false;    // practice sessions are kept but left out of the report
};

struct Session {
  std::int64_t id = 0;
  std::string participant;
  Mode mode = Mode::kManual;
  std::string reference;
  bool practice = false;
  nlohmann::json reference_pose;        // mannequin-pose/1 shown to the participant (world frame)
  std::string created;                  // server time, ISO 8601 UTC ("2024-05-01T10:00:00.123Z")
  std::optional<std::string> finished;  // when /finish was called
  std::optional<nlohmann::json> final_pose;  // mannequin-pose/1 sent with /finish
  std::optional<nlohmann::json> metrics;     // SessionMetrics::toJson at /finish
  std::int64_t event_count = 0;
  std::int64_t batch_count = 0;
  std::int64_t last_seq = 0;  // 0: no batch yet
  double last_t = 0;          // the largest stored event t (ms); a resumed page's clock goes on from here
};

// The session as GET /api/study/sessions/{id} answers it (docs/study.md).
nlohmann::json sessionToJson(const Session& session);

}  // namespace mannequin::study
