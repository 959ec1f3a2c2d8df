// SVG geometry, internal to the sketch module: numbers and lengths, path
// data, transform lists, and the flattening of lines, Bezier curves and
// elliptic arcs into polylines on the canvas.
#pragma once

#include <cstddef>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace mannequin::sketch::detail {

// Parses the whole string as one SVG number ("-1.5e3", ".5"); throws
// InputError naming `what` if it is not one, or is not finite.
double parseNumber(std::string_view text, std::string_view what);
// Whitespace- and/or comma-separated numbers (points, viewBox, data-t).
std::vector<double> parseNumberList(std::string_view text, std::string_view what);
// A length in user units: a number with an optional unit px, mm, cm, in, pt,
// pc, or % of `percent_base`.
double parseLength(std::string_view text, std::string_view what, double percent_base);

// A transform list ("translate(10 20) rotate(30, 5 5) scale(2)"); the
// result maps the element's user space to its parent's.
Eigen::Affine2d parseTransformList(std::string_view text);

// Largest stretch of the linear part (the spectral norm of the 2 x 2).
double maxStretch(const Eigen::Affine2d& transform);

struct Subpath {
  std::vector<Eigen::Vector2d> points;  // canvas pixels
  bool closed = false;
};

// Builds subpaths in canvas coordinates from geometry in user coordinates.
// Each subpath with at least one drawing command is kept; a closed one ends
// on its first node. Counts nodes against a shared budget.
class PathBuilder {
 public:
  struct Limits {
    double tolerance = 0.25;  // canvas px
    int max_segments_per_curve = 1024;
    std::size_t max_nodes = 500'000;
  };
  PathBuilder(const Eigen::Affine2d& user_to_canvas, const Limits& limits, std::size_t& node_count,
              std::vector<Subpath>& out);

  void moveTo(const Eigen::Vector2d& p);
  void lineTo(const Eigen::Vector2d& p);
  void quadraticTo(const Eigen::Vector2d& c, const Eigen::Vector2d& p);
  void cubicTo(const Eigen::Vector2d& c1, const Eigen::Vector2d& c2, const Eigen::Vector2d& p);
  // SVG's endpoint parameterisation (implementation notes F.6), radii
  // scaled up if too small, a line if a radius is 0.
  void arcTo(double rx, double ry, double x_axis_rotation_degrees, bool large_arc, bool sweep,
             const Eigen::Vector2d& p);
  void ellipse(const Eigen::Vector2d& centre, double rx, double ry);  // closed, from angle 0
  void close();
  void finish();  // ends the last subpath

  const Eigen::Vector2d& currentPoint() const { return current_; }
  const Eigen::Vector2d& subpathStart() const { return start_; }
  bool hasSubpath() const { return open_; }

 private:
  void addCanvasPoint(const Eigen::Vector2d& q);
  int segmentsFor(double estimate) const;

  Eigen::Affine2d transform_;
  Limits limits_;
  std::size_t& node_count_;
  std::vector<Subpath>& out_;
  Subpath subpath_;
  bool open_ = false;
  bool drawn_ = false;
  Eigen::Vector2d current_ = Eigen::Vector2d::Zero();  // user units
  Eigen::Vector2d start_ = Eigen::Vector2d::Zero();    // user units
};

// Parses path data ("M 0 0 L 10 0 ...") into the builder; throws InputError
// with the offending character offset.
void parsePathData(std::string_view d, PathBuilder& builder);

}  // namespace mannequin::sketch::detail
