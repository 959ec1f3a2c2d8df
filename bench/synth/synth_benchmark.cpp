// Synthesis budgets (docs/benchmarks.md): vector sketches with labels at
// least 1,000 per second per core; with raster and part masks at least 500.
#include <benchmark/benchmark.h>

#include "mannequin/synth/sample.h"

namespace mannequin::synth {
namespace {

void BM_VectorSketchWithLabels(benchmark::State& state) {
  SynthOptions o;
  SampleGenerator g(o);
  std::uint64_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(g.generate(i++));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_VectorSketchWithLabels)->Unit(benchmark::kMillisecond);

void BM_SketchWithRasterAndMasks(benchmark::State& state) {
  SynthOptions o;
  o.raster = true;
  o.raster_options.size = int(state.range(0));
  SampleGenerator g(o);
  std::uint64_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(g.generate(i++));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SketchWithRasterAndMasks)->Arg(128)->Arg(160)->Unit(benchmark::kMillisecond);

void BM_PoseSampler(benchmark::State& state) {
  std::mt19937_64 rng(1);
  PoseSamplerOptions o;
  for (auto _ : state) benchmark::DoNotOptimize(samplePose(o, rng));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PoseSampler)->Unit(benchmark::kMicrosecond);

void BM_RenderOnly(benchmark::State& state) {
  const body::BodyShape shape;
  const body::PrimitiveBody primitives = body::buildPrimitiveBody(shape);
  const body::Skeleton skeleton = body::Skeleton::fromShape(shape);
  std::mt19937_64 rng(2);
  const SampledBody b = samplePose(PoseSamplerOptions{}, rng);
  const PosedBody posed(primitives, skeleton, b.pose);
  const OrthoCamera cam = OrthoCamera::fromAngles(30, 10, 0, 300, {256, 400});
  for (auto _ : state) benchmark::DoNotOptimize(renderSketch(posed, cam));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RenderOnly)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace mannequin::synth
