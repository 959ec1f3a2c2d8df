#include "mannequin/sketch/raster.h"

#include <cairo.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>

#include "mannequin/core/error.h"
#include "mannequin/core/png.h"

namespace mannequin::sketch {

bool RasterOptions::IsValid(std::string* why) const {
  auto bad = [&](const std::string& message) {
    if (why) *why = message;
    return false;
  };
  if (size < 8 || size > 4096) return bad("size must be in 8..4096 pixels");
  if (!(margin >= 0.0 && margin <= 0.45)) return bad("margin must be in [0, 0.45] of the size");
  if (!(line_width >= 0.1 && line_width <= size / 4.0)) {
    return bad("line_width must be in [0.1, size / 4] raster pixels");
  }
  return true;
}

Eigen::MatrixX2d SimilarityTransform::apply(const Eigen::MatrixX2d& points) const {
  return (scale * points).rowwise() + offset.transpose();
}

SimilarityTransform SimilarityTransform::inverse() const {
  return {1.0 / scale, -offset / scale};
}

Eigen::MatrixX2d SimilarityTransform::applyInverse(const Eigen::MatrixX2d& points) const {
  return (points.rowwise() - offset.transpose()) / scale;
}

SimilarityTransform normalizationTransform(const Eigen::AlignedBox2d& box,
                                           const RasterOptions& options) {
  if (box.isEmpty()) throw InputError("the sketch has no visible nodes");
  const double extent = box.sizes().maxCoeff();
  SimilarityTransform t;
  t.scale = extent < kDegenerateExtent ? 1.0 : options.size * (1.0 - 2.0 * options.margin) / extent;
  t.offset = Eigen::Vector2d::Constant(0.5 * options.size) - t.scale * box.center();
  return t;
}

SimilarityTransform normalizationTransform(const Sketch& sketch, const RasterOptions& options) {
  if (sketch.strokes.empty()) throw InputError("the sketch has no strokes");
  return normalizationTransform(visibleBoundingBox(sketch), options);
}

Sketch normalizedSketch(const Sketch& sketch, const RasterOptions& options,
                        SimilarityTransform* to_raster) {
  const SimilarityTransform t = normalizationTransform(sketch, options);
  Sketch out = sketch;
  out.width = out.height = options.size;
  for (Stroke& stroke : out.strokes) {
    for (Eigen::Vector2d& p : stroke.points) p = t.apply(p);
    stroke.width *= t.scale;
  }
  if (to_raster) *to_raster = t;
  return out;
}

namespace {

// What drawing needs of a sketch (so nodeVisible stays in bounds and Cairo
// gets finite numbers); the full validateSketch is the readers' business.
void checkDrawable(const Sketch& sketch) {
  for (std::size_t s = 0; s < sketch.strokes.size(); ++s) {
    const Stroke& stroke = sketch.strokes[s];
    if (!stroke.visible.empty() && stroke.visible.size() != stroke.points.size()) {
      throw InputError("stroke " + std::to_string(s) + ": visible has " +
                       std::to_string(stroke.visible.size()) + " flags but the stroke has " +
                       std::to_string(stroke.points.size()) + " points");
    }
    for (const Eigen::Vector2d& p : stroke.points) {
      if (!(std::abs(p.x()) <= kMaxCoordinate && std::abs(p.y()) <= kMaxCoordinate)) {
        throw InputError("stroke " + std::to_string(s) +
                         ": coordinates must be finite numbers within +-1e9 px");
      }
    }
  }
}

const std::array<float, 256>& byteToInk() {
  static const std::array<float, 256> table = [] {
    std::array<float, 256> t{};
    for (int i = 0; i < 256; ++i) t[i] = static_cast<float>(i) / 255.0f;
    return t;
  }();
  return table;
}

}  // namespace

// An 8-bit alpha surface the size of the raster, kept between calls.
struct Rasterizer::Surface {
  cairo_surface_t* surface = nullptr;
  cairo_t* cr = nullptr;

  explicit Surface(int size) {
    surface = cairo_image_surface_create(CAIRO_FORMAT_A8, size, size);
    cr = cairo_create(surface);
    if (cairo_status(cr) != CAIRO_STATUS_SUCCESS) {
      cairo_destroy(cr);
      cairo_surface_destroy(surface);
      throw InputError("raster: cannot create a " + std::to_string(size) + " px Cairo surface");
    }
  }
  ~Surface() {
    cairo_destroy(cr);
    cairo_surface_destroy(surface);
  }
  Surface(const Surface&) = delete;
  Surface& operator=(const Surface&) = delete;
};

Rasterizer::Rasterizer(const RasterOptions& options) : options_(options) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError("raster options: " + why);
  surface_ = std::make_unique<Surface>(options.size);
  cairo_t* cr = surface_->cr;
  cairo_set_antialias(
      cr, options.antialias == Antialias::kFast ? CAIRO_ANTIALIAS_FAST : CAIRO_ANTIALIAS_GRAY);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  cairo_set_line_width(cr, options.line_width);
  cairo_set_source_rgba(cr, 0, 0, 0, 1);
}

Rasterizer::~Rasterizer() = default;
Rasterizer::Rasterizer(Rasterizer&&) noexcept = default;
Rasterizer& Rasterizer::operator=(Rasterizer&&) noexcept = default;

SimilarityTransform Rasterizer::rasterize(const Sketch& sketch, std::span<float> out) {
  const SimilarityTransform t = normalizationTransform(sketch, options_);
  rasterizeWithTransform(sketch, t, out);
  return t;
}

SimilarityTransform Rasterizer::rasterize(const Sketch& sketch, RasterImage& out) {
  const SimilarityTransform t = normalizationTransform(sketch, options_);
  out.width = out.height = options_.size;
  out.pixels.resize(static_cast<std::size_t>(options_.size) * options_.size);
  rasterizeWithTransform(sketch, t, out.pixels);
  return t;
}

void Rasterizer::rasterizeWithTransform(const Sketch& sketch, const SimilarityTransform& to_raster,
                                        std::span<float> out) {
  const int size = options_.size;
  MANNEQUIN_CHECK(out.size() == static_cast<std::size_t>(size) * size);
  MANNEQUIN_CHECK(std::isfinite(to_raster.scale) && to_raster.offset.allFinite());
  checkDrawable(sketch);

  cairo_surface_t* surface = surface_->surface;
  cairo_t* cr = surface_->cr;
  cairo_surface_flush(surface);
  unsigned char* data = cairo_image_surface_get_data(surface);
  const int stride = cairo_image_surface_get_stride(surface);
  std::memset(data, 0, static_cast<std::size_t>(stride) * size);
  cairo_surface_mark_dirty(surface);

  // One path for the whole sketch: overlapping strokes make one shape of
  // ink (no darker crossings), and Cairo rasterises once.
  cairo_new_path(cr);
  for (const Stroke& stroke : sketch.strokes) {
    const int n = stroke.size();
    int i = 0;
    while (i < n) {
      if (!stroke.nodeVisible(i)) {
        ++i;
        continue;
      }
      const Eigen::Vector2d first = to_raster.apply(stroke.points[i]);
      cairo_move_to(cr, first.x(), first.y());
      int j = i + 1;
      for (; j < n && stroke.nodeVisible(j); ++j) {
        const Eigen::Vector2d p = to_raster.apply(stroke.points[j]);
        cairo_line_to(cr, p.x(), p.y());
      }
      if (j == i + 1) cairo_line_to(cr, first.x(), first.y());  // one node: a round dot
      i = j;
    }
  }
  cairo_stroke(cr);
  cairo_surface_flush(surface);

  const std::array<float, 256>& ink = byteToInk();
  for (int row = 0; row < size; ++row) {
    const unsigned char* src = data + static_cast<std::size_t>(row) * stride;
    float* dst = out.data() + static_cast<std::size_t>(row) * size;
    for (int col = 0; col < size; ++col) dst[col] = ink[src[col]];
  }
}

RasterImage rasterizeSketch(const Sketch& sketch, const RasterOptions& options,
                            SimilarityTransform* to_raster) {
  Rasterizer rasterizer(options);
  RasterImage image;
  const SimilarityTransform t = rasterizer.rasterize(sketch, image);
  if (to_raster) *to_raster = t;
  return image;
}

void writeRasterPng(const std::filesystem::path& path, const RasterImage& image) {
  MANNEQUIN_CHECK(image.width > 0 && image.height > 0 &&
                  image.pixels.size() == static_cast<std::size_t>(image.width) * image.height);
  cairo_surface_t* surface =
      cairo_image_surface_create(CAIRO_FORMAT_RGB24, image.width, image.height);
  if (cairo_surface_status(surface) != CAIRO_STATUS_SUCCESS) {
    cairo_surface_destroy(surface);
    throw InputError(path.string() + ": cannot make an image of this size");
  }
  cairo_surface_flush(surface);
  unsigned char* data = cairo_image_surface_get_data(surface);
  const int stride = cairo_image_surface_get_stride(surface);
  for (int row = 0; row < image.height; ++row) {
    auto* dst = reinterpret_cast<std::uint32_t*>(data + static_cast<std::size_t>(row) * stride);
    for (int col = 0; col < image.width; ++col) {
      const float v = std::clamp(image.at(row, col), 0.0f, 1.0f);
      const std::uint32_t grey = static_cast<std::uint32_t>(std::lround(255.0f * (1.0f - v)));
      dst[col] = (grey << 16) | (grey << 8) | grey;
    }
  }
  cairo_surface_mark_dirty(surface);
  writePngAndDestroy(surface, path.string());
}

}  // namespace mannequin::sketch
