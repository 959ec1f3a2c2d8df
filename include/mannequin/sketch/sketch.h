// The sketch module's whole API: the data model of strokes, SVG and JSON
// input and output, and the normalised raster the networks read.
// Depends on body (for BodyPart), nlohmann_json and Cairo.
//
//   stroke.h       Sketch, Stroke, LineType; bounding boxes; validateSketch
//   svg.h          readSvg / writeSvg (the SVG subset of docs/sketch-formats.md)
//   sketch_json.h  sketchFromJson / sketchToJson (architecture section 5)
//   sketch_file.h  readSketchFile / writeSketchFile, either format
//   raster.h       normalizationTransform, SimilarityTransform, Rasterizer
//   trace.h        traceImage / traceInk: a PNG or JPEG scan or photo of a pen sketch to strokes
//
// Frames: sketch pixels (SVG user units, origin top-left, y down) and raster
// pixels (the same orientation, size x size). SimilarityTransform maps the
// first to the second and back, so a prediction made on the raster maps to
// the input's own coordinates.
//
// Errors: every reader and the rasteriser throw mannequin::InputError with
// a message naming the input, line or stroke, and what is wrong.
#pragma once

#include "mannequin/sketch/raster.h"
#include "mannequin/sketch/sketch_file.h"
#include "mannequin/sketch/sketch_json.h"
#include "mannequin/sketch/stroke.h"
#include "mannequin/sketch/svg.h"
#include "mannequin/sketch/trace.h"
