// The normalised raster of a sketch: the network's input, made by the same
// function for training (synth) and inference (interpret).
//
// Normalisation crops to the bounding box of the visible nodes, keeps the
// aspect ratio, leaves a fixed margin and centres the box, so a tiny or a
// huge drawing, anywhere on its canvas, gives the same raster. It is a
// similarity transform (uniform scale + offset, no rotation) from sketch
// pixels to raster pixels:
//
//   raster = scale * sketch + offset,
//   scale  = size * (1 - 2 * margin) / max(box width, box height),
//   offset = (size / 2, size / 2) - scale * box centre.
//
// A box smaller than kDegenerateExtent (one dot, all nodes equal) gets
// scale 1 and is centred. Raster coordinates are continuous pixels, origin
// at the top-left corner of pixel (row 0, col 0), y down: pixel (r, c)
// covers [c, c + 1] x [r, r + 1] and its centre is (c + 0.5, r + 0.5).
//
// Drawing uses Cairo: anti-aliased, round caps and joins, one fixed line
// width in raster pixels whatever the input's scale or stroke widths. Only
// visible nodes are drawn: a stroke is broken at hidden nodes, each run of
// consecutive visible nodes is a polyline and a run of one node is a dot.
// Rasterizer keeps its Cairo surface between calls (the synth module draws
// hundreds of rasters per second per core).
#pragma once

#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "mannequin/sketch/stroke.h"

namespace mannequin::sketch {

// Cairo's two anti-aliasing rasterisers. kFast takes 4 x 4 coverage samples
// per pixel (17 grey levels) and is about twice as fast as kExact, which
// computes each pixel's covered area (256 levels). A model must be trained
// and run with the same choice.
enum class Antialias { kFast, kExact };

struct RasterOptions {
  int size = 128;           // the raster is size x size pixels; 8 .. 4096
  double margin = 0.08;     // blank border on each side, fraction of size; 0 .. 0.45
  double line_width = 1.5;  // raster pixels; 0.1 .. size / 4
  Antialias antialias = Antialias::kFast;

  bool IsValid(std::string* why) const;
};

// raster = scale * sketch + offset (pixels to pixels; both frames y down).
struct SimilarityTransform {
  double scale = 1.0;
  Eigen::Vector2d offset = Eigen::Vector2d::Zero();

  Eigen::Vector2d apply(const Eigen::Vector2d& point) const { return scale * point + offset; }
  // N x 2 points, one per row.
  Eigen::MatrixX2d apply(const Eigen::MatrixX2d& points) const;
  // The transform from raster back to sketch pixels.
  SimilarityTransform inverse() const;
  Eigen::Vector2d applyInverse(const Eigen::Vector2d& point) const {
    return (point - offset) / scale;
  }
  Eigen::MatrixX2d applyInverse(const Eigen::MatrixX2d& points) const;
};

// Boxes smaller than this (pixels, larger side) are treated as a dot.
inline constexpr double kDegenerateExtent = 1e-6;

// Sketch -> raster transform for a box (pixels, sketch frame; must not be
// empty) or for a sketch's visible nodes. Throws InputError "the sketch has
// no strokes" for an empty sketch, and "the sketch has no visible nodes" if
// every node is hidden.
SimilarityTransform normalizationTransform(const Eigen::AlignedBox2d& box,
                                           const RasterOptions& options);
SimilarityTransform normalizationTransform(const Sketch& sketch, const RasterOptions& options);

// The sketch in raster coordinates: nodes and widths mapped, canvas
// size x size, labels kept. `to_raster` receives the transform if not null.
Sketch normalizedSketch(const Sketch& sketch, const RasterOptions& options,
                        SimilarityTransform* to_raster = nullptr);

// A single-channel float image.
struct RasterImage {
  int width = 0, height = 0;
  std::vector<float> pixels;  // height x width, row-major, row 0 at the top; 0 paper .. 1 ink

  float at(int row, int col) const { return pixels[static_cast<size_t>(row) * width + col]; }
};

class Rasterizer {
 public:
  // Throws InputError if !options.IsValid.
  explicit Rasterizer(const RasterOptions& options = {});
  ~Rasterizer();
  Rasterizer(Rasterizer&&) noexcept;
  Rasterizer& operator=(Rasterizer&&) noexcept;
  Rasterizer(const Rasterizer&) = delete;
  Rasterizer& operator=(const Rasterizer&) = delete;

  const RasterOptions& options() const { return options_; }

  // Normalises and draws. `out` must hold size * size floats (row-major);
  // returns the sketch -> raster transform. Throws InputError for an empty
  // sketch or one with no visible nodes, or if validateSketch fails.
  SimilarityTransform rasterize(const Sketch& sketch, std::span<float> out);
  // Same, resizing `out` (its storage is reused across calls).
  SimilarityTransform rasterize(const Sketch& sketch, RasterImage& out);
  // Draws with a given sketch -> raster transform instead of normalising.
  void rasterizeWithTransform(const Sketch& sketch, const SimilarityTransform& to_raster,
                              std::span<float> out);

 private:
  struct Surface;
  RasterOptions options_;
  std::unique_ptr<Surface> surface_;
};

// One-off form of Rasterizer::rasterize.
RasterImage rasterizeSketch(const Sketch& sketch, const RasterOptions& options = {},
                            SimilarityTransform* to_raster = nullptr);

// An 8-bit grey PNG of the image, ink black on white paper (for people to
// look at and for `synth --raster`). Throws InputError if it can't write.
void writeRasterPng(const std::filesystem::path& path, const RasterImage& image);

}  // namespace mannequin::sketch
