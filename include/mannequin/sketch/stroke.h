// The sketch data model: what every stage of the pipeline passes around.
//
// A Sketch is a canvas (width x height pixels) and an ordered list of
// strokes; a Stroke is a polyline of nodes. Coordinates are pixels in the
// sketch frame: SVG user units, origin at the top-left corner, x right,
// y down. Strokes drawn by a person carry optional pressure and time per
// node; strokes made by the synthetic renderer carry labels instead: the
// body part, the kind of line (paper, section 3.2) and per-node visibility
// from ray casting.
#pragma once

#include <optional>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "mannequin/body/primitives.h"

namespace mannequin::sketch {

// What a stroke draws on the 3D Primitive Human Body (paper, section 3.2).
enum class LineType : int {
  kSilhouette = 0,  // outline of a cylinder or ellipsoid
  kContour,         // end-cap ellipse of a cylinder
  kCrease,          // where two primitives meet, inside the outline
  kBorder,          // where two primitives meet, on the outline
  kHeadCross,       // the head's eye line and centre line
  kJoint,           // circle of a joint sphere
  kUnknown,         // drawn by a person, not yet interpreted
};
inline constexpr int kLineTypeCount = 7;

// "silhouette", "contour", "crease", "border", "head_cross", "joint", "unknown".
std::string_view lineTypeName(LineType type);
std::optional<LineType> lineTypeFromName(std::string_view name);

inline constexpr double kDefaultStrokeWidth = 2.0;  // px

struct Stroke {
  // N nodes, pixels, sketch frame (origin top-left, y down). A closed shape
  // repeats its first node at the end.
  std::vector<Eigen::Vector2d> points;
  // Empty, or N values in [0, 1] (pen pressure).
  std::vector<double> pressure;
  // Empty, or N times in seconds (any origin, non-decreasing in practice).
  std::vector<double> time;
  // Empty (every node visible), or N flags; false marks an occluded node,
  // which is kept for the labels but not drawn.
  std::vector<bool> visible;

  std::optional<body::BodyPart> part;  // nullopt: unknown
  LineType line_type = LineType::kUnknown;
  std::optional<int> joint;            // SMPL joint index (0..23) of a joint circle
  double width = kDefaultStrokeWidth;  // px, as drawn; the raster ignores it

  int size() const { return static_cast<int>(points.size()); }
  bool nodeVisible(int i) const { return visible.empty() || visible[i]; }
  bool anyNodeVisible() const;
};

struct Sketch {
  double width = 0.0;   // canvas, pixels
  double height = 0.0;  // canvas, pixels
  std::vector<Stroke> strokes;
};

// Axis-aligned box of the visible nodes (or of all nodes); empty() if there
// are none. Pixels, sketch frame.
Eigen::AlignedBox2d visibleBoundingBox(const Sketch& sketch);
Eigen::AlignedBox2d boundingBox(const Sketch& sketch);

// Largest |coordinate| accepted anywhere, pixels. Keeps every difference of
// two coordinates finite and far from overflow.
inline constexpr double kMaxCoordinate = 1e9;

// Throws InputError, naming `source` and the stroke and node, if the sketch
// breaks the model's invariants: canvas not positive and finite; a node or
// width not finite or beyond kMaxCoordinate; pressure, time or visibility of
// a length other than 0 or N; pressure outside [0, 1]; a joint index out of
// range; a negative width. A stroke with no nodes is an error too.
void validateSketch(const Sketch& sketch, std::string_view source = "sketch");

}  // namespace mannequin::sketch
