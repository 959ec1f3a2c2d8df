// Tracing PNG scans and photos: a drawing rendered to a PNG and traced back
// lies where the drawing was and covers all of it, in few strokes, also
// when photographed under uneven light on grey, noisy paper; lines that
// cross or meet stay whole strokes; a JPEG photo reads as its PNG, upright
// however the phone stored it; bad or empty pictures are clear errors.
#include <gtest/gtest.h>

#include <cairo.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <numbers>
#include <random>
#include <sstream>
#include <unordered_map>

#include "mannequin/core/error.h"
#include "mannequin/sketch/sketch_file.h"
#include "mannequin/sketch/trace.h"
#include "mannequin/synth/sample.h"

#include "../support/jpeg_encode.h"

namespace mannequin::sketch {
namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<std::byte>;

Eigen::Vector2d V(double x, double y) {
  return {x, y};
}

Stroke polyline(std::vector<Eigen::Vector2d> points) {
  Stroke s;
  s.points = std::move(points);
  return s;
}

Stroke ellipse(const Eigen::Vector2d& centre, double rx, double ry, double angle, int n = 64) {
  Stroke s;
  const Eigen::Rotation2Dd r(angle);
  for (int k = 0; k <= n; ++k) {
    const double a = 2 * std::numbers::pi * k / n;
    s.points.push_back(centre + r * V(rx * std::cos(a), ry * std::sin(a)));
  }
  return s;
}

// A cylinder seen from the side, as the cylinder-person style draws it: two
// silhouette lines and an end-cap ellipse at each end, the lines touching
// the ellipses where they are widest.
void cylinder(Sketch& s, const Eigen::Vector2d& a, const Eigen::Vector2d& b, double radius) {
  const Eigen::Vector2d axis = (b - a).normalized();
  const Eigen::Vector2d side(-axis.y(), axis.x());
  const double angle = std::atan2(side.y(), side.x());
  s.strokes.push_back(polyline({a + radius * side, b + radius * side}));
  s.strokes.push_back(polyline({a - radius * side, b - radius * side}));
  s.strokes.push_back(ellipse(a, radius, 0.35 * radius, angle));
  s.strokes.push_back(ellipse(b, radius, 0.35 * radius, angle));
}

// A cylinder person on an 800 x 800 canvas: head, torso, arms, legs.
Sketch figure() {
  Sketch s;
  s.width = s.height = 800;
  s.strokes.push_back(ellipse({400, 120}, 55, 65, 0));
  cylinder(s, {400, 210}, {400, 420}, 70);  // torso
  cylinder(s, {300, 230}, {200, 380}, 25);  // right upper arm
  cylinder(s, {200, 380}, {250, 520}, 22);  // right forearm
  cylinder(s, {500, 230}, {610, 330}, 25);  // left upper arm
  cylinder(s, {610, 330}, {660, 180}, 22);  // left forearm, raised
  cylinder(s, {360, 450}, {330, 600}, 32);  // thighs
  cylinder(s, {440, 450}, {490, 600}, 32);
  cylinder(s, {330, 600}, {320, 750}, 26);  // shins
  cylinder(s, {490, 600}, {520, 750}, 26);
  return s;
}

Sketch scaled(Sketch s, double k) {
  s.width *= k;
  s.height *= k;
  for (Stroke& stroke : s.strokes) {
    for (Eigen::Vector2d& p : stroke.points) p *= k;
  }
  return s;
}

// How a drawing is put on paper and photographed.
struct Look {
  double line_width = 3;           // px
  double ink = 0.0;                // luminance of the ink, 0 black
  double paper = 1.0;              // luminance of the paper
  double light_falloff = 0.0;      // illumination drops by this fraction across the page
  double noise = 0.0;              // sigma of Gaussian noise, luminance units
  int blur = 0;                    // box blur radius, px
  int specks = 0;                  // dust: dark dots 1-2 px across
  bool transparent_paper = false;  // RGBA with the paper fully transparent
  bool grey_png = false;           // an 8-bit grey PNG
};

cairo_status_t appendBytes(void* closure, const unsigned char* data, unsigned int length) {
  auto* out = static_cast<Bytes*>(closure);
  const auto* b = reinterpret_cast<const std::byte*>(data);
  out->insert(out->end(), b, b + length);
  return CAIRO_STATUS_SUCCESS;
}

// Renders the visible parts of the sketch's strokes with Cairo and encodes
// a PNG in memory.
Bytes renderPng(const Sketch& sketch, const Look& look, std::uint32_t seed = 7) {
  const int w = int(sketch.width), h = int(sketch.height);
  cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, w, h);
  cairo_t* cr = cairo_create(surface);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  cairo_set_line_width(cr, look.line_width);
  for (const Stroke& stroke : sketch.strokes) {
    for (int i = 0; i < stroke.size(); ++i) {
      if (!stroke.nodeVisible(i)) continue;
      cairo_move_to(cr, stroke.points[i].x(), stroke.points[i].y());
      int j = i + 1;
      for (; j < stroke.size() && stroke.nodeVisible(j); ++j) {
        cairo_line_to(cr, stroke.points[j].x(), stroke.points[j].y());
      }
      if (j == i + 1) cairo_line_to(cr, stroke.points[i].x(), stroke.points[i].y());
      i = j - 1;
    }
  }
  cairo_set_source_rgba(cr, 0, 0, 0, 1);
  cairo_stroke(cr);
  cairo_destroy(cr);
  cairo_surface_flush(surface);
  const int stride = cairo_image_surface_get_stride(surface);
  unsigned char* data = cairo_image_surface_get_data(surface);
  // Coverage 0..1 per pixel, from the alpha channel.
  std::vector<double> cover(std::size_t(w) * h);
  for (int y = 0; y < h; ++y) {
    const auto* row = reinterpret_cast<const std::uint32_t*>(data + std::size_t(y) * stride);
    for (int x = 0; x < w; ++x) cover[std::size_t(y) * w + x] = (row[x] >> 24) / 255.0;
  }
  std::mt19937 rng(seed);
  for (int k = 0; k < look.specks; ++k) {
    const int x = int(rng() % w), y = int(rng() % h);
    for (int dy = 0; dy < 2; ++dy)
      for (int dx = 0; dx < 2; ++dx)
        if (x + dx < w && y + dy < h) cover[std::size_t(y + dy) * w + x + dx] = 0.8;
  }
  if (look.blur > 0) {
    const int r = look.blur;
    std::vector<double> tmp(cover.size());
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        double s = 0;
        for (int d = -r; d <= r; ++d) s += cover[std::size_t(y) * w + std::clamp(x + d, 0, w - 1)];
        tmp[std::size_t(y) * w + x] = s / (2 * r + 1);
      }
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        double s = 0;
        for (int d = -r; d <= r; ++d) s += tmp[std::size_t(std::clamp(y + d, 0, h - 1)) * w + x];
        cover[std::size_t(y) * w + x] = s / (2 * r + 1);
      }
  }
  std::normal_distribution<double> noise(0.0, look.noise);
  cairo_surface_t* out =
      look.grey_png ? cairo_image_surface_create(CAIRO_FORMAT_A8, w, h) : surface;
  unsigned char* out_data = cairo_image_surface_get_data(out);
  const int out_stride = cairo_image_surface_get_stride(out);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const double c = cover[std::size_t(y) * w + x];
      // Light falls off from the top-left corner to the bottom-right.
      const double light = 1.0 - look.light_falloff * (x + y) / double(w + h);
      double l = light * (look.paper + c * (look.ink - look.paper));
      if (look.noise > 0) l += noise(rng);
      const auto v = std::uint32_t(std::clamp(std::lround(255 * l), 0L, 255L));
      if (look.grey_png) {
        out_data[std::size_t(y) * out_stride + x] = static_cast<unsigned char>(v);
      } else {
        auto* row = reinterpret_cast<std::uint32_t*>(data + std::size_t(y) * stride);
        if (look.transparent_paper) {
          // Premultiplied black ink whose alpha is the coverage.
          row[x] = std::uint32_t(std::lround(255 * c)) << 24;
        } else {
          // A slightly blue ink on slightly warm paper.
          const std::uint32_t r = std::min<std::uint32_t>(255, v + 6), b = v > 6 ? v - 6 : 0;
          row[x] = 0xFF000000u | (r << 16) | (v << 8) | b;
        }
      }
    }
  }
  cairo_surface_mark_dirty(out);
  Bytes png;
  EXPECT_EQ(cairo_surface_write_to_png_stream(out, appendBytes, &png), CAIRO_STATUS_SUCCESS);
  if (out != surface) cairo_surface_destroy(out);
  cairo_surface_destroy(surface);
  return png;
}

// With MANNEQUIN_TRACE_DUMP=DIR, writes DIR/<name>.png: the input, faded,
// under the traced strokes (one colour each, nodes as dots). For people
// looking at a failure; the tests do not read it.
void dumpOverlay(const std::string& name, const Bytes& png, const Sketch& traced) {
  const char* dir = std::getenv("MANNEQUIN_TRACE_DUMP");
  if (!dir) return;
  struct Reader {
    const Bytes* data;
    std::size_t at = 0;
  } reader{&png};
  cairo_surface_t* input = cairo_image_surface_create_from_png_stream(
      [](void* c, unsigned char* out, unsigned int n) {
        auto* r = static_cast<Reader*>(c);
        if (r->data->size() - r->at < n) return CAIRO_STATUS_READ_ERROR;
        std::memcpy(out, r->data->data() + r->at, n);
        r->at += n;
        return CAIRO_STATUS_SUCCESS;
      },
      &reader);
  int w = int(traced.width), h = int(traced.height);
  // MANNEQUIN_TRACE_ZOOM="x y size": only that square, enlarged to 600 px.
  double zx = 0, zy = 0, zoom = 1;
  if (const char* z = std::getenv("MANNEQUIN_TRACE_ZOOM")) {
    double size = 100;
    std::istringstream(z) >> zx >> zy >> size;
    zoom = 600 / size;
    w = h = 600;
  }
  cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_RGB24, w, h);
  cairo_t* cr = cairo_create(surface);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_scale(cr, zoom, zoom);
  cairo_translate(cr, -zx, -zy);
  cairo_set_source_surface(cr, input, 0, 0);
  cairo_paint_with_alpha(cr, 0.3);
  {  // the skeleton, pale, under the strokes
    const WorkingImage working = decodePngInk(png);
    const TraceStages stages = traceStages(working);
    cairo_save(cr);
    cairo_scale(cr, working.scaleX(), working.scaleY());
    cairo_set_source_rgba(cr, 1, 0.5, 0, 0.35);
    for (int y = 0; y < stages.height; ++y)
      for (int x = 0; x < stages.width; ++x)
        if (stages.skeleton[std::size_t(y) * stages.width + x]) cairo_rectangle(cr, x, y, 1, 1);
    cairo_fill(cr);
    cairo_restore(cr);
  }
  const double lw = std::max(1.0, traced.width / 600.0) / zoom;
  for (std::size_t k = 0; k < traced.strokes.size(); ++k) {
    const Stroke& s = traced.strokes[k];
    const double hue = std::fmod(k * 0.61803398875, 1.0) * 6;
    const double r = std::clamp(std::abs(hue - 3) - 1, 0.0, 1.0);
    const double g = std::clamp(2 - std::abs(hue - 2), 0.0, 1.0);
    const double b = std::clamp(2 - std::abs(hue - 4), 0.0, 1.0);
    cairo_set_source_rgb(cr, 0.85 * r, 0.85 * g, 0.85 * b);
    cairo_set_line_width(cr, lw);
    for (int i = 0; i < s.size(); ++i) cairo_line_to(cr, s.points[i].x(), s.points[i].y());
    cairo_stroke(cr);
    for (const Eigen::Vector2d& p : s.points) {
      cairo_arc(cr, p.x(), p.y(), 1.5 * lw, 0, 2 * std::numbers::pi);
      cairo_fill(cr);
    }
  }
  cairo_destroy(cr);
  fs::create_directories(dir);
  cairo_surface_write_to_png(surface, (fs::path(dir) / (name + ".png")).c_str());
  cairo_surface_destroy(surface);
  cairo_surface_destroy(input);
}

// With MANNEQUIN_TRACE_DUMP=DIR, writes DIR/<name>_comparison.png: the
// input on the left, the traced strokes (one colour each, nodes as dots)
// on the right, at half size: the picture in docs/sketch-formats.md.
void dumpComparison(const std::string& name, const Bytes& png, const Sketch& traced) {
  const char* dir = std::getenv("MANNEQUIN_TRACE_DUMP");
  if (!dir) return;
  struct Reader {
    const Bytes* data;
    std::size_t at = 0;
  } reader{&png};
  cairo_surface_t* input = cairo_image_surface_create_from_png_stream(
      [](void* c, unsigned char* out, unsigned int n) {
        auto* r = static_cast<Reader*>(c);
        if (r->data->size() - r->at < n) return CAIRO_STATUS_READ_ERROR;
        std::memcpy(out, r->data->data() + r->at, n);
        r->at += n;
        return CAIRO_STATUS_SUCCESS;
      },
      &reader);
  const double w = traced.width, h = traced.height, k = 0.5;
  cairo_surface_t* surface =
      cairo_image_surface_create(CAIRO_FORMAT_RGB24, int(2 * w * k), int(h * k));
  cairo_t* cr = cairo_create(surface);
  cairo_scale(cr, k, k);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_set_source_surface(cr, input, 0, 0);
  cairo_pattern_set_filter(cairo_get_source(cr), CAIRO_FILTER_GOOD);
  cairo_rectangle(cr, 0, 0, w, h);
  cairo_fill(cr);
  cairo_translate(cr, w, 0);
  cairo_set_line_width(cr, 3);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  for (std::size_t s = 0; s < traced.strokes.size(); ++s) {
    const double hue = std::fmod(s * 0.61803398875, 1.0) * 6;
    cairo_set_source_rgb(cr, 0.85 * std::clamp(std::abs(hue - 3) - 1, 0.0, 1.0),
                         0.85 * std::clamp(2 - std::abs(hue - 2), 0.0, 1.0),
                         0.85 * std::clamp(2 - std::abs(hue - 4), 0.0, 1.0));
    for (const Eigen::Vector2d& p : traced.strokes[s].points) cairo_line_to(cr, p.x(), p.y());
    cairo_stroke(cr);
    for (const Eigen::Vector2d& p : traced.strokes[s].points) {
      cairo_arc(cr, p.x(), p.y(), 3.5, 0, 2 * std::numbers::pi);
      cairo_fill(cr);
    }
  }
  cairo_set_source_rgb(cr, 0.6, 0.6, 0.6);
  cairo_set_line_width(cr, 2);
  cairo_move_to(cr, 0, 0);
  cairo_line_to(cr, 0, h);
  cairo_stroke(cr);
  cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, 30);
  cairo_move_to(cr, 20, 40);
  const std::string label = "traced: " + std::to_string(traced.strokes.size()) + " strokes";
  cairo_show_text(cr, label.c_str());
  cairo_destroy(cr);
  fs::create_directories(dir);
  cairo_surface_write_to_png(surface, (fs::path(dir) / (name + "_comparison.png")).c_str());
  cairo_surface_destroy(surface);
  cairo_surface_destroy(input);
}

// Points every `step` px along the drawn (visible) parts of the strokes.
std::vector<Eigen::Vector2d> samples(const Sketch& sketch, double step = 1.0) {
  std::vector<Eigen::Vector2d> out;
  for (const Stroke& s : sketch.strokes) {
    for (int i = 0; i + 1 < s.size(); ++i) {
      if (!s.nodeVisible(i) || !s.nodeVisible(i + 1)) continue;
      const Eigen::Vector2d a = s.points[i], b = s.points[i + 1];
      const int n = std::max(1, int(std::ceil((b - a).norm() / step)));
      for (int k = 0; k < n; ++k) out.push_back(a + (b - a) * (double(k) / n));
    }
    if (s.size() > 0 && s.nodeVisible(s.size() - 1)) out.push_back(s.points.back());
  }
  return out;
}

// Distances from each point of `from` to the nearest point of `to`, via a
// uniform grid of `to`'s points.
std::vector<double> nearestDistances(const std::vector<Eigen::Vector2d>& from,
                                     const std::vector<Eigen::Vector2d>& to, double cell = 8) {
  auto key = [](int x, int y) { return (std::int64_t(x) << 32) ^ std::uint32_t(y); };
  std::unordered_map<std::int64_t, std::vector<int>> grid;
  for (int i = 0; i < int(to.size()); ++i) {
    grid[key(int(std::floor(to[i].x() / cell)), int(std::floor(to[i].y() / cell)))].push_back(i);
  }
  std::vector<double> out;
  for (const Eigen::Vector2d& p : from) {
    const int cx = int(std::floor(p.x() / cell)), cy = int(std::floor(p.y() / cell));
    double best = 1e18;
    for (int r = 0; r < 64 && best > (r - 1) * cell; ++r) {
      for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx) {
          if (std::max(std::abs(dx), std::abs(dy)) != r) continue;
          auto it = grid.find(key(cx + dx, cy + dy));
          if (it == grid.end()) continue;
          for (int i : it->second) best = std::min(best, (to[i] - p).norm());
        }
    }
    out.push_back(best);
  }
  return out;
}

struct Chamfer {
  double traced_max = 0;  // traced -> drawing, worst, px
  double traced_mean = 0;
  double covered = 0;      // fraction of the drawing within `tolerance` of the tracing
  double drawing_max = 0;  // drawing -> traced, worst, px
  Eigen::Vector2d traced_worst = Eigen::Vector2d::Zero(), drawing_worst = Eigen::Vector2d::Zero();
};

Chamfer chamfer(const Sketch& drawing, const Sketch& traced, double tolerance) {
  const auto d = samples(drawing), t = samples(traced);
  Chamfer c;
  if (t.empty()) return c;
  const std::vector<double> t_to_d = nearestDistances(t, d);
  const std::vector<double> d_to_t = nearestDistances(d, t);
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t_to_d[i] > c.traced_max) c.traced_worst = t[i];
    c.traced_max = std::max(c.traced_max, t_to_d[i]);
    c.traced_mean += t_to_d[i] / t_to_d.size();
  }
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (d_to_t[i] > c.drawing_max) c.drawing_worst = d[i];
    c.drawing_max = std::max(c.drawing_max, d_to_t[i]);
    c.covered += (d_to_t[i] <= tolerance) / double(d_to_t.size());
  }
  return c;
}

// The least covered drawn stroke (of those at least `min_length` long):
// the fraction of its samples within `tolerance` of the tracing.
double worstStrokeCoverage(const Sketch& drawing, const Sketch& traced, double tolerance,
                           double min_length = 20) {
  const auto t = samples(traced);
  double worst = 1;
  for (const Stroke& stroke : drawing.strokes) {
    Sketch one;
    one.strokes = {stroke};
    const auto d = samples(one);
    if (d.size() < min_length) continue;
    const std::vector<double> dist = nearestDistances(d, t);
    const double covered =
        std::count_if(dist.begin(), dist.end(), [&](double v) { return v <= tolerance; }) /
        double(dist.size());
    if (covered < worst && std::getenv("MANNEQUIN_TRACE_DUMP")) {
      std::printf("least covered so far: %.2f, the stroke from (%.0f, %.0f), %zu px\n", covered,
                  stroke.points[0].x(), stroke.points[0].y(), d.size());
    }
    worst = std::min(worst, covered);
  }
  return worst;
}

std::ostream& operator<<(std::ostream& os, const Chamfer& c) {
  return os << "traced->drawing max " << c.traced_max << " at (" << c.traced_worst.transpose()
            << ") mean " << c.traced_mean << ", drawing->traced max " << c.drawing_max << " at ("
            << c.drawing_worst.transpose() << "), covered " << c.covered;
}

std::string describe(const TraceInfo& i) {
  std::ostringstream os;
  os << i.width << "x" << i.height << " working " << i.working_width << "x" << i.working_height
     << " threshold " << i.threshold << " ink " << i.ink_fraction << " pen " << i.pen_width
     << " junctions " << i.junctions << " spurs " << i.spurs_removed;
  return os.str();
}

bool isClosed(const Stroke& s) {
  return s.size() > 2 && (s.points.front() - s.points.back()).norm() < 1e-9;
}

// --- Geometry and coverage ------------------------------------------------

TEST(Trace, CleanRenderingTracesOntoTheDrawing) {
  const Sketch drawing = figure();
  TraceInfo info;
  const Bytes png = renderPng(drawing, {});
  const Sketch traced = tracePng(png, {}, "figure.png", &info);
  dumpOverlay("figure", png, traced);
  EXPECT_EQ(traced.width, 800);
  EXPECT_EQ(traced.height, 800);
  // Every traced point is on a drawn line (where two caps nearly coincide,
  // at a knee, the tracing runs between them, so 3 px), and every drawn
  // stroke is covered.
  const Chamfer c = chamfer(drawing, traced, 2.0);
  EXPECT_LT(c.traced_max, 3.0) << c;
  EXPECT_LT(c.traced_mean, 0.5) << c;
  EXPECT_GT(c.covered, 0.98) << c;
  EXPECT_LT(c.drawing_max, 5.0) << c;
  EXPECT_GT(worstStrokeCoverage(drawing, traced, 2.5), 0.9);
  // 37 strokes drawn; outlines run into their caps and go on round them,
  // overlapping caps at the joints break into pieces: about as many come
  // back, never a pile of fragments.
  EXPECT_GE(traced.strokes.size(), 15u) << describe(info);
  EXPECT_LE(traced.strokes.size(), 55u) << describe(info);
  // The pen as binarised: 3 px drawn, anti-aliased, a little wider.
  EXPECT_NEAR(info.pen_width, 3.5, 0.7) << describe(info);
  for (const Stroke& s : traced.strokes) {
    EXPECT_NEAR(s.width, info.pen_width, 1e-9);
    EXPECT_EQ(s.line_type, LineType::kUnknown);
  }
  validateSketch(traced, "traced");
}

TEST(Trace, SimplifiesToFewNodesWithinTolerance) {
  // A long straight line and a circle: a handful of nodes each, not one per
  // pixel, and still on the drawing.
  Sketch s;
  s.width = s.height = 400;
  s.strokes.push_back(polyline({{40, 50}, {360, 130}}));
  s.strokes.push_back(ellipse({200, 270}, 90, 90, 0, 128));
  const Sketch traced = tracePng(renderPng(s, {}), {}, "shapes.png");
  ASSERT_EQ(traced.strokes.size(), 2u);
  const Stroke& line =
      traced.strokes[0].size() < traced.strokes[1].size() ? traced.strokes[0] : traced.strokes[1];
  const Stroke& circle = &line == &traced.strokes[0] ? traced.strokes[1] : traced.strokes[0];
  EXPECT_LE(line.size(), 4);
  EXPECT_TRUE(isClosed(circle));
  EXPECT_LE(circle.size(), 60);
  EXPECT_GE(circle.size(), 12);
  const Chamfer c = chamfer(s, traced, 1.5);
  EXPECT_LT(c.traced_max, 1.5) << c;
  EXPECT_GT(c.covered, 0.99) << c;
}

// --- Joining through junctions --------------------------------------------

TEST(Trace, CrossingLinesStayTwoStrokes) {
  for (const double angle_deg : {90.0, 60.0, 40.0}) {
    Sketch s;
    s.width = s.height = 400;
    const double a = angle_deg * std::numbers::pi / 180;
    const Eigen::Vector2d c(200, 200), u(1, 0), v(std::cos(a), std::sin(a));
    s.strokes.push_back(polyline({c - 150 * u, c + 150 * u}));
    s.strokes.push_back(polyline({c - 150 * v, c + 150 * v}));
    for (const double width : {2.0, 6.0}) {
      Look look;
      look.line_width = width;
      TraceInfo info;
      const Bytes png = renderPng(s, look);
      const Sketch traced = tracePng(png, {}, "x.png", &info);
      dumpOverlay("cross_" + std::to_string(int(angle_deg)) + "_" + std::to_string(int(width)), png,
                  traced);
      ASSERT_EQ(traced.strokes.size(), 2u)
          << angle_deg << " deg, width " << width << ": " << describe(info);
      // Each traced stroke runs from one end of a drawn line to its other.
      for (const Stroke& t : traced.strokes) {
        const Eigen::Vector2d a0 = t.points.front(), a1 = t.points.back();
        bool matched = false;
        for (const Stroke& d : s.strokes) {
          const Eigen::Vector2d p = d.points.front(), q = d.points.back();
          const double e = std::min(std::max((a0 - p).norm(), (a1 - q).norm()),
                                    std::max((a0 - q).norm(), (a1 - p).norm()));
          matched |= e < width + 2;
        }
        EXPECT_TRUE(matched) << angle_deg << " deg, width " << width;
      }
    }
  }
}

TEST(Trace, TJunctionKeepsTheBarWholeAndTheCircleClosed) {
  Sketch s;
  s.width = s.height = 400;
  s.strokes.push_back(polyline({{60, 200}, {340, 200}}));   // bar
  s.strokes.push_back(polyline({{200, 200}, {200, 360}}));  // stem
  s.strokes.push_back(ellipse({200, 120}, 50, 50, 0));      // head on a neck
  s.strokes.push_back(polyline({{200, 170}, {200, 200}}));  // the neck
  const Bytes png = renderPng(s, {});
  const Sketch traced = tracePng(png, {}, "t.png");
  dumpOverlay("t_junction", png, traced);
  // The bar and the circle come back whole; stem and neck end at them.
  int long_strokes = 0, closed = 0;
  for (const Stroke& t : traced.strokes) {
    double length = 0;
    for (int i = 1; i < t.size(); ++i) length += (t.points[i] - t.points[i - 1]).norm();
    if (length > 260) ++long_strokes;
    if (isClosed(t)) ++closed;
  }
  EXPECT_EQ(closed, 1);
  EXPECT_GE(long_strokes, 2);  // the bar (280 px) and the circle (314 px)
  EXPECT_LE(traced.strokes.size(), 4u);
}

TEST(Trace, ACylinderOutlineGoesOnRoundItsCaps) {
  Sketch s;
  s.width = s.height = 400;
  cylinder(s, {100, 120}, {300, 280}, 40);
  const Bytes png = renderPng(s, {});
  const Sketch traced = tracePng(png, {}, "cylinder.png");
  dumpOverlay("cylinder", png, traced);
  // Silhouettes and caps are one connected drawing with four T-like
  // junctions: a few strokes, not one per junction-to-junction piece (8).
  EXPECT_LE(traced.strokes.size(), 4u);
  const Chamfer c = chamfer(s, traced, 2.0);
  EXPECT_GT(c.covered, 0.99) << c;
}

// --- Photos, scans, formats -----------------------------------------------

TEST(Trace, PhotoWithUnevenLightGreyPaperNoiseAndBlurStillTraces) {
  const Sketch drawing = scaled(figure(), 1.25);  // 1000 x 1000
  Look photo;
  photo.line_width = 4;
  photo.ink = 0.18;
  photo.paper = 0.78;
  photo.light_falloff = 0.55;  // the far corner gets 45% of the light
  photo.noise = 0.035;
  photo.blur = 1;
  photo.specks = 150;
  TraceInfo info;
  const Bytes png = renderPng(drawing, photo);
  const Sketch traced = tracePng(png, {}, "photo.png", &info);
  dumpOverlay("photo", png, traced);
  dumpComparison("photo", png, traced);
  // The pen is 4 px, blurred: 4 px of tolerance at 1000 px.
  const Chamfer c = chamfer(drawing, traced, 3.0);
  EXPECT_LT(c.traced_max, 4.0) << c << "; " << describe(info);
  EXPECT_LT(c.traced_mean, 0.7) << c << "; " << describe(info);
  EXPECT_GT(c.covered, 0.98) << c << "; " << describe(info);
  EXPECT_GT(worstStrokeCoverage(drawing, traced, 3.0), 0.85) << describe(info);
  EXPECT_LE(traced.strokes.size(), 50u) << describe(info);

  // A single global threshold can't read this photo: Otsu on L splits the
  // lit half of the page from the dark half (42% "ink").
  TraceOptions global;
  global.threshold = ThresholdMode::kOtsu;
  bool global_fails = false;
  try {
    const Sketch g = tracePng(png, global, "photo.png");
    const Chamfer cg = chamfer(drawing, g, 3.0);
    global_fails = cg.traced_max > 10 || cg.covered < 0.9 || g.strokes.size() > 100;
  } catch (const InputError&) {
    global_fails = true;
  }
  EXPECT_TRUE(global_fails);
}

TEST(Trace, SauvolaAlsoReadsThePhoto) {
  const Sketch drawing = figure();
  Look photo;
  photo.ink = 0.2;
  photo.paper = 0.8;
  photo.light_falloff = 0.4;
  photo.noise = 0.02;
  TraceOptions options;
  options.threshold = ThresholdMode::kSauvola;
  const Sketch traced = tracePng(renderPng(drawing, photo), options, "photo.png");
  const Chamfer c = chamfer(drawing, traced, 3.0);
  EXPECT_LT(c.traced_max, 3.0) << c;
  EXPECT_GT(c.covered, 0.98) << c;
}

TEST(Trace, TransparentAndGreyPngsReadLikeRgb) {
  const Sketch drawing = figure();
  const Sketch rgb = tracePng(renderPng(drawing, {}), {}, "rgb.png");
  Look transparent;
  transparent.transparent_paper = true;
  Look grey;
  grey.grey_png = true;
  for (const Look& look : {transparent, grey}) {
    const Sketch traced = tracePng(renderPng(drawing, look), {}, "other.png");
    const Chamfer c = chamfer(drawing, traced, 2.0);
    EXPECT_LT(c.traced_max, 3.0) << c;
    EXPECT_GT(c.covered, 0.98) << c;
    EXPECT_EQ(traced.strokes.size(), rgb.strokes.size());
  }
}

TEST(Trace, SyntheticSketchesTraceBackInFewStrokes) {
  synth::SynthOptions o;
  o.seed = 11;
  synth::SampleGenerator generator(o);
  for (std::uint64_t i = 0; i < 4; ++i) {
    // The figure filling an 800 px page, as on a scanned sheet.
    RasterOptions page;
    page.size = 800;
    page.margin = 0.05;
    const Sketch drawing = normalizedSketch(generator.generate(i).drawn.rendered.sketch, page);
    TraceInfo info;
    const Bytes png = renderPng(drawing, {});
    const Sketch traced = tracePng(png, {}, "synth.png", &info);
    dumpOverlay("synth_" + std::to_string(i), png, traced);
    // Dense bits (a foot drawn as a scribble, a line drawn twice) melt into
    // blobs traced down their middle, and a tick shorter than two pen
    // widths reads as a spur: a little of the drawing goes missing there,
    // but no stroke goes missing.
    const Chamfer c = chamfer(drawing, traced, 2.5);
    EXPECT_LT(c.traced_mean, 0.7) << i << ": " << c;
    EXPECT_LT(c.traced_max, 3.5) << i << ": " << c;
    EXPECT_GT(c.covered, 0.96) << i << ": " << c;
    EXPECT_GT(worstStrokeCoverage(drawing, traced, 3.0), 0.5) << i << ": " << describe(info);
    EXPECT_LE(traced.strokes.size(), drawing.strokes.size() + 10) << i << ": " << describe(info);
  }
}

// The figure on a landscape page of `width` x 0.75 `width` px.
Sketch onLandscapePage(double width) {
  Sketch s = scaled(figure(), 0.75 * width / 800);
  for (Stroke& stroke : s.strokes) {
    for (Eigen::Vector2d& p : stroke.points) p.x() += width / 8;
  }
  s.width = width;
  s.height = 0.75 * width;
  return s;
}

TEST(Trace, HugeImageIsDownscaledAndMapsBack) {
  // A 12-megapixel photo's size, 4000 x 3000, with a 10 px pen.
  const Sketch drawing = onLandscapePage(4000);
  Look look;
  look.line_width = 10;
  const Bytes png = renderPng(drawing, look);
  TraceInfo info;
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  const WorkingImage working = decodePngInk(png, {}, "huge.png");
  const auto decoded = Clock::now();
  const Sketch traced = traceInk(working, {}, "huge.png", &info);
  const auto end = Clock::now();
  dumpOverlay("huge", png, traced);
  std::printf(
      "tracing a 4000 x 3000 PNG (%zu bytes): %.2f s (decode and downscale %.2f s, "
      "trace %.2f s), %zu strokes\n",
      png.size(), std::chrono::duration<double>(end - start).count(),
      std::chrono::duration<double>(decoded - start).count(),
      std::chrono::duration<double>(end - decoded).count(), traced.strokes.size());
  EXPECT_EQ(info.working_width, 1600);
  EXPECT_EQ(info.working_height, 1200);
  EXPECT_NEAR(info.scale, 2.5, 1e-9);
  EXPECT_EQ(traced.width, 4000);
  EXPECT_EQ(traced.height, 3000);
  // On the drawing, in the input's pixels (4 working px, as the knee in
  // CleanRenderingTracesOntoTheDrawing, is 10 input px).
  const Chamfer c = chamfer(drawing, traced, 5.0);
  EXPECT_LT(c.traced_max, 10.0) << c;
  EXPECT_LT(c.traced_mean, 1.5) << c;
  EXPECT_GT(c.covered, 0.98) << c;
  EXPECT_NEAR(traced.strokes[0].width, 10, 2.5);

  // And where the same drawing at the working size traces, scaled up: the
  // downscaling maps back without a shift (a half-pixel error would show
  // as 1.25 px here).
  Look small;
  small.line_width = 4;
  const Sketch reference = scaled(tracePng(renderPng(onLandscapePage(1600), small)), 2.5);
  const Chamfer r = chamfer(reference, traced, 2.5);
  EXPECT_LT(r.traced_mean, 1.0) << r;
  EXPECT_GT(r.covered, 0.98) << r;
}

// Writes the image under each name in a temporary folder and reads it back
// with readSketchFile, and its bytes with readSketchText (an upload): the
// 800 px figure of strokes each time.
void expectReadAsSketch(const Bytes& image, std::initializer_list<const char*> names,
                        const char* folder) {
  const fs::path dir = fs::temp_directory_path() / folder;
  fs::create_directories(dir);
  for (const char* name : names) {
    const fs::path path = dir / name;
    std::ofstream(path, std::ios::binary)
        .write(reinterpret_cast<const char*>(image.data()), std::streamsize(image.size()));
    const Sketch s = readSketchFile(path);
    EXPECT_EQ(s.width, 800) << name;
    EXPECT_GT(s.strokes.size(), 5u) << name;
  }
  const std::string text(reinterpret_cast<const char*>(image.data()), image.size());
  EXPECT_GT(readSketchText(text, "upload").strokes.size(), 5u);
  fs::remove_all(dir);
}

TEST(Trace, ReadSketchFileTakesPng) {
  expectReadAsSketch(renderPng(figure(), {}),
                     {"drawing.png", "drawing.PNG", "drawing_without_extension"},
                     "mannequin_trace_test");
}

// --- Errors ---------------------------------------------------------------

template <typename F>
std::string errorOf(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Trace, BlankPagesAreAClearError) {
  Sketch blank;
  blank.width = 600;
  blank.height = 400;
  EXPECT_NE(errorOf([&] { tracePng(renderPng(blank, {}), {}, "blank.png"); }).find("no ink found"),
            std::string::npos);
  // A photo of a blank page: grey, uneven, noisy, a little dust.
  Look photo;
  photo.paper = 0.75;
  photo.light_falloff = 0.5;
  photo.noise = 0.03;
  photo.specks = 20;
  for (ThresholdMode mode : {ThresholdMode::kBackground, ThresholdMode::kSauvola}) {
    TraceOptions options;
    options.threshold = mode;
    const std::string e = errorOf([&] {
      const Bytes png = renderPng(blank, photo);
      TraceInfo info;
      const Sketch traced = tracePng(png, options, "page.png", &info);
      dumpOverlay("blank", png, traced);
      std::printf("%s: %zu strokes\n", describe(info).c_str(), traced.strokes.size());
    });
    EXPECT_NE(e.find("page.png: no ink found"), std::string::npos) << thresholdModeName(mode) << e;
  }
  TraceOptions otsu;
  otsu.threshold = ThresholdMode::kOtsu;
  EXPECT_NE(errorOf([&] { tracePng(renderPng(blank, {}), otsu, "blank.png"); }).find("no ink"),
            std::string::npos);
}

TEST(Trace, DarkInvertedOrAllInkImagesAreAClearError) {
  Look dark;
  dark.paper = 0.05;
  dark.ink = 0.0;
  dark.noise = 0.02;
  EXPECT_NE(errorOf([&] {
              tracePng(renderPng(figure(), dark), {}, "dark.png");
            }).find("dark.png: the image is too dark"),
            std::string::npos);
  // Light lines on a dark board.
  Look negative;
  negative.paper = 0.15;
  negative.ink = 1.0;
  negative.line_width = 6;
  EXPECT_NE(errorOf([&] {
              tracePng(renderPng(figure(), negative), {}, "board.png");
            }).find("board.png: the image is too dark"),
            std::string::npos);
  // A threshold that takes the grey paper for ink.
  Look grey;
  grey.paper = 0.7;
  TraceOptions fixed;
  fixed.threshold = ThresholdMode::kFixed;
  fixed.fixed_threshold = 0.8;
  const std::string e = errorOf([&] { tracePng(renderPng(figure(), grey), fixed, "grey.png"); });
  EXPECT_NE(e.find("grey.png: 100% of the image is ink"), std::string::npos) << e;
}

TEST(Trace, CorruptFilesAreAClearError) {
  const Bytes png = renderPng(figure(), {});
  // Not a PNG at all.
  const std::string text = "<svg> is not a PNG";
  Bytes not_png;
  for (char ch : text) not_png.push_back(std::byte(ch));
  EXPECT_NE(errorOf([&] { tracePng(not_png, {}, "a.png"); }).find("a.png: not a PNG file"),
            std::string::npos);
  // Cut short, and with the pixel data scrambled.
  const Bytes truncated(png.begin(), png.begin() + png.size() / 2);
  EXPECT_NE(errorOf([&] {
              tracePng(truncated, {}, "b.png");
            }).find("b.png: cannot decode the PNG: the file is damaged"),
            std::string::npos);
  Bytes scrambled = png;
  for (std::size_t i = 100; i < scrambled.size(); i += 7) scrambled[i] ^= std::byte{0x5A};
  EXPECT_NE(errorOf([&] { tracePng(scrambled, {}, "c.png"); }).find("c.png: cannot decode"),
            std::string::npos);
  // A header that claims a gigapixel: refused before decoding.
  Bytes huge = png;
  huge[16] = huge[17] = huge[20] = huge[21] = std::byte{0};
  huge[18] = huge[22] = std::byte{0x75};  // 30000 x 30000
  huge[19] = huge[23] = std::byte{0x30};
  EXPECT_NE(errorOf([&] { tracePng(huge, {}, "d.png"); }).find("more than the limit"),
            std::string::npos);
  // Missing files and PNG-named files that are something else, via the
  // file reader the CLI uses.
  const fs::path dir = fs::temp_directory_path() / "mannequin_trace_test_bad";
  fs::create_directories(dir);
  std::ofstream(dir / "fake.png") << "{\"width\": 1}";
  EXPECT_NE(
      errorOf([&] { readSketchFile(dir / "fake.png"); }).find("fake.png: not a PNG or JPEG file"),
      std::string::npos);
  EXPECT_NE(errorOf([&] { readSketchFile(dir / "missing.png"); }).find("cannot open"),
            std::string::npos);
  std::ofstream(dir / "photo.jpg", std::ios::binary) << "\xFF\xD8\xFF\xE0 JFIF";
  EXPECT_NE(
      errorOf([&] { readSketchFile(dir / "photo.jpg"); }).find("photo.jpg: cannot decode the JPEG"),
      std::string::npos);
  std::ofstream(dir / "notes.jpg") << "not a photo";
  EXPECT_NE(errorOf([&] { readSketchFile(dir / "notes.jpg"); }).find("not a PNG or JPEG file"),
            std::string::npos);
  fs::remove_all(dir);
}

TEST(Trace, OptionsAreChecked) {
  std::string why;
  EXPECT_TRUE(TraceOptions{}.IsValid(&why)) << why;
  TraceOptions o;
  o.max_working_size = 10;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("max_working_size"), std::string::npos);
  o = {};
  o.join_angle_deg = 120;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(errorOf([&] { tracePng(renderPng(figure(), {}), o, "x.png"); }).find("join_angle_deg"),
            std::string::npos);
}

// --- JPEG photos ----------------------------------------------------------

// The drawing as a phone would store it: the pixels turned or mirrored for
// an EXIF orientation (the viewer undoes it), `upright` stays the truth.
// 2 mirrored, 3 upside down, 6 turned a quarter anticlockwise (a viewer
// turns it clockwise: the usual portrait photo), 8 turned clockwise.
Sketch storedFor(const Sketch& upright, int orientation) {
  const double w = upright.width, h = upright.height;
  Sketch s = upright;
  if (orientation == 6 || orientation == 8) std::swap(s.width, s.height);
  for (Stroke& stroke : s.strokes) {
    for (Eigen::Vector2d& p : stroke.points) {
      const double u = p.x(), v = p.y();
      switch (orientation) {
        case 2:
          p = V(w - u, v);
          break;
        case 3:
          p = V(w - u, h - v);
          break;
        case 6:
          p = V(v, w - u);
          break;
        case 8:
          p = V(h - v, u);
          break;
        default:
          break;
      }
    }
  }
  return s;
}

// The smallest EXIF block that says `orientation`: a big-endian TIFF
// header and IFD0 with the one tag 0x0112.
std::vector<unsigned char> exifOrientationBlock(int orientation) {
  const auto o = static_cast<unsigned char>(orientation);
  // clang-format off
  return {'E', 'x', 'i', 'f', 0, 0,
          'M', 'M', 0, 42, 0, 0, 0, 8,         // big-endian TIFF header, IFD0 at 8
          0, 1,                                // one entry:
          0x01, 0x12, 0, 3, 0, 0, 0, 1, 0, o, 0, 0,  // orientation, SHORT, 1 value
          0, 0, 0, 0};                         // no next IFD
  // clang-format on
}

// Encodes the PNG's pixels as an RGB JPEG (the colour path a camera
// takes), with an EXIF orientation when `orientation` > 0.
Bytes pngToJpeg(const Bytes& png, int quality = 85, int orientation = 0) {
  TraceOptions full_size;
  full_size.max_working_size = 8192;
  const RasterImage ink = decodePngInk(png, full_size).ink;
  std::vector<unsigned char> rgb(ink.pixels.size() * 3);
  for (std::size_t i = 0; i < ink.pixels.size(); ++i) {
    const auto v = static_cast<unsigned char>(std::lround(255 * (1 - ink.pixels[i])));
    rgb[3 * i] = rgb[3 * i + 1] = rgb[3 * i + 2] = v;
  }
  return test_support::encodeRgbJpeg(rgb, ink.width, ink.height, quality,
                                     orientation > 0 ? exifOrientationBlock(orientation) : std::vector<unsigned char>{});
}

TEST(Trace, JpegPhotoTracesLikeItsPng) {
  const Sketch drawing = figure();
  // A photo under uneven light on grey paper, saved at a phone's quality:
  // the block artefacts are below the paper's noise.
  Look photo;
  photo.paper = 0.8;
  photo.light_falloff = 0.3;
  photo.noise = 0.02;
  const Bytes png = renderPng(drawing, photo);
  const Bytes jpeg = pngToJpeg(png, 80);
  TraceInfo info, png_info;
  const Sketch traced = traceImage(jpeg, {}, "photo.jpg", &info);
  const Sketch from_png = traceImage(png, {}, "photo.png", &png_info);
  EXPECT_EQ(traced.width, 800);
  EXPECT_EQ(traced.height, 800);
  const Chamfer c = chamfer(drawing, traced, 2.0);
  const Chamfer p = chamfer(drawing, from_png, 2.0);
  std::printf("JPEG at quality 80: mean %.2f px, %.1f%% covered; its PNG: %.2f px, %.1f%%\n",
              c.traced_mean, 100 * c.covered, p.traced_mean, 100 * p.covered);
  EXPECT_LT(c.traced_mean, 0.8) << c;
  EXPECT_GT(c.covered, 0.97) << c;
  // About as good as the lossless file.
  EXPECT_LT(c.traced_mean, p.traced_mean + 0.3) << c << " PNG: " << p;
  EXPECT_GT(c.covered, p.covered - 0.01) << c << " PNG: " << p;
  EXPECT_NEAR(info.pen_width, png_info.pen_width, 0.7) << describe(info);
  validateSketch(traced, "traced JPEG");
}

TEST(Trace, JpegIsReadUprightByItsExifOrientation) {
  // Landscape, so a quarter turn that is not undone changes the size.
  const Sketch upright = onLandscapePage(1000);
  for (int orientation : {1, 2, 3, 6, 8}) {
    const Sketch stored = storedFor(upright, orientation);
    const Bytes jpeg = pngToJpeg(renderPng(stored, {}), 90, orientation);
    const Sketch traced = traceImage(jpeg, {}, "phone.jpg");
    EXPECT_EQ(traced.width, 1000) << "orientation " << orientation;
    EXPECT_EQ(traced.height, 750) << "orientation " << orientation;
    const Chamfer c = chamfer(upright, traced, 2.0);
    EXPECT_LT(c.traced_mean, 0.8) << "orientation " << orientation << ": " << c;
    EXPECT_GT(c.covered, 0.97) << "orientation " << orientation << ": " << c;
  }
  // Without the tag the stored pixels are read as they are.
  const Sketch turned = storedFor(upright, 6);
  const Sketch as_stored = traceImage(pngToJpeg(renderPng(turned, {})), {}, "untagged.jpg");
  EXPECT_EQ(as_stored.width, 750);
  EXPECT_LT(chamfer(turned, as_stored, 2.0).traced_mean, 0.8);
}

TEST(Trace, OrientUprightTurnsAndMirrorsPixels) {
  // 3 wide, 2 tall, every pixel different: row-major 0 1 2 / 3 4 5.
  RasterImage stored;
  stored.width = 3;
  stored.height = 2;
  stored.pixels = {0, 1, 2, 3, 4, 5};
  auto pixels = [&](int orientation) { return orientUpright(stored, orientation).pixels; };
  EXPECT_EQ(pixels(1), std::vector<float>({0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(pixels(2), std::vector<float>({2, 1, 0, 5, 4, 3}));
  EXPECT_EQ(pixels(3), std::vector<float>({5, 4, 3, 2, 1, 0}));
  EXPECT_EQ(pixels(4), std::vector<float>({3, 4, 5, 0, 1, 2}));
  // Turned a quarter clockwise: the left column, read bottom to top, is the
  // top row.
  EXPECT_EQ(pixels(6), std::vector<float>({3, 0, 4, 1, 5, 2}));
  EXPECT_EQ(pixels(8), std::vector<float>({2, 5, 1, 4, 0, 3}));
  EXPECT_EQ(pixels(5), std::vector<float>({0, 3, 1, 4, 2, 5}));
  EXPECT_EQ(pixels(7), std::vector<float>({5, 2, 4, 1, 3, 0}));
  EXPECT_EQ(orientUpright(stored, 6).width, 2);
  EXPECT_EQ(orientUpright(stored, 6).height, 3);
  EXPECT_THROW(orientUpright(stored, 9), InputError);
}

TEST(Trace, LargeJpegShrinksWhileDecodingAndMapsBack) {
  const Sketch drawing = onLandscapePage(3600);
  Look look;
  look.line_width = 9;
  const Bytes jpeg = pngToJpeg(renderPng(drawing, look), 85);
  TraceOptions options;
  options.max_working_size = 800;  // 3600 px: a quarter in the DCT, then area-averaged
  TraceInfo info;
  const Sketch traced = traceImage(jpeg, options, "large.jpg", &info);
  EXPECT_EQ(info.working_width, 800);
  EXPECT_EQ(info.working_height, 600);
  EXPECT_NEAR(info.scale, 4.5, 1e-9);
  EXPECT_EQ(traced.width, 3600);
  EXPECT_EQ(traced.height, 2700);
  // A working pixel is 4.5 of the photo's.
  const Chamfer c = chamfer(drawing, traced, 9.0);
  EXPECT_LT(c.traced_mean, 3.0) << c;
  EXPECT_GT(c.covered, 0.97) << c;
}

TEST(Trace, ReadSketchFileTakesJpeg) {
  expectReadAsSketch(pngToJpeg(renderPng(figure(), {})),
                     {"photo.jpg", "photo.JPEG", "photo_without_extension"},
                     "mannequin_trace_test_jpeg");
}

TEST(Trace, DamagedJpegsAreAClearError) {
  const Bytes jpeg = pngToJpeg(renderPng(figure(), {}));
  const Bytes png = renderPng(figure(), {});
  EXPECT_NE(errorOf([&] { decodeJpegInk(png, {}, "a.jpg"); }).find("a.jpg: not a JPEG file"),
            std::string::npos);
  const Bytes header_only(jpeg.begin(), jpeg.begin() + 4);
  EXPECT_NE(
      errorOf([&] { traceImage(header_only, {}, "b.jpg"); }).find("b.jpg: cannot decode the JPEG"),
      std::string::npos);
  const Bytes truncated(jpeg.begin(), jpeg.begin() + jpeg.size() / 2);
  const std::string cut = errorOf([&] { traceImage(truncated, {}, "c.jpg"); });
  EXPECT_NE(cut.find("c.jpg: cannot decode the JPEG: the file is cut short"), std::string::npos)
      << cut;
  // A header claiming more pixels than the limit: refused before decoding.
  TraceOptions small_limit;
  small_limit.max_input_pixels = 1e5;
  EXPECT_NE(errorOf([&] { traceImage(jpeg, small_limit, "d.jpg"); }).find("more than the limit"),
            std::string::npos);
  const Bytes text{std::byte{'h'}, std::byte{'i'}};
  EXPECT_NE(errorOf([&] { traceImage(text, {}, "e.bin"); }).find("not a PNG or JPEG file"),
            std::string::npos);
}

}  // namespace
}  // namespace mannequin::sketch
