// Reading and writing a sketch file in either format (SVG or sketch JSON),
// for the command line and the server. PNG scans and PNG or JPEG photos are
// read too, by tracing them into strokes (trace.h, default TraceOptions).
#pragma once

#include <filesystem>
#include <string_view>

#include "mannequin/sketch/stroke.h"

namespace mannequin::sketch {

// The format is chosen by the content: the PNG signature or a JPEG's
// start-of-image marker (traced), else the first non-blank character, '<'
// SVG, '{' JSON. `source` names the input in error messages.
Sketch readSketchText(std::string_view text, std::string_view source = "sketch");
// A file named .png, .jpg or .jpeg, or starting with a PNG or JPEG
// signature, is traced (in its own pixels, upright); others go by content
// as readSketchText. Errors (missing file, bad content, a blank page)
// throw InputError naming the file.
Sketch readSketchFile(const std::filesystem::path& path);
// The format is chosen by the extension, .svg or .json; anything else is an
// InputError.
void writeSketchFile(const std::filesystem::path& path, const Sketch& sketch);

}  // namespace mannequin::sketch
