#include "mannequin/sketch/sketch_json.h"

#include <cmath>
#include <string>

#include "mannequin/core/error.h"

namespace mannequin::sketch {

namespace {

using nlohmann::json;

constexpr int kMaxJsonDepth = 64;

double finiteNumber(const json& value, const std::string& where) {
  if (!value.is_number())
    throw InputError(where + " must be a number, not " + value.dump().substr(0, 40));
  const double v = value.get<double>();
  if (!std::isfinite(v)) throw InputError(where + " must be a finite number");
  return v;
}

std::vector<double> numberList(const json& value, const std::string& where, std::size_t length) {
  if (!value.is_array()) throw InputError(where + " must be an array of numbers");
  if (value.size() != length) {
    throw InputError(where + " has " + std::to_string(value.size()) +
                     " values but the stroke has " + std::to_string(length) + " points");
  }
  std::vector<double> out;
  out.reserve(value.size());
  for (std::size_t i = 0; i < value.size(); ++i) {
    out.push_back(finiteNumber(value[i], where + "[" + std::to_string(i) + "]"));
  }
  return out;
}

bool present(const json& object, const char* key) {
  const auto it = object.find(key);
  return it != object.end() && !it->is_null();
}

Stroke strokeFromJson(const json& j, const std::string& where) {
  if (!j.is_object()) throw InputError(where + " must be an object with \"points\"");
  Stroke stroke;
  if (!present(j, "points")) throw InputError(where + " has no \"points\"");
  const json& points = j.at("points");
  if (!points.is_array()) throw InputError(where + ".points must be an array of [x, y]");
  if (points.empty()) throw InputError(where + ".points is empty");
  stroke.points.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const std::string at = where + ".points[" + std::to_string(i) + "]";
    const json& p = points[i];
    if (!p.is_array() || p.size() != 2) throw InputError(at + " must be a pair [x, y]");
    stroke.points.emplace_back(finiteNumber(p[0], at + "[0]"), finiteNumber(p[1], at + "[1]"));
  }
  const std::size_t n = stroke.points.size();
  if (present(j, "pressure")) stroke.pressure = numberList(j["pressure"], where + ".pressure", n);
  if (present(j, "t")) stroke.time = numberList(j["t"], where + ".t", n);
  if (present(j, "visible")) {
    const json& v = j["visible"];
    if (!v.is_array()) throw InputError(where + ".visible must be an array of booleans");
    if (v.size() != n) {
      throw InputError(where + ".visible has " + std::to_string(v.size()) +
                       " values but the stroke has " + std::to_string(n) + " points");
    }
    stroke.visible.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
      if (v[i].is_boolean()) {
        stroke.visible.push_back(v[i].get<bool>());
      } else if (v[i].is_number_integer() && (v[i] == 0 || v[i] == 1)) {
        stroke.visible.push_back(v[i] == 1);
      } else {
        throw InputError(where + ".visible[" + std::to_string(i) + "] must be true or false");
      }
    }
  }
  if (present(j, "part")) {
    if (!j["part"].is_string()) throw InputError(where + ".part must be a body part name");
    const std::string name = j["part"].get<std::string>();
    if (name != "unknown") {
      stroke.part = body::bodyPartFromName(name);
      if (!stroke.part) {
        std::string names;
        for (int i = 0; i < body::kBodyPartCount; ++i) {
          names +=
              (i ? ", " : "") + std::string(body::bodyPartName(static_cast<body::BodyPart>(i)));
        }
        throw InputError(where + ".part \"" + name + "\" is not a body part (" + names +
                         ", unknown)");
      }
    }
  }
  if (present(j, "line_type")) {
    if (!j["line_type"].is_string()) throw InputError(where + ".line_type must be a name");
    const std::string name = j["line_type"].get<std::string>();
    const auto type = lineTypeFromName(name);
    if (!type) {
      throw InputError(where + ".line_type \"" + name +
                       "\" is not a line type (silhouette, contour, crease, border, head_cross, "
                       "joint, unknown)");
    }
    stroke.line_type = *type;
  }
  if (present(j, "joint")) {
    if (!j["joint"].is_number_integer()) throw InputError(where + ".joint must be a joint index");
    stroke.joint = j["joint"].get<int>();
  }
  if (present(j, "width")) stroke.width = finiteNumber(j["width"], where + ".width");
  return stroke;
}

// Deepest nesting of [ and { outside strings; rejects absurd inputs before
// the parser sees them.
int nestingDepth(std::string_view text) {
  int depth = 0, deepest = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\')
        ++i;
      else if (c == '"')
        in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
      if (deepest > kMaxJsonDepth) return deepest;
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return deepest;
}

}  // namespace

Sketch sketchFromJson(const json& j, std::string_view source) {
  const std::string where(source);
  if (!j.is_object()) {
    throw InputError(where + ": must be a JSON object {\"width\", \"height\", \"strokes\"}");
  }
  Sketch sketch;
  for (const char* key : {"width", "height"}) {
    if (!present(j, key)) throw InputError(where + ": missing \"" + key + "\" (canvas pixels)");
    const double v = finiteNumber(j[key], where + ": " + key);
    if (!(v > 0)) throw InputError(where + ": " + key + " must be positive");
    (std::string_view(key) == "width" ? sketch.width : sketch.height) = v;
  }
  if (!present(j, "strokes")) throw InputError(where + ": missing \"strokes\"");
  const json& strokes = j["strokes"];
  if (!strokes.is_array()) throw InputError(where + ": \"strokes\" must be an array");
  sketch.strokes.reserve(strokes.size());
  for (std::size_t s = 0; s < strokes.size(); ++s) {
    sketch.strokes.push_back(
        strokeFromJson(strokes[s], where + ": strokes[" + std::to_string(s) + "]"));
  }
  validateSketch(sketch, source);
  return sketch;
}

json sketchToJson(const Sketch& sketch) {
  json strokes = json::array();
  for (const Stroke& stroke : sketch.strokes) {
    json s = json::object();
    json points = json::array();
    for (const Eigen::Vector2d& p : stroke.points) points.push_back({p.x(), p.y()});
    s["points"] = std::move(points);
    if (!stroke.pressure.empty()) s["pressure"] = stroke.pressure;
    if (!stroke.time.empty()) s["t"] = stroke.time;
    if (!stroke.visible.empty() &&
        std::find(stroke.visible.begin(), stroke.visible.end(), false) != stroke.visible.end()) {
      json visible = json::array();
      for (bool v : stroke.visible) visible.push_back(v);
      s["visible"] = std::move(visible);
    }
    if (stroke.part) s["part"] = std::string(body::bodyPartName(*stroke.part));
    if (stroke.line_type != LineType::kUnknown)
      s["line_type"] = std::string(lineTypeName(stroke.line_type));
    if (stroke.joint) s["joint"] = *stroke.joint;
    if (stroke.width != kDefaultStrokeWidth) s["width"] = stroke.width;
    strokes.push_back(std::move(s));
  }
  return json{{"width", sketch.width}, {"height", sketch.height}, {"strokes", std::move(strokes)}};
}

Sketch readSketchJson(std::string_view text, std::string_view source) {
  const std::string where(source);
  if (nestingDepth(text) > kMaxJsonDepth) {
    throw InputError(where + ": JSON nested more than " + std::to_string(kMaxJsonDepth) + " deep");
  }
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw InputError(where + ": not valid JSON: " + e.what());
  }
  return sketchFromJson(j, source);
}

std::string writeSketchJson(const Sketch& sketch, int indent) {
  return sketchToJson(sketch).dump(indent) + (indent >= 0 ? "\n" : "");
}

}  // namespace mannequin::sketch
