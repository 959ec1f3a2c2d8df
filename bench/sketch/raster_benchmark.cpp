// The normalised raster (the synth module's hot path: its budget is 500
// rasters with masks per second per core at 128 px), and SVG/JSON I/O.
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>
#include <random>

#include "mannequin/sketch/sketch.h"

namespace mannequin::sketch {
namespace {

// About what the 3DPHB renderer draws: per limb two silhouette lines and two
// end-cap ellipses, plus joint circles; ~85 strokes, ~2,200 nodes.
Sketch syntheticFigure() {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Sketch s;
  s.width = s.height = 512;
  auto ellipse = [&](Eigen::Vector2d c, double rx, double ry, int n) {
    Stroke e;
    for (int k = 0; k <= n; ++k) {
      const double a = 2 * std::numbers::pi * k / n;
      e.points.push_back(c + Eigen::Vector2d(rx * std::cos(a), ry * std::sin(a)));
    }
    e.visible.assign(e.points.size(), true);
    for (int k = n / 3; k < n / 2; ++k) e.visible[k] = false;
    return e;
  };
  for (int limb = 0; limb < 16; ++limb) {
    const Eigen::Vector2d a(100 + 300 * u(rng), 50 + 400 * u(rng));
    const Eigen::Vector2d d = Eigen::Vector2d(u(rng) - 0.5, u(rng) - 0.5).normalized() * 80;
    const Eigen::Vector2d n(-d.y() / 8, d.x() / 8);
    for (double side : {-1.0, 1.0}) {
      Stroke line;
      for (int k = 0; k < 20; ++k) line.points.push_back(a + side * n + d * (k / 19.0));
      s.strokes.push_back(line);
    }
    s.strokes.push_back(ellipse(a, 10, 4, 32));
    s.strokes.push_back(ellipse(a + d, 8, 3, 32));
  }
  for (int joint = 0; joint < 20; ++joint) {
    s.strokes.push_back(ellipse(Eigen::Vector2d(100 + 300 * u(rng), 50 + 400 * u(rng)), 6, 6, 24));
  }
  return s;
}

void BM_Rasterize(benchmark::State& state) {
  RasterOptions options;
  options.size = static_cast<int>(state.range(0));
  options.antialias = state.range(1) ? Antialias::kExact : Antialias::kFast;
  Rasterizer rasterizer(options);
  const Sketch sketch = syntheticFigure();
  RasterImage image;
  for (auto _ : state) {
    rasterizer.rasterize(sketch, image);
    benchmark::DoNotOptimize(image.pixels.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Rasterize)->ArgNames({"size", "exact"})->ArgsProduct({{128, 160}, {0, 1}});

void BM_ReadSvg(benchmark::State& state) {
  const std::string svg = writeSvg(syntheticFigure());
  for (auto _ : state) benchmark::DoNotOptimize(readSvg(svg));
  state.SetBytesProcessed(state.iterations() * svg.size());
}
BENCHMARK(BM_ReadSvg);

void BM_WriteSvg(benchmark::State& state) {
  const Sketch sketch = syntheticFigure();
  for (auto _ : state) benchmark::DoNotOptimize(writeSvg(sketch));
}
BENCHMARK(BM_WriteSvg);

void BM_ReadSketchJson(benchmark::State& state) {
  const std::string json = writeSketchJson(syntheticFigure());
  for (auto _ : state) benchmark::DoNotOptimize(readSketchJson(json));
  state.SetBytesProcessed(state.iterations() * json.size());
}
BENCHMARK(BM_ReadSketchJson);

}  // namespace
}  // namespace mannequin::sketch
