// Tracing a photo of a pen sketch: decoding (and downscaling to the working
// size) a PNG against a JPEG of the same page, and the whole trace. The
// page is photo-like (grey paper, light falling off across it, sensor
// noise), with about 80 ellipses and lines of a cylinder figure's size.
#include <benchmark/benchmark.h>
#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <numbers>
#include <random>
#include <span>
#include <vector>

#include "mannequin/sketch/trace.h"

#include "../../tests/support/jpeg_encode.h"

namespace mannequin::sketch {
namespace {

using Bytes = std::vector<std::byte>;

struct Page {
  Bytes png, jpeg;
};

cairo_status_t appendBytes(void* closure, const unsigned char* data, unsigned int length) {
  auto* out = static_cast<Bytes*>(closure);
  const auto* b = reinterpret_cast<const std::byte*>(data);
  out->insert(out->end(), b, b + length);
  return CAIRO_STATUS_SUCCESS;
}

// A width x (3/4 width) page, encoded both ways (JPEG at quality 85, as a
// phone saves).
Page photoPage(int width) {
  const int height = width * 3 / 4;
  cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height);
  cairo_t* cr = cairo_create(surface);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, width / 400.0);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double unit = width / 100.0;
  for (int k = 0; k < 40; ++k) {
    const double x = width * (0.2 + 0.6 * u(rng)), y = height * (0.1 + 0.8 * u(rng));
    cairo_save(cr);
    cairo_translate(cr, x, y);
    cairo_rotate(cr, 2 * std::numbers::pi * u(rng));
    cairo_scale(cr, unit * (1 + 2 * u(rng)), unit * (0.4 + u(rng)));
    cairo_arc(cr, 0, 0, 1, 0, 2 * std::numbers::pi);
    cairo_restore(cr);
    cairo_stroke(cr);
    cairo_move_to(cr, x, y);
    cairo_line_to(cr, x + 8 * unit * (u(rng) - 0.5), y + 8 * unit * (u(rng) - 0.5));
    cairo_stroke(cr);
  }
  cairo_destroy(cr);
  cairo_surface_flush(surface);
  unsigned char* data = cairo_image_surface_get_data(surface);
  const int stride = cairo_image_surface_get_stride(surface);
  std::normal_distribution<double> noise(0.0, 0.03);
  std::vector<unsigned char> rgb(std::size_t(width) * height * 3);
  for (int y = 0; y < height; ++y) {
    auto* row = reinterpret_cast<std::uint32_t*>(data + std::size_t(y) * stride);
    for (int x = 0; x < width; ++x) {
      const double light = 1.0 - 0.4 * (x + y) / double(width + height);
      const double l = light * (0.2 + 0.6 * ((row[x] & 0xFF) / 255.0)) + noise(rng);
      const auto v = std::uint32_t(std::lround(255 * std::clamp(l, 0.0, 1.0)));
      row[x] = (v << 16) | (v << 8) | v;
      for (int c = 0; c < 3; ++c) rgb[(std::size_t(y) * width + x) * 3 + c] = (unsigned char)v;
    }
  }
  cairo_surface_mark_dirty(surface);
  Page page;
  cairo_surface_write_to_png_stream(surface, appendBytes, &page.png);
  cairo_surface_destroy(surface);

  page.jpeg = test_support::encodeRgbJpeg(rgb, width, height, 85);
  return page;
}

const Page& pageOf(int width) {
  static const Page small = photoPage(1600), large = photoPage(4000);
  return width == 1600 ? small : large;
}

// Args: page width (1600 or 4000 px), format (0 PNG, 1 JPEG).
void BM_DecodeToWorkingSize(benchmark::State& state) {
  const Page& page = pageOf(int(state.range(0)));
  const bool jpeg = state.range(1) == 1;
  const Bytes& bytes = jpeg ? page.jpeg : page.png;
  for (auto _ : state) {
    WorkingImage image = jpeg ? decodeJpegInk(bytes) : decodePngInk(bytes);
    benchmark::DoNotOptimize(image.ink.pixels.data());
  }
  state.counters["file_MB"] = double(bytes.size()) / 1e6;
}
BENCHMARK(BM_DecodeToWorkingSize)
    ->ArgNames({"width", "jpeg"})
    ->ArgsProduct({{1600, 4000}, {0, 1}})
    ->Unit(benchmark::kMillisecond);

void BM_TraceImage(benchmark::State& state) {
  const Page& page = pageOf(int(state.range(0)));
  const Bytes& bytes = state.range(1) == 1 ? page.jpeg : page.png;
  for (auto _ : state) {
    Sketch sketch = traceImage(bytes);
    benchmark::DoNotOptimize(sketch.strokes.data());
  }
}
BENCHMARK(BM_TraceImage)
    ->ArgNames({"width", "jpeg"})
    ->ArgsProduct({{1600, 4000}, {0, 1}})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace mannequin::sketch
