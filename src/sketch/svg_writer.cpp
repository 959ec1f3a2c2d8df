#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>

#include "mannequin/core/error.h"
#include "mannequin/sketch/svg.h"

namespace mannequin::sketch {

bool SvgWriteOptions::IsValid(std::string* why) const {
  if (decimals < 0 || decimals > 12) {
    if (why) *why = "decimals must be in 0..12";
    return false;
  }
  for (char c : stroke_colour) {
    if (c == '"' || c == '<' || c == '>' || c == '&') {
      if (why) *why = "stroke_colour must be a plain CSS colour";
      return false;
    }
  }
  return true;
}

namespace {

// A fixed-point number with trailing zeros dropped ("12.5", "-3", "0.125").
void appendNumber(std::string& out, double value, int decimals) {
  char buffer[64];
  const auto [end, ec] =
      std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::fixed, decimals);
  MANNEQUIN_CHECK(ec == std::errc());
  std::string_view text(buffer, end - buffer);
  if (text.find('.') != std::string_view::npos) {
    while (text.ends_with('0')) text.remove_suffix(1);
    if (text.ends_with('.')) text.remove_suffix(1);
  }
  if (text == "-0") text = "0";
  out += text;
}

void appendList(std::string& out, const char* name, const std::vector<double>& values,
                int decimals) {
  out += ' ';
  out += name;
  out += "=\"";
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i) out += ' ';
    appendNumber(out, values[i], decimals);
  }
  out += '"';
}

}  // namespace

std::string writeSvg(const Sketch& sketch, const SvgWriteOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError("SVG write options: " + why);
  validateSketch(sketch, "sketch to write");
  std::string out;
  std::size_t nodes = 0;
  for (const Stroke& s : sketch.strokes) nodes += s.points.size();
  out.reserve(256 + sketch.strokes.size() * 160 + nodes * 24);

  out += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"";
  appendNumber(out, sketch.width, 6);
  out += "\" height=\"";
  appendNumber(out, sketch.height, 6);
  out += "\" viewBox=\"0 0 ";
  appendNumber(out, sketch.width, 6);
  out += ' ';
  appendNumber(out, sketch.height, 6);
  out += "\" stroke-linecap=\"round\" stroke-linejoin=\"round\">\n";
  for (const Stroke& stroke : sketch.strokes) {
    out += "  <path d=\"";
    for (int i = 0; i < stroke.size(); ++i) {
      out += i == 0 ? "M" : i == 1 ? " L " : " ";
      appendNumber(out, stroke.points[i].x(), options.decimals);
      out += ' ';
      appendNumber(out, stroke.points[i].y(), options.decimals);
    }
    if (stroke.size() == 1) out += " Z";  // a dot: a subpath needs a drawing command
    out += "\" fill=\"none\" stroke=\"" + options.stroke_colour + "\" stroke-width=\"";
    appendNumber(out, stroke.width, 4);
    out += '"';
    if (options.write_labels) {
      if (stroke.part) {
        out += " data-part=\"";
        out += body::bodyPartName(*stroke.part);
        out += '"';
      }
      if (stroke.line_type != LineType::kUnknown) {
        out += " data-line-type=\"";
        out += lineTypeName(stroke.line_type);
        out += '"';
      }
      if (stroke.joint) out += " data-joint=\"" + std::to_string(*stroke.joint) + "\"";
      if (!stroke.visible.empty() &&
          std::find(stroke.visible.begin(), stroke.visible.end(), false) != stroke.visible.end()) {
        out += " data-visible=\"";
        for (int i = 0; i < stroke.size(); ++i) {
          if (i) out += ' ';
          out += stroke.visible[i] ? '1' : '0';
        }
        out += '"';
      }
    }
    if (options.write_pressure_and_time) {
      if (!stroke.pressure.empty()) appendList(out, "data-pressure", stroke.pressure, 4);
      if (!stroke.time.empty()) appendList(out, "data-t", stroke.time, 4);
    }
    out += "/>\n";
  }
  out += "</svg>\n";
  return out;
}

void writeSvgFile(const std::filesystem::path& path, const Sketch& sketch,
                  const SvgWriteOptions& options) {
  const std::string text = writeSvg(sketch, options);
  std::ofstream file(path, std::ios::binary);
  if (!file) throw InputError(path.string() + ": cannot write the file");
  file << text;
  if (!file.flush()) throw InputError(path.string() + ": cannot write the file");
}

}  // namespace mannequin::sketch
