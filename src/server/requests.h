// Reading and checking the HTTP request bodies and query parameters of the
// API, apart from the interpreter (api.h) and the transport (server.cpp), so
// every byte a client can send reaches code that can be fuzzed without
// libtorch (tests/fuzz). Internal to the server module.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "mannequin/interpret/interpreter.h"  // InterpretOptions only (no libtorch)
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

// The query parameters /api/interpret understands; HttpError 400 for a bad value.
struct InterpretQuery {
  std::string fit;           // "", "true", "false", "1", "0"
  std::string alternatives;  // "", or 0 .. 8
};
interpret::InterpretOptions interpretOptions(const InterpretQuery& query);

// A sketch from a request body: checks the limits on the JSON (413) before
// building it, then the sketch format (400) and that it has strokes (400).
sketch::Sketch sketchFromRequestBody(std::string_view body, const ServerLimits& limits);

// POST /api/trace: a drawing file as it is (a PNG scan, a PNG or JPEG
// photo, SVG or sketch JSON; the format is chosen by the content) -> the
// sketch JSON of its strokes, in the file's own pixels (y down, a photo
// turned upright by its EXIF orientation). Images are traced (sketch/trace.h).
// HttpError 400 for an unreadable file or a blank page, 413 for more strokes
// or points than /api/interpret accepts.
Reply traceReply(std::string_view body, const ServerLimits& limits);

// POST /api/export?format=glb|bvh|json: a mannequin-pose/1 document in, the file out.
Reply exportReply(std::string_view format, std::string_view body);

}  // namespace mannequin::server
