// The sketch JSON of architecture section 5, what the web canvas posts and
// what the synthetic data carries, documented in docs/sketch-formats.md:
//
//   {"width": W, "height": H,
//    "strokes": [{"points": [[x, y], ...],          // pixels, origin top-left, y down
//                 "pressure": [p, ...],             // optional, one per point, 0..1
//                 "t": [seconds, ...],              // optional, one per point
//                 "visible": [true, false, ...],    // optional, one per point (or 0/1)
//                 "part": "left_forearm",           // optional, or "unknown"
//                 "line_type": "contour",           // optional, or "unknown"
//                 "joint": 18,                      // optional, SMPL joint index
//                 "width": 2}, ...]}                // optional, px (default 2)
//
// Keys not listed are ignored, so a file with more in it (the synth labels'
// "pose", a stroke's "occlusion") reads as its sketch. Every listed key is
// checked: a wrong type, a non-finite number or a length mismatch throws
// InputError naming the stroke and key.
#pragma once

#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "mannequin/sketch/stroke.h"

namespace mannequin::sketch {

Sketch sketchFromJson(const nlohmann::json& json, std::string_view source = "sketch JSON");
// Optional keys are written only when they carry information (no "pressure"
// for a stroke without pressure, no "visible" when all nodes are visible).
nlohmann::json sketchToJson(const Sketch& sketch);

// Text forms; parse errors become InputError.
Sketch readSketchJson(std::string_view text, std::string_view source = "sketch JSON");
std::string writeSketchJson(const Sketch& sketch, int indent = -1);

}  // namespace mannequin::sketch
