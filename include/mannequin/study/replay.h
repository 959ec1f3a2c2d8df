// Replays a session's interpretations: every interpret event carries the
// sketch the client sent to /api/interpret (data.sketch), the query it used
// (data.query: {"fit": bool, "alternatives": n}, optional) and the answer it
// received (data.result), and optionally the model that answered
// (data.model, the "model" of /api/health). The sketch is interpreted again
// and the 24 joint positions of the new answer are compared with the
// recorded ones; only the same model can be expected to reproduce them.
//
// The study module does not link the interpreter (libtorch); the caller
// passes the function that interprets, e.g. Interpreter + resultToJson.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mannequin/study/study_store.h"

namespace mannequin::study {

// Sketch JSON and query object in, the pose JSON /api/interpret would answer out.
using InterpretFunction = std::function<nlohmann::json(const nlohmann::json& sketch, const nlohmann::json& query)>;

struct ReplayStep {
  std::int64_t seq = 0;
  int index = 0;
  double t = 0;                  // ms, as recorded
  double max_joint_error = 0;    // metres: largest distance of a joint between recorded and replayed
  bool reproduced = false;       // max_joint_error <= tolerance
  std::string error;             // non-empty if the sketch could not be interpreted again
  std::string recorded_model;    // data.model, if the client recorded it
};

struct ReplayResult {
  std::int64_t session = 0;
  double tolerance = 0;
  std::vector<ReplayStep> steps;  // one per interpret event, in order
  int reproducedCount() const;
  bool allReproduced() const;     // every step (true when there are none)
};

// Throws StudyError kNotFound for an unknown session.
ReplayResult replaySession(const StudyStore& store, std::int64_t session, const InterpretFunction& interpret,
                           double tolerance = 1e-3);

// Largest distance between the same joint's "position" in two pose JSONs,
// metres; throws InputError if either lacks a joint.
double maxJointDistance(const nlohmann::json& a, const nlohmann::json& b);

}  // namespace mannequin::study
