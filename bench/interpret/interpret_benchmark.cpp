// Latency budget (docs/benchmarks.md): interpreting one sketch -- parse the
// SVG, normalise, rasterise, run the networks, fit -- median under 25 ms on
// this machine with the model loaded once. One torch thread (the server
// runs two requests at once, one thread each) and two (one sketch using
// both cores, as `mannequin infer` could).
#include <benchmark/benchmark.h>

#include "mannequin/interpret/interpreter.h"
#include "mannequin/sketch/svg.h"
#include "mannequin/synth/sample.h"

namespace mannequin::interpret {
namespace {

void BM_InterpretSketch(benchmark::State& state) {
  Interpreter interpreter(std::string(MANNEQUIN_SOURCE_DIR) + "/models/interpreter.pt", int(state.range(0)));
  synth::SynthOptions o;
  synth::SampleGenerator g(o);
  std::vector<std::string> svgs;
  for (int i = 0; i < 16; ++i) svgs.push_back(sketch::writeSvg(g.generate(i).drawn.rendered.sketch));
  size_t i = 0;
  for (auto _ : state) {
    const sketch::Sketch sk = sketch::readSvg(svgs[i++ % svgs.size()]);
    benchmark::DoNotOptimize(interpreter.interpret(sk));
  }
}
BENCHMARK(BM_InterpretSketch)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(3.0)
    ->ComputeStatistics("median",
                        [](const std::vector<double>& v) {
                          std::vector<double> s = v;
                          std::sort(s.begin(), s.end());
                          return s[s.size() / 2];
                        })
    ->Repetitions(5);

}  // namespace
}  // namespace mannequin::interpret
