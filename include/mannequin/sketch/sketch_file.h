// Reading and writing a sketch file in either format (SVG or sketch JSON),
// for the command line and the server.
#pragma once

#include <filesystem>
#include <string_view>

#include "mannequin/sketch/stroke.h"

namespace mannequin::sketch {

// The format is chosen by the first non-blank character: '<' SVG, '{' JSON.
// `source` names the input in error messages.
Sketch readSketchText(std::string_view text, std::string_view source = "sketch");
// Errors (missing file, bad content) throw InputError naming the file.
Sketch readSketchFile(const std::filesystem::path& path);
// The format is chosen by the extension, .svg or .json; anything else is an
// InputError.
void writeSketchFile(const std::filesystem::path& path, const Sketch& sketch);

}  // namespace mannequin::sketch
