// The API's endpoints that need the interpreter, as plain functions of the
// request body, apart from the HTTP transport (server.cpp), so each reads as
// parse (requests.h), call the library, format. Internal to the server module.
#pragma once

#include <memory>
#include <semaphore>
#include <string_view>

#include <nlohmann/json.hpp>

#include "mannequin/interpret/interpreter.h"
#include "mannequin/server/server.h"
#include "requests.h"

namespace mannequin::server {

// The one interpreter every request shares, with at most `concurrency`
// CPU-heavy jobs (interpretations, and traces of scans) running at once;
// the rest wait their turn.
class SharedInterpreter {
 public:
  SharedInterpreter(std::shared_ptr<interpret::Interpreter> interpreter, int concurrency);
  interpret::InterpretResult interpret(const sketch::Sketch& sketch, const interpret::InterpretOptions& options);
  const nlohmann::json& metadata() const;

  // Runs `work` in one of the slots and answers what it answers.
  template <typename Work>
  auto inSlot(Work&& work) {
    slots_.acquire();
    struct Release {
      std::counting_semaphore<>& slots;
      ~Release() { slots.release(); }
    } release{slots_};
    return work();
  }

 private:
  std::shared_ptr<interpret::Interpreter> interpreter_;
  std::counting_semaphore<> slots_;
};

// POST /api/interpret: the pose JSON of interpret::resultToJson.
Reply interpretReply(std::string_view body, const InterpretQuery& query, const ServerLimits& limits,
                     SharedInterpreter& interpreter);

// GET /api/health.
nlohmann::json healthJson(const ServerOptions& options, const nlohmann::json& model_metadata);

}  // namespace mannequin::server
