// The training and inference code paths on a tiny network (CI does not
// train the real model): a few steps, a checkpoint, resume, save, load,
// interpret.
#include "mannequin/interpret/interpreter.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "mannequin/core/error.h"
#include "mannequin/interpret/training.h"
#include "mannequin/synth/sample.h"

namespace mannequin::interpret {
namespace {

namespace fs = std::filesystem;

TrainConfig tinyConfig(const fs::path& dir) {
  TrainConfig c;
  c.name = "tiny";
  c.steps = 4;
  c.batch = 4;
  c.warmup_steps = 1;
  c.checkpoint_every = 2;
  c.log_every = 1;
  c.threads = 1;
  c.run_dir = (dir / "run").string();
  c.model_out = (dir / "tiny.pt").string();
  c.network.raster_size = 64;
  c.network.widths = {8, 16, 24, 32};
  c.network.lifter_hidden = 64;
  return c;
}

class TinyModel : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("mannequin_interpret_test_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    std::ostringstream log;
    train(tinyConfig(dir_), false, log);
    log_ = log.str();
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static fs::path dir_;
  static std::string log_;
};
fs::path TinyModel::dir_;
std::string TinyModel::log_;

TEST_F(TinyModel, TrainingShowsProgressCheckpointsAndResumes) {
  EXPECT_NE(log_.find("step 4/4"), std::string::npos) << log_;
  EXPECT_NE(log_.find("samples/s"), std::string::npos);
  EXPECT_NE(log_.find("ETA"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir_ / "run" / "checkpoint.pt"));
  EXPECT_TRUE(fs::exists(dir_ / "run" / "curve.png"));
  EXPECT_TRUE(fs::exists(dir_ / "tiny.pt"));
  TrainConfig more = tinyConfig(dir_);
  more.steps = 6;
  more.model_out = (dir_ / "tiny6.pt").string();
  std::ostringstream log;
  const TrainSummary s = train(more, true, log);
  EXPECT_EQ(s.steps_done, 2);
  EXPECT_NE(log.str().find("resuming tiny at step 4"), std::string::npos) << log.str();
}

TEST_F(TinyModel, SameSeedSameWeights) {
  const fs::path other = dir_ / "again";
  TrainConfig c = tinyConfig(dir_);
  c.run_dir = (other / "run").string();
  c.model_out = (other / "tiny.pt").string();
  std::ostringstream log;
  train(c, false, log);
  InterpreterNet a = loadModel((dir_ / "tiny.pt").string()), b = loadModel(c.model_out);
  const auto pa = a->parameters(), pb = b->parameters();
  ASSERT_EQ(pa.size(), pb.size());
  for (size_t i = 0; i < pa.size(); ++i) EXPECT_TRUE(torch::allclose(pa[i], pb[i], 1e-5, 1e-6)) << i;
}

TEST_F(TinyModel, InterpretsASketchIntoAPoseWithinLimits) {
  Interpreter interpreter((dir_ / "tiny.pt").string());
  synth::SynthOptions o;
  synth::SampleGenerator g(o);
  const synth::SyntheticSample s = g.generate(0);
  const InterpretResult r = interpreter.interpret(s.drawn.rendered.sketch);
  EXPECT_TRUE(body::withinLimits(r.pose));
  EXPECT_TRUE(body::withinLimits(r.lifted));
  EXPECT_EQ(r.stroke_parts.size(), s.drawn.rendered.sketch.strokes.size());
  for (const Alternative& a : r.alternatives) EXPECT_TRUE(body::withinLimits(a.pose));
  const nlohmann::json j = resultToJson(r);
  EXPECT_EQ(j["frame"], "camera");
  ASSERT_EQ(j["joints"].size(), 24u);
  for (const auto& [name, joint] : j["joints"].items()) {
    EXPECT_EQ(joint["position"].size(), 3u) << name;
    EXPECT_EQ(joint["image"].size(), 2u) << name;
  }
  EXPECT_TRUE(j.contains("timing_ms"));
  // The same drawing scaled and moved reads the same (normalisation).
  sketch::Sketch moved = s.drawn.rendered.sketch;
  for (auto& st : moved.strokes) {
    for (auto& p : st.points) p = 0.1 * p + Eigen::Vector2d(700, 30);
  }
  const InterpretResult r2 = interpreter.interpret(moved);
  EXPECT_LT(body::maxRotationDifference(r.lifted, r2.lifted), 1e-3);
}

TEST_F(TinyModel, EmptyOrBrokenInputIsAClearError) {
  Interpreter interpreter((dir_ / "tiny.pt").string());
  sketch::Sketch empty;
  empty.width = empty.height = 100;
  EXPECT_THROW(interpreter.interpret(empty), InputError);
  EXPECT_THROW(Interpreter("/nonexistent/model.pt"), InputError);
  const fs::path junk = dir_ / "junk.pt";
  std::ofstream(junk) << "not a model";
  EXPECT_THROW(Interpreter(junk.string()), InputError);
}

TEST(TrainConfig, ReadsJsonAndRejectsMistakes) {
  const TrainConfig c = TrainConfig::fromJson(nlohmann::json::parse(R"({"steps": 10, "augment": "light"})"));
  EXPECT_EQ(c.steps, 10);
  EXPECT_EQ(c.augment, "light");
  EXPECT_THROW(TrainConfig::fromJson(nlohmann::json::parse(R"({"stepz": 10})")), InputError);
  EXPECT_THROW(TrainConfig::fromJson(nlohmann::json::parse(R"({"augment": "extreme"})")), InputError);
  EXPECT_THROW(TrainConfig::fromJson(nlohmann::json::parse(R"({"steps": "many"})")), InputError);
  EXPECT_THROW(TrainConfig::fromJson(nlohmann::json::parse(R"({"network": {"raster_size": 100}})")), InputError);
}

}  // namespace
}  // namespace mannequin::interpret
