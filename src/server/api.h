// The API's endpoints as plain functions of the request body, apart from
// the HTTP transport (server.cpp), so each reads as parse, call the
// library, format. Internal to the server module.
#pragma once

#include <memory>
#include <semaphore>
#include <stdexcept>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "mannequin/interpret/interpreter.h"
#include "mannequin/server/server.h"
#include "mannequin/sketch/stroke.h"

namespace mannequin::server {

// A request the API refuses: the HTTP status and a message saying what is
// wrong and what to do. Answered as {"error": message}.
class HttpError : public std::runtime_error {
 public:
  HttpError(int status, const std::string& message) : std::runtime_error(message), status_(status) {}
  int status() const { return status_; }

 private:
  int status_;
};

// What an endpoint answers, before it becomes an HTTP response.
struct Reply {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
  std::string filename;  // non-empty: sent as an attachment with this name
};

Reply jsonReply(const nlohmann::json& json, int status = 200);
Reply errorReply(int status, const std::string& message);

// "application/json", optionally with parameters ("; charset=utf-8").
bool isJsonContentType(std::string_view content_type);

// Parses a request body; HttpError 400 if it is not JSON (or nested absurdly deep).
nlohmann::json parseJsonBody(std::string_view body, std::string_view what);

// The one interpreter every request shares, with at most `concurrency`
// interpretations running at once (the rest wait).
class SharedInterpreter {
 public:
  SharedInterpreter(std::shared_ptr<interpret::Interpreter> interpreter, int concurrency);
  interpret::InterpretResult interpret(const sketch::Sketch& sketch, const interpret::InterpretOptions& options);
  const nlohmann::json& metadata() const;

 private:
  std::shared_ptr<interpret::Interpreter> interpreter_;
  std::counting_semaphore<> slots_;
};

// The query parameters /api/interpret understands; HttpError 400 for a bad value.
struct InterpretQuery {
  std::string fit;           // "", "true", "false", "1", "0"
  std::string alternatives;  // "", or 0 .. 8
};
interpret::InterpretOptions interpretOptions(const InterpretQuery& query);

// A sketch from a request body: checks the limits on the JSON (413) before
// building it, then the sketch format (400) and that it has strokes (400).
sketch::Sketch sketchFromRequestBody(std::string_view body, const ServerLimits& limits);

// POST /api/interpret: the pose JSON of interpret::resultToJson.
Reply interpretReply(std::string_view body, const InterpretQuery& query, const ServerLimits& limits,
                     SharedInterpreter& interpreter);

// POST /api/export?format=glb|bvh|json: a mannequin-pose/1 document in, the file out.
Reply exportReply(std::string_view format, std::string_view body);

// GET /api/health.
nlohmann::json healthJson(const ServerOptions& options, const nlohmann::json& model_metadata);

}  // namespace mannequin::server
