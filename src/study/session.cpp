#include "mannequin/study/session.h"

namespace mannequin::study {

std::string_view modeName(Mode mode) { return mode == Mode::kSketch ? "sketch" : "manual"; }

Mode modeFromName(std::string_view name) {
  if (name == "manual") return Mode::kManual;
  if (name == "sketch") return Mode::kSketch;
  throw StudyError(StudyError::Kind::kBadInput,
                   "mode \"" + std::string(name) +
                       "\" is not a study mode; use \"manual\" (T-pose, then FK/IK) or \"sketch\" (sketch, then refine)");
}

nlohmann::json sessionToJson(const Session& s) {
  using nlohmann::json;
  return {{"id", s.id},
          {"participant", s.participant},
          {"mode", modeName(s.mode)},
          {"reference", s.reference},
          {"practice", s.practice},
          {"created", s.created},
          {"finished", s.finished ? json(*s.finished) : json(nullptr)},
          {"events", s.event_count},
          {"batches", s.batch_count},
          {"last_seq", s.last_seq},
          {"last_t", s.last_t},
          {"reference_pose", s.reference_pose},
          {"pose", s.final_pose ? *s.final_pose : json(nullptr)},
          {"metrics", s.metrics ? *s.metrics : json(nullptr)}};
}

}  // namespace mannequin::study
