// The tasks a participant does, in order: one per mode per round, each
// against its own reference, with the order of the modes and the choice of
// references randomised per participant (as in the paper) but
// deterministic: the same participant id always gets the same plan, on any
// machine (FNV-1a of the id seeds std::mt19937_64, whose output the
// standard fixes; no std:: distributions, whose output it does not).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "mannequin/study/session.h"

namespace mannequin::study {

struct PlanOptions {
  int rounds = 1;            // tasks per mode; 2 * rounds <= number of references
  double time_limit_s = 600; // advised per task (the paper: 10 minutes)

  bool isValid(std::string* why = nullptr) const;
};

struct Task {
  int number = 1;  // 1, 2, ...
  Mode mode = Mode::kManual;
  std::string reference;
};

// Throws StudyError (bad input) for an empty participant id or invalid options.
std::vector<Task> taskPlan(std::string_view participant, const PlanOptions& options = {});

// 1..100 printable ASCII or UTF-8 characters, no control characters.
// Throws StudyError (bad input) saying what is wrong.
void checkParticipantId(std::string_view participant);

}  // namespace mannequin::study
