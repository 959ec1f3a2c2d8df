// Where a training step's time goes (docs/benchmarks.md, "Training"):
// one batch of 32 synthetic sketches made (as the background thread does),
// the network's forward pass with gradients, and forward + backward, with
// the two threads training uses. The network's shape and the data options
// are the shipped model's (models/interpreter.pt); its weights are not needed.
// The network runs with its trunk in float32 (/bfloat16:0) and in bfloat16
// (/bfloat16:1; on CPUs without AVX512-BF16 both are float32), and, with a
// bfloat16 trunk, with its heatmaps at S/4 (/heatmap_stride:4, as shipped)
// and at S/2 (/heatmap_stride:2: what a finer 2D reading costs a step).
#include <benchmark/benchmark.h>

#include <cstring>

#include "mannequin/interpret/network.h"
#include "mannequin/interpret/training.h"
#include "mannequin/synth/sample.h"

namespace mannequin::interpret {
namespace {

constexpr int kBatch = 32;

// The shipped model's training config (its metadata): network shape,
// augmentation, hidden lines, as the last stage trained it.
TrainConfig shippedTrainConfig() {
  nlohmann::json metadata;
  loadModel(std::string(MANNEQUIN_SOURCE_DIR) + "/models/interpreter.pt", &metadata);
  return TrainConfig::fromJson(metadata.at("train_config"));
}

torch::Tensor syntheticBatch(const TrainConfig& config) {
  synth::SampleGenerator g(trainingSynthOptions(config, config.seed));
  const int S = config.network.raster_size;
  torch::Tensor batch = torch::zeros({kBatch, 1, S, S});
  for (int i = 0; i < kBatch; ++i) {
    const synth::SyntheticSample s = g.generate(std::uint64_t(i));
    if (!s.raster.pixels.empty()) std::memcpy(batch[i].data_ptr<float>(), s.raster.pixels.data(), sizeof(float) * S * S);
  }
  return batch;
}

// A loss touching every head, so backward runs through all of the network.
torch::Tensor everyHead(const NetworkOutput& out) {
  torch::Tensor loss = out.heatmap_logits.mean() + out.mask_logits.mean() + out.rotations6d.mean() + out.shape.mean() +
                       out.joints.mean();
  if (out.depth_sign_logits.defined()) loss = loss + out.depth_sign_logits.mean();
  return loss;
}

void countSamples(benchmark::State& state) {
  state.counters["samples/s"] = benchmark::Counter(double(kBatch) * state.iterations(), benchmark::Counter::kIsRate);
}

void BM_SynthesizeBatch(benchmark::State& state) {
  const TrainConfig config = shippedTrainConfig();
  synth::SampleGenerator g(trainingSynthOptions(config, config.seed));
  std::uint64_t index = 0;
  for (auto _ : state) {
    for (int i = 0; i < kBatch; ++i) benchmark::DoNotOptimize(g.generate(index++));
  }
  countSamples(state);
}

// The shipped network's shape, freshly initialised, in training mode, and a
// batch to run it on, with the threads training uses. The benchmark's
// argument picks the trunk's precision: 0 float32, 1 bfloat16.
TrainConfig withPrecision(TrainConfig config, int64_t bfloat16) {
  config.network.precision = bfloat16 ? "bfloat16" : "float32";
  return config;
}
struct NetworkAndBatch {
  explicit NetworkAndBatch(const benchmark::State& state)
      : NetworkAndBatch(withPrecision(shippedTrainConfig(), state.range(0))) {}
  explicit NetworkAndBatch(const TrainConfig& c) : config(c), net(config.network), batch(syntheticBatch(config)) {
    torch::set_num_threads(2);
    net->train();
  }
  TrainConfig config;
  InterpreterNet net;
  torch::Tensor batch;
};

void BM_Forward(benchmark::State& state) {
  NetworkAndBatch run(state);
  for (auto _ : state) benchmark::DoNotOptimize(everyHead(run.net->forward(run.batch)).item<float>());
  countSamples(state);
}

// Forward and backward of the batch, once per iteration.
void forwardBackward(benchmark::State& state, NetworkAndBatch& run) {
  for (auto _ : state) {
    run.net->zero_grad();
    everyHead(run.net->forward(run.batch)).backward();
  }
  countSamples(state);
}

void BM_ForwardBackward(benchmark::State& state) {
  NetworkAndBatch run(state);
  forwardBackward(state, run);
}

// The argument is the heatmap stride; the trunk in bfloat16.
void BM_ForwardBackwardAtHeatmapStride(benchmark::State& state) {
  TrainConfig config = withPrecision(shippedTrainConfig(), 1);
  config.network.heatmap_stride = int(state.range(0));
  NetworkAndBatch run(config);
  forwardBackward(state, run);
}

BENCHMARK(BM_SynthesizeBatch)->Unit(benchmark::kMillisecond)->MinTime(3.0)->UseRealTime();
BENCHMARK(BM_Forward)->ArgName("bfloat16")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->MinTime(3.0)->UseRealTime();
BENCHMARK(BM_ForwardBackward)->ArgName("bfloat16")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->MinTime(5.0)->UseRealTime();
BENCHMARK(BM_ForwardBackwardAtHeatmapStride)
    ->ArgName("heatmap_stride")
    ->Arg(4)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(5.0)
    ->UseRealTime();

}  // namespace
}  // namespace mannequin::interpret
