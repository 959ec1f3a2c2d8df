#include "mannequin/sketch/sketch_file.h"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <span>
#include <string>

#include "mannequin/core/error.h"
#include "mannequin/sketch/sketch_json.h"
#include "mannequin/sketch/svg.h"
#include "mannequin/sketch/trace.h"

namespace mannequin::sketch {

namespace {

constexpr std::size_t kMaxFileBytes = 64u << 20;  // as SvgReadOptions::max_bytes

std::string lowerExtension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

}  // namespace

Sketch readSketchText(std::string_view text, std::string_view source) {
  const std::span<const std::byte> bytes(reinterpret_cast<const std::byte*>(text.data()),
                                         text.size());
  if (looksLikePng(bytes) || looksLikeJpeg(bytes)) return traceImage(bytes, TraceOptions{}, source);
  std::size_t i = text.starts_with("\xEF\xBB\xBF") ? 3 : 0;
  while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
  if (i < text.size() && text[i] == '<') {
    try {
      return readSvg(text);
    } catch (const InputError& e) {
      throw InputError(std::string(source) + ": " + e.what());
    }
  }
  if (i < text.size() && text[i] == '{') return readSketchJson(text, source);
  throw InputError(std::string(source) +
                   ": not a sketch: expected SVG (starting with '<'), sketch JSON (starting "
                   "with '{'), a PNG or a JPEG image");
}

Sketch readSketchFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open the file");
  // A PNG or JPEG (by name or by content) is a scan or photo to trace; it
  // may be larger than a text format.
  char head[8] = {};
  in.read(head, sizeof head);
  const std::span<const std::byte> head_bytes(reinterpret_cast<const std::byte*>(head),
                                              std::size_t(in.gcount()));
  const std::string ext = lowerExtension(path);
  if (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || looksLikePng(head_bytes) ||
      looksLikeJpeg(head_bytes)) {
    return traceImageFile(path);
  }
  in.clear();
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0) throw InputError(path.string() + ": cannot read the file");
  if (static_cast<std::size_t>(size) > kMaxFileBytes) {
    throw InputError(path.string() + ": the file is larger than " + std::to_string(kMaxFileBytes) +
                     " bytes");
  }
  in.seekg(0);
  std::string text(static_cast<std::size_t>(size), '\0');
  in.read(text.data(), size);
  return readSketchText(text, path.string());
}

void writeSketchFile(const std::filesystem::path& path, const Sketch& sketch) {
  const std::string ext = lowerExtension(path);
  std::string text;
  if (ext == ".svg") {
    text = writeSvg(sketch);
  } else if (ext == ".json") {
    validateSketch(sketch, path.string());
    text = writeSketchJson(sketch);
  } else {
    throw InputError(path.string() + ": unknown sketch format \"" + ext + "\" (use .svg or .json)");
  }
  std::ofstream file(path, std::ios::binary);
  if (!file) throw InputError(path.string() + ": cannot write the file");
  file << text;
  if (!file.flush()) throw InputError(path.string() + ": cannot write the file");
}

}  // namespace mannequin::sketch
