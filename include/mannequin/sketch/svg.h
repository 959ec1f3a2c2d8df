// Sketches as SVG: what drawing apps export and what a person can open.
//
// Reading takes the subset of SVG 1.1 that drawings use (docs/sketch-formats.md):
// <path> (M L H V C S Q T A Z, absolute and relative), <polyline>, <polygon>,
// <line>, <circle>, <ellipse>, <rect> (rounded too), nested <g> and <svg>,
// and transform attributes composed down the tree. Curves and arcs are
// flattened to polylines within SvgReadOptions::flatten_tolerance pixels of
// the true curve, measured on the canvas. Each subpath becomes one stroke;
// closed shapes repeat their first node at the end.
//
// Only stroked geometry is part of a sketch. SVG's initial stroke is none,
// so a shape counts only if its own or an inherited `stroke` (presentation
// attribute, style="stroke:..", or a simple <style> rule) is set and is not
// "none": the filled white background rectangle drawing apps export is not a
// stroke. stroke-width (initial 1) is scaled by the transform.
//
// The canvas is the root's width x height (units px, none, or absolute units
// converted at 96 dpi), with the root viewBox mapped onto it
// (preserveAspectRatio honoured); with only a viewBox, the viewBox size; with
// neither, the strokes' bounding box (coordinates are kept as they are).
//
// Our own attributes carry the labels. On a shape or inherited from a <g>:
//   data-part="left_forearm" | "unknown"   data-line-type="contour" | ...
//   data-joint="18"
// On a shape only, one entry per node over its subpaths in order:
//   data-visible="1 1 0 1"   data-pressure="0.5 0.6 .."   data-t="0 0.016 .."
//
// Bad input (not XML, unclosed tags, a bad number, NaN, nesting deeper than
// max_depth, more than max_nodes nodes...) throws InputError with the line
// number; the reader never crashes and its work is linear in the input size.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

#include "mannequin/sketch/stroke.h"

namespace mannequin::sketch {

struct SvgReadOptions {
  double flatten_tolerance = 0.25;       // px on the canvas; 0.01 .. 100
  int max_depth = 256;                   // element nesting
  std::size_t max_bytes = 64u << 20;     // input size
  std::size_t max_elements = 1'000'000;  // elements in the document
  std::size_t max_nodes = 500'000;       // nodes over all strokes
  std::size_t max_strokes = 100'000;
  int max_segments_per_curve = 1024;  // flattening of one curve or arc

  bool IsValid(std::string* why) const;
};

Sketch readSvg(std::string_view text, const SvgReadOptions& options = {});
// Errors name the file.
Sketch readSvgFile(const std::filesystem::path& path, const SvgReadOptions& options = {});

struct SvgWriteOptions {
  int decimals = 3;  // coordinates; 3 keeps every node within 0.0005 px
  std::string stroke_colour = "#000000";
  bool write_labels = true;  // the data-* attributes
  bool write_pressure_and_time = true;

  bool IsValid(std::string* why) const;
};

// One <path d="M x y L ..."> per stroke, in order, with stroke, stroke-width
// and fill="none"; no background. readSvg(writeSvg(s)) gives s back (nodes
// within 10^-decimals / 2 px, labels exact).
std::string writeSvg(const Sketch& sketch, const SvgWriteOptions& options = {});
void writeSvgFile(const std::filesystem::path& path, const Sketch& sketch,
                  const SvgWriteOptions& options = {});

}  // namespace mannequin::sketch
