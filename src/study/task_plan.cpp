#include "mannequin/study/task_plan.h"

#include <random>

#include "mannequin/study/reference_poses.h"

namespace mannequin::study {

namespace {

std::uint64_t fnv1a(std::string_view text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

}  // namespace

bool PlanOptions::isValid(std::string* why) const {
  const auto fail = [&](const std::string& message) {
    if (why) *why = message;
    return false;
  };
  const int references = static_cast<int>(referencePoses().size());
  if (rounds < 1 || 2 * rounds > references) {
    return fail("rounds must be in 1.." + std::to_string(references / 2) + " (each task has its own reference, " +
                std::to_string(references) + " exist)");
  }
  if (!(time_limit_s > 0)) return fail("time_limit_s must be positive");
  return true;
}

void checkParticipantId(std::string_view participant) {
  const auto bad = [](const std::string& message) { throw StudyError(StudyError::Kind::kBadInput, message); };
  if (participant.empty()) bad("the participant id is empty; give one, e.g. \"P01\"");
  if (participant.size() > 100) bad("the participant id is longer than 100 characters");
  for (unsigned char c : participant) {
    if (c < 0x20 || c == 0x7f) bad("the participant id has a control character; use letters, digits, - or _");
  }
}

std::vector<Task> taskPlan(std::string_view participant, const PlanOptions& options) {
  checkParticipantId(participant);
  std::string why;
  if (!options.isValid(&why)) throw StudyError(StudyError::Kind::kBadInput, "study plan options: " + why);
  std::mt19937_64 rng(fnv1a(participant));
  std::vector<std::string> ids;
  for (const poses::KeyPose& k : referencePoses()) ids.push_back(k.name);
  // Fisher-Yates with the generator's raw output (its sequence is fixed by
  // the standard; the modulo bias over 8 items is negligible).
  for (std::size_t i = ids.size(); i > 1; --i) std::swap(ids[i - 1], ids[rng() % i]);
  const Mode first = (rng() & 1) ? Mode::kSketch : Mode::kManual;
  const Mode second = first == Mode::kSketch ? Mode::kManual : Mode::kSketch;
  std::vector<Task> tasks;
  for (int i = 0; i < 2 * options.rounds; ++i) {
    tasks.push_back({i + 1, i % 2 == 0 ? first : second, ids[i]});
  }
  return tasks;
}

}  // namespace mannequin::study
