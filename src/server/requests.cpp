#include "requests.h"

#include <cctype>

#include "mannequin/core/error.h"
#include "mannequin/export/bvh.h"
#include "mannequin/export/glb.h"
#include "mannequin/export/pose_json.h"
#include "mannequin/sketch/sketch_file.h"
#include "mannequin/sketch/sketch_json.h"

namespace mannequin::server {

namespace {

using nlohmann::json;

// Deeper nesting than any sketch or pose needs; stops a body of 8 MB of
// '[' before the parser builds it.
constexpr int kMaxJsonDepth = 64;

class TooDeep : public std::exception {};

std::string lowercase(std::string_view text) {
  std::string out(text);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::string trim(std::string_view text) {
  const auto first = text.find_first_not_of(" \t");
  if (first == std::string_view::npos) return {};
  const auto last = text.find_last_not_of(" \t");
  return std::string(text.substr(first, last - first + 1));
}

// The counts a limit applies to, read from the JSON before the sketch is built.
void checkSketchLimits(const json& j, const ServerLimits& limits) {
  if (!j.is_object()) return;  // sketchFromJson says what is wrong
  const auto strokes = j.find("strokes");
  if (strokes == j.end() || !strokes->is_array()) return;
  if (strokes->size() > static_cast<std::size_t>(limits.max_strokes)) {
    throw HttpError(413, "the sketch has " + std::to_string(strokes->size()) + " strokes; at most " +
                             std::to_string(limits.max_strokes) + " strokes are accepted (merge or drop some)");
  }
  std::size_t points = 0;
  for (const json& stroke : *strokes) {
    if (!stroke.is_object()) continue;
    const auto p = stroke.find("points");
    if (p != stroke.end() && p->is_array()) points += p->size();
  }
  if (points > static_cast<std::size_t>(limits.max_points)) {
    throw HttpError(413, "the sketch has " + std::to_string(points) + " points in all; at most " +
                             std::to_string(limits.max_points) +
                             " are accepted (simplify the strokes, e.g. keep a point every few pixels)");
  }
}

bool parseBool(const std::string& value, const char* name) {
  const std::string v = lowercase(value);
  if (v == "true" || v == "1") return true;
  if (v == "false" || v == "0") return false;
  throw HttpError(400, std::string("query parameter ") + name + "=" + value + " must be true or false");
}

}  // namespace

Reply jsonReply(const json& body, int status) {
  Reply r;
  r.status = status;
  r.body = body.dump();
  return r;
}

Reply errorReply(int status, const std::string& message) { return jsonReply(json{{"error", message}}, status); }

bool isJsonContentType(std::string_view content_type) {
  const std::string media = lowercase(trim(content_type.substr(0, content_type.find(';'))));
  return media == "application/json";
}

json parseJsonBody(std::string_view body, std::string_view what) {
  const std::string name(what);
  if (trim(body).empty()) throw HttpError(400, "the request body is empty; send " + name + " as JSON");
  try {
    return json::parse(body, [](int depth, json::parse_event_t, json&) {
      if (depth > kMaxJsonDepth) throw TooDeep();
      return true;
    });
  } catch (const TooDeep&) {
    throw HttpError(400, "the " + name + " is nested more than " + std::to_string(kMaxJsonDepth) + " levels deep");
  } catch (const json::exception& e) {
    throw HttpError(400, "the body is not valid JSON (" + std::string(e.what()) + "); send " + name + " as JSON");
  }
}

interpret::InterpretOptions interpretOptions(const InterpretQuery& query) {
  interpret::InterpretOptions options;
  if (!query.fit.empty()) options.fit = parseBool(query.fit, "fit");
  if (!query.alternatives.empty()) {
    constexpr int kMaxAlternatives = 8;
    int n = -1;
    try {
      std::size_t used = 0;
      n = std::stoi(query.alternatives, &used);
      if (used != query.alternatives.size()) n = -1;
    } catch (const std::exception&) {
      n = -1;
    }
    if (n < 0 || n > kMaxAlternatives) {
      throw HttpError(400, "query parameter alternatives=" + query.alternatives + " must be a whole number from 0 to " +
                               std::to_string(kMaxAlternatives));
    }
    options.max_alternatives = n;
  }
  return options;
}

sketch::Sketch sketchFromRequestBody(std::string_view body, const ServerLimits& limits) {
  const json j = parseJsonBody(body, "a sketch {\"width\": W, \"height\": H, \"strokes\": [...]}");
  checkSketchLimits(j, limits);
  sketch::Sketch sketch;
  try {
    sketch = sketch::sketchFromJson(j, "sketch");
  } catch (const InputError& e) {
    throw HttpError(400, e.what());
  }
  if (sketch.strokes.empty()) {
    throw HttpError(400, "the sketch has no strokes; draw a figure first (\"strokes\": [{\"points\": [[x, y], ...]}])");
  }
  return sketch;
}

Reply traceReply(std::string_view body, const ServerLimits& limits) {
  if (body.empty()) {
    throw HttpError(
        400, "the body is empty; send the drawing file itself (PNG, JPEG, SVG or sketch JSON)");
  }
  sketch::Sketch sketch;
  try {
    sketch = sketch::readSketchText(body, "the drawing");
  } catch (const InputError& e) {
    throw HttpError(400, e.what());
  }
  if (sketch.strokes.empty()) {
    throw HttpError(
        400, "the drawing has no strokes; open a drawing of a figure, or draw one on the page");
  }
  // The same limits as /api/interpret, which the page sends the strokes to next.
  const json strokes = sketch::sketchToJson(sketch);
  checkSketchLimits(strokes, limits);
  return jsonReply(strokes);
}

Reply exportReply(std::string_view format, std::string_view body) {
  if (format.empty()) {
    throw HttpError(400, "say which file to make: /api/export?format=glb, format=bvh or format=json");
  }
  if (format != "glb" && format != "bvh" && format != "json") {
    throw HttpError(400, "unknown export format \"" + std::string(format) + "\"; use glb, bvh or json");
  }
  const json j = parseJsonBody(body, "a pose (mannequin-pose/1, as /api/interpret answers)");
  exporter::PoseDocument document;
  Reply reply;
  try {
    document = exporter::poseFromJson(j);
    exporter::checkPoseIsUsable(document.pose);
    if (format == "glb") {
      reply.body = exporter::glbBytes(document.pose, document.shape);
      reply.content_type = "model/gltf-binary";
    } else if (format == "bvh") {
      reply.body = exporter::bvhText(document.pose, document.shape);
      reply.content_type = "application/x-bvh";  // no registered type; text inside
    } else {
      reply.body = exporter::poseToJson(document).dump(1) + "\n";
      reply.content_type = "application/json";
    }
  } catch (const InputError& e) {
    throw HttpError(400, std::string("cannot export this pose: ") + e.what());
  }
  reply.filename = "mannequin." + std::string(format);
  return reply;
}

}  // namespace mannequin::server
