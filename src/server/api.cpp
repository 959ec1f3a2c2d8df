#include "api.h"

#include <filesystem>

#include "mannequin/core/error.h"

namespace mannequin::server {

using nlohmann::json;

SharedInterpreter::SharedInterpreter(std::shared_ptr<interpret::Interpreter> interpreter, int concurrency)
    : interpreter_(std::move(interpreter)), slots_(concurrency) {
  MANNEQUIN_CHECK(interpreter_ != nullptr && concurrency >= 1);
}

interpret::InterpretResult SharedInterpreter::interpret(const sketch::Sketch& sketch,
                                                        const interpret::InterpretOptions& options) {
  return inSlot([&] { return interpreter_->interpret(sketch, options); });
}

const json& SharedInterpreter::metadata() const { return interpreter_->metadata(); }

Reply interpretReply(std::string_view body, const InterpretQuery& query, const ServerLimits& limits,
                     SharedInterpreter& interpreter) {
  const interpret::InterpretOptions options = interpretOptions(query);
  const sketch::Sketch sketch = sketchFromRequestBody(body, limits);
  try {
    return jsonReply(interpret::resultToJson(interpreter.interpret(sketch, options)));
  } catch (const InputError& e) {
    throw HttpError(400, std::string("cannot interpret the sketch: ") + e.what());
  }
}

json healthJson(const ServerOptions& options, const json& model_metadata) {
  const std::string name = model_metadata.value("name", std::string("unnamed"));
  json model_info = {{"name", name}, {"file", std::filesystem::path(options.model_path).filename().string()}};
  for (const auto& [key, shown_as] : {std::pair{"version", "version"}, std::pair{"steps", "training_steps"},
                                       std::pair{"seconds", "training_seconds"}, std::pair{"format", "format"}}) {
    if (model_metadata.contains(key)) model_info[shown_as] = model_metadata[key];
  }
  // A model that kept another's network (0 steps from init_from) says whose.
  if (model_metadata.contains("init_from")) model_info["network_from"] = model_metadata["init_from"];
  return {{"status", "ok"},
          {"model", name},
          {"model_info", model_info},
          {"version", MANNEQUIN_VERSION},
          {"worker_threads", options.worker_threads},
          {"max_concurrent_interpretations", options.max_concurrent_interpretations},
          {"limits",
           {{"max_body_bytes", options.limits.max_body_bytes},
            {"max_strokes", options.limits.max_strokes},
            {"max_points", options.limits.max_points}}}};
}

}  // namespace mannequin::server
