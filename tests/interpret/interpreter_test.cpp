// The training and inference code paths on a tiny network (CI does not
// train the real model): a few steps, a checkpoint, resume, save, load,
// interpret.
#include "mannequin/interpret/interpreter.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>

#include "mannequin/core/error.h"
#include "mannequin/interpret/training.h"
#include "mannequin/poses/pose_library.h"
#include "mannequin/synth/pose_sampler.h"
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
  c.network.depth_signs = true;
  c.network.lifter_layers = 3;
  c.loss.heatmaps = 0.5;
  return c;
}

// The parameters of two models, compared pairwise.
bool sameWeights(InterpreterNet a, InterpreterNet b) {
  const auto pa = a->parameters(), pb = b->parameters();
  if (pa.size() != pb.size()) return false;
  for (size_t i = 0; i < pa.size(); ++i) {
    if (!torch::allclose(pa[i], pb[i], 1e-5, 1e-6)) return false;
  }
  return true;
}

double weightDistance(InterpreterNet a, InterpreterNet b) {
  double squared = 0;
  const auto pa = a->parameters(), pb = b->parameters();
  for (size_t i = 0; i < pa.size(); ++i) squared += (pa[i] - pb[i]).pow(2).sum().item<double>();
  return std::sqrt(squared);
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
  // A curve that cannot be written says so instead of going missing quietly.
  EXPECT_THROW(writeTrainingCurve((dir_ / "run" / "log.csv").string(), (dir_ / "no-such-folder" / "curve.png").string()),
               InputError);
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
  EXPECT_TRUE(sameWeights(loadModel((dir_ / "tiny.pt").string()), loadModel(c.model_out)));
}

TEST_F(TinyModel, WarmStartCopiesTheWeightsThatMatch) {
  // A model without the depth-sign head as the start: the encoder's weights
  // carry over, the lifter (whose input grew) starts fresh.
  TrainConfig before = tinyConfig(dir_ / "before");
  before.network.depth_signs = false;
  std::ostringstream log;
  train(before, false, log);
  TrainConfig after = tinyConfig(dir_ / "after");
  after.steps = 1;
  after.learning_rate = after.min_learning_rate = 1e-12;  // one step that changes nothing measurable
  after.init_from = before.model_out;
  train(after, false, log);
  EXPECT_NE(log.str().find("tensors copied"), std::string::npos) << log.str();
  InterpreterNet a = loadModel(before.model_out), b = loadModel(after.model_out);
  const auto pa = a->named_parameters(), pb = b->named_parameters();
  EXPECT_TRUE(torch::allclose(pa["stem.0.weight"], pb["stem.0.weight"], 1e-5, 1e-7));
  EXPECT_TRUE(torch::allclose(pa["heatmap_head.weight"], pb["heatmap_head.weight"], 1e-5, 1e-7));
  EXPECT_NE(pa["lifter.0.weight"].sizes(), pb["lifter.0.weight"].sizes());
  EXPECT_TRUE(b->config().depth_signs);
  TrainConfig missing = tinyConfig(dir_ / "missing");
  missing.init_from = (dir_ / "no-such-model.pt").string();
  EXPECT_THROW(train(missing, false, log), InputError);
  // Starting anew in a folder that holds a run would overwrite it.
  try {
    train(after, false, log);
    ADD_FAILURE() << "a second fresh run in the same folder was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--resume"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::exists(after.model_out));
}

TEST_F(TinyModel, WeightAveragesLeaveTheTrainingAsItWasAndSurviveAResume) {
  TrainConfig c = tinyConfig(dir_ / "averaged");
  c.ema_decays = {0.5, 0.9};
  c.ema_every = 1;
  std::ostringstream log;
  train(c, false, log);
  const fs::path run = c.run_dir;
  for (const char* name : {"final-raw.pt", "final-ema-0.5.pt", "final-ema-0.9.pt", "ema.pt"}) {
    EXPECT_TRUE(fs::exists(run / name)) << name << "\n" << log.str();
  }
  // The same seed without averages trained the same weights: averaging only watches.
  const InterpreterNet raw = loadModel((run / "final-raw.pt").string());
  EXPECT_TRUE(sameWeights(raw, loadModel((dir_ / "tiny.pt").string())));
  // model_out is the first average; the slower average stays nearer the start.
  const InterpreterNet fast = loadModel((run / "final-ema-0.5.pt").string());
  const InterpreterNet slow = loadModel((run / "final-ema-0.9.pt").string());
  EXPECT_TRUE(sameWeights(fast, loadModel(c.model_out)));
  EXPECT_GT(weightDistance(fast, raw), 0);
  EXPECT_GT(weightDistance(slow, raw), weightDistance(fast, raw));
  nlohmann::json metadata;
  loadModel((run / "final-ema-0.9.pt").string(), &metadata);
  EXPECT_DOUBLE_EQ(metadata.value("ema_decay", 0.0), 0.9);

  // Stopped at step 2 and resumed to 4, a run ends with the averages of an
  // unbroken one (a constant learning rate, so the schedule does not depend
  // on the length given).
  TrainConfig whole = c, part = c;
  for (TrainConfig* t : {&whole, &part}) {
    t->warmup_steps = 0;
    t->min_learning_rate = t->learning_rate;
  }
  whole.run_dir = (dir_ / "averaged-whole" / "run").string();
  whole.model_out = (dir_ / "averaged-whole" / "model.pt").string();
  part.run_dir = (dir_ / "averaged-part" / "run").string();
  part.model_out = (dir_ / "averaged-part" / "model.pt").string();
  train(whole, false, log);
  part.steps = 2;
  train(part, false, log);
  part.steps = 4;
  train(part, true, log);
  for (const char* name : {"final-raw.pt", "final-ema-0.5.pt", "final-ema-0.9.pt"}) {
    EXPECT_TRUE(sameWeights(loadModel((fs::path(whole.run_dir) / name).string()),
                            loadModel((fs::path(part.run_dir) / name).string())))
        << name;
  }
  TrainConfig bad = c;
  bad.ema_decays = {1.0};
  EXPECT_THROW(train(bad, false, log), InputError);
}

TEST_F(TinyModel, InterpretsFromSeveralThreadsAsFromOne) {
  Interpreter interpreter((dir_ / "tiny.pt").string());
  synth::SampleGenerator g{synth::SynthOptions{}};
  std::vector<sketch::Sketch> sketches;
  for (int i = 0; i < 6; ++i) sketches.push_back(g.generate(10 + i).drawn.rendered.sketch);
  std::vector<InterpretResult> alone;
  for (const auto& s : sketches) alone.push_back(interpreter.interpret(s));
  std::vector<InterpretResult> together(sketches.size());
  std::vector<std::thread> threads;
  for (int t = 0; t < 3; ++t) {
    threads.emplace_back([&, t] {
      for (size_t i = t; i < sketches.size(); i += 3) together[i] = interpreter.interpret(sketches[i]);
    });
  }
  for (auto& th : threads) th.join();
  for (size_t i = 0; i < sketches.size(); ++i) {
    EXPECT_LT(body::maxRotationDifference(alone[i].pose, together[i].pose), 1e-6) << i;
    EXPECT_LT((alone[i].detected[body::kLeftWrist] - together[i].detected[body::kLeftWrist]).norm(), 1e-6) << i;
  }
}

// A joint lifter can join a trained network (0 network steps from
// init_from): the network stays as it was, the lifter rides in the model
// file, a resumed run reuses it, and its blend moves the fitted depth while
// the mannequin stays on the drawing.
TEST_F(TinyModel, AJointLifterJoinsATrainedNetworkAndMovesTheFittedDepth) {
  TrainConfig c = tinyConfig(dir_);
  c.steps = 0;
  c.init_from = (dir_ / "tiny.pt").string();
  c.run_dir = (dir_ / "lifter-run").string();
  c.model_out = (dir_ / "tiny-lifter.pt").string();
  c.joint_lifter.epochs = 1;
  c.joint_lifter.samples = 2048;
  c.joint_lifter.batch = 256;
  c.joint_lifter.hidden = 64;
  c.joint_lifter.layers = 2;
  c.joint_lifter.log_every = 4;
  std::ostringstream log;
  train(c, false, log);
  EXPECT_NE(log.str().find("joint lifter: step 8/8"), std::string::npos) << log.str();
  EXPECT_TRUE(sameWeights(loadModel(c.model_out), loadModel(c.init_from)));
  nlohmann::json meta;
  loadModel(c.model_out, &meta);
  EXPECT_EQ(meta["init_from"]["name"], "tiny");
  EXPECT_TRUE(loadJointLifter(c.model_out));
  EXPECT_FALSE(loadJointLifter(c.init_from));
  std::ostringstream again;
  train(c, true, again);
  EXPECT_NE(again.str().find("trained before"), std::string::npos) << again.str();
  EXPECT_THROW(train(c, false, again), InputError) << "a fresh start would overwrite the trained lifter";
  // Without init_from, 0 steps would save an untrained network: refused.
  TrainConfig untrained = c;
  untrained.init_from.clear();
  EXPECT_THROW(train(untrained, false, again), InputError);

  synth::SampleGenerator g{synth::SynthOptions{}};
  const sketch::Sketch drawn = g.generate(3).drawn.rendered.sketch;
  InterpretOptions off, full;
  off.joint_depth_blend = 0;
  full.joint_depth_blend = 1;
  const InterpretResult plain = Interpreter((dir_ / "tiny.pt").string()).interpret(drawn);
  Interpreter with_lifter(c.model_out);
  const InterpretResult a = with_lifter.interpret(drawn, off), b = with_lifter.interpret(drawn, full);
  const body::Skeleton skeleton = body::Skeleton::fromShape(a.shape);
  const body::JointPositions pa = body::forwardKinematics(skeleton, a.pose).position,
                             pb = body::forwardKinematics(skeleton, b.pose).position,
                             pp = body::forwardKinematics(skeleton, plain.pose).position;
  double depth_moved = 0, image_moved = 0, extent = 0;
  for (int j = 0; j < body::kJointCount; ++j) {
    EXPECT_LT((pa[j] - pp[j]).norm(), 1e-9) << "blend 0 answers as the model without a lifter";
    depth_moved = std::max(depth_moved, std::abs(pb[j].z() - pa[j].z()));
    image_moved += (b.project(pb[j]) - a.project(pa[j])).norm() / body::kJointCount;
    extent = std::max(extent, (a.project(pa[j]) - a.project(pa[body::kPelvis])).norm());
  }
  EXPECT_TRUE(body::withinLimits(b.pose));
  EXPECT_GT(depth_moved, 0.005) << "metres";
  EXPECT_LT(image_moved, 0.25 * extent) << "pixels: the mannequin stays on the drawing";
}

// A back view and a front view of the same figure draw the same lines, so
// the turned-around reading is always offered: each of its joints lands on
// the mirror joint's image point, with the depth reversed.
TEST_F(TinyModel, OffersTheFigureFacingTheOtherWayAsAnAlternative) {
  Interpreter interpreter((dir_ / "tiny.pt").string());
  synth::SampleGenerator g{synth::SynthOptions{}};
  const InterpretResult r = interpreter.interpret(g.generate(3).drawn.rendered.sketch);
  const auto flip = std::find_if(r.alternatives.begin(), r.alternatives.end(),
                                 [](const Alternative& a) { return a.description.find("whole figure") != std::string::npos; });
  ASSERT_NE(flip, r.alternatives.end());
  EXPECT_LE(r.alternatives.size(), size_t(InterpretOptions{}.max_alternatives));
  EXPECT_TRUE(body::withinLimits(flip->pose));
  EXPECT_GT(flip->score, 0.0);
  EXPECT_LE(flip->score, 1.0);
  const body::Skeleton skeleton = body::Skeleton::fromShape(r.shape);
  const body::JointPositions main = body::forwardKinematics(skeleton, r.pose).position;
  const body::JointPositions turned = body::forwardKinematics(skeleton, flip->pose).position;
  const bool faces_viewer = (body::forwardKinematics(skeleton, r.pose).rotation[body::kPelvis] * Eigen::Vector3d::UnitZ()).z() >= 0;
  EXPECT_NE(flip->description.find(faces_viewer ? "away" : "facing the viewer"), std::string::npos) << flip->description;
  for (int j = 0; j < body::kJointCount; ++j) {
    const Eigen::Vector3d& m = main[body::mirroredJoint(j)];
    EXPECT_LT((r.project(turned[j]) - r.project(m)).norm(), 1e-6) << body::jointName(j);
    EXPECT_NEAR(turned[j].z(), -m.z(), 1e-9) << body::jointName(j);
  }
  InterpretOptions none;
  none.max_alternatives = 0;
  EXPECT_TRUE(interpreter.interpret(g.generate(3).drawn.rendered.sketch, none).alternatives.empty());
}

// Reading the sketch and its mirror image and averaging the two makes the
// interpreter even-handed: a drawing mirrored left to right reads as the
// mirrored figure, whatever the weights (here a barely trained network,
// which alone is far from symmetric).
TEST_F(TinyModel, AMirroredDrawingReadsAsTheMirroredFigure) {
  Interpreter interpreter((dir_ / "tiny.pt").string());
  synth::SampleGenerator g{synth::SynthOptions{}};
  const sketch::Sketch drawn = g.generate(5).drawn.rendered.sketch;
  sketch::Sketch mirrored = drawn;
  const double axis = 800;  // x -> axis - x
  for (auto& st : mirrored.strokes) {
    for (auto& p : st.points) p.x() = axis - p.x();
  }
  InterpretOptions lifted_only;
  lifted_only.fit = false;
  lifted_only.max_alternatives = 0;
  // The symmetry is the average's. This barely trained network's heatmaps
  // are near flat, so where each one peaks is decided by rounding: read
  // the joints over the whole map here.
  lifted_only.peak_window_cells = 0;
  const InterpretResult a = interpreter.interpret(drawn, lifted_only), b = interpreter.interpret(mirrored, lifted_only);
  for (int j = 0; j < body::kJointCount; ++j) {
    const int k = body::mirroredJoint(j);
    const Eigen::Vector2d expected(axis - a.detected[k].x(), a.detected[k].y());
    EXPECT_LT((b.detected[j] - expected).norm(), 0.5) << body::jointName(j);
    if (j > 0) {
      EXPECT_NEAR(b.toward_viewer[j], a.toward_viewer[k], 0.01) << body::jointName(j);
    }
  }
  EXPECT_LT(body::maxRotationDifference(b.lifted, body::mirrorPose(a.lifted)), 0.02);
  // One reading alone has no such symmetry.
  InterpretOptions single = lifted_only;
  single.mirror_average = false;
  const InterpretResult c = interpreter.interpret(drawn, single), d = interpreter.interpret(mirrored, single);
  EXPECT_GT(body::maxRotationDifference(d.lifted, body::mirrorPose(c.lifted)), 0.02);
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
  ASSERT_EQ(j["toward_viewer"].size(), 23u);
  for (int k = 1; k < body::kJointCount; ++k) {
    EXPECT_GE(r.toward_viewer[k], 0.0);
    EXPECT_LE(r.toward_viewer[k], 1.0);
  }
  // The same drawing scaled and moved reads the same (normalisation).
  sketch::Sketch moved = s.drawn.rendered.sketch;
  for (auto& st : moved.strokes) {
    for (auto& p : st.points) p = 0.1 * p + Eigen::Vector2d(700, 30);
  }
  const InterpretResult r2 = interpreter.interpret(moved);
  EXPECT_LT(body::maxRotationDifference(r.lifted, r2.lifted), 1e-3);
}

// A model with heatmaps at S / 2 trains (its masks at S / 4), saves, loads
// and reads a sketch onto the drawing like any other.
TEST_F(TinyModel, AStrideTwoModelTrainsAndReadsTheSketch) {
  TrainConfig c = tinyConfig(dir_ / "stride2");
  c.network.heatmap_stride = 2;
  std::ostringstream log;
  train(c, false, log);
  EXPECT_NE(log.str().find("step 4/4"), std::string::npos) << log.str();
  Interpreter interpreter(c.model_out);
  EXPECT_EQ(interpreter.metadata()["network"]["heatmap_stride"], 2);
  synth::SampleGenerator g{synth::SynthOptions{}};
  const synth::SyntheticSample s = g.generate(0);
  const InterpretResult r = interpreter.interpret(s.drawn.rendered.sketch);
  EXPECT_TRUE(body::withinLimits(r.pose));
  const Eigen::AlignedBox2d box = sketch::visibleBoundingBox(s.drawn.rendered.sketch);
  for (int j = 0; j < body::kJointCount; ++j) {
    EXPECT_TRUE(box.exteriorDistance(r.detected[j]) < 0.1 * box.sizes().maxCoeff()) << body::jointName(j);
  }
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

// Model files hold float16 weights: about half the bytes of float32, and
// the network reads a raster as it did before saving. Files of float32
// weights (the models before interpreter-v7) still load, exactly.
TEST_F(TinyModel, ModelFilesHoldHalfPrecisionWeightsAndOlderFilesStillLoad) {
  torch::manual_seed(3);
  InterpreterNet net(tinyConfig(dir_).network);
  net->eval();
  const fs::path half = dir_ / "half.pt", full = dir_ / "full.pt";
  saveModel(half.string(), net, nlohmann::json::object());
  // The network's float32 tensors and the given metadata, as saveModel wrote
  // them before float16.
  auto saveFloat32 = [&](const nlohmann::json& meta, const fs::path& path) {
    torch::serialize::OutputArchive archive;
    net->save(archive);
    archive.write("metadata", c10::IValue(meta.dump()));
    archive.save_to(path.string());
  };
  saveFloat32({{"network", net->config().toJson()}, {"format", "mannequin-interpreter/1"}}, full);
  EXPECT_LT(fs::file_size(half), 0.6 * fs::file_size(full));

  nlohmann::json meta;
  InterpreterNet from_half = loadModel(half.string(), &meta), from_full = loadModel(full.string());
  EXPECT_EQ(meta.value("weights", ""), "float16");
  const auto original = net->named_parameters(), exact = from_full->named_parameters();
  const auto rounded = from_half->named_parameters();
  for (const auto& item : original) {
    EXPECT_EQ(rounded[item.key()].dtype(), torch::kFloat) << item.key();
    EXPECT_TRUE(torch::equal(exact[item.key()], item.value())) << item.key();
    EXPECT_TRUE(torch::allclose(rounded[item.key()], item.value(), 1e-3, 1e-5)) << item.key();
  }
  torch::NoGradGuard no_grad;
  const torch::Tensor raster = torch::rand({2, 1, 64, 64});
  const NetworkOutput a = net->forward(raster), b = from_half->forward(raster);
  EXPECT_LT((a.joints - b.joints).abs().max().item<float>(), 2e-3f);  // of the [-1, 1] image
  EXPECT_LT((a.rotations6d - b.rotations6d).abs().max().item<float>(), 1e-2f);

  meta["weights"] = "int8";  // a format of a later program
  saveFloat32(meta, full);
  try {
    loadModel(full.string());
    ADD_FAILURE() << "a model of unknown weights loaded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("int8"), std::string::npos) << e.what();
  }
}

TEST_F(TinyModel, EarlySmallRastersTrainOneNetworkForTheFinalSize) {
  // Two steps at 64 px, then two at 80: the saved model reads 80 px rasters.
  TrainConfig c = tinyConfig(dir_ / "resized");
  c.network.raster_size = 80;
  c.early_raster_size = 64;
  c.early_raster_steps = 2;
  std::ostringstream log;
  train(c, false, log);
  EXPECT_NE(log.str().find("rasters of 64 px until step 2, then 80 px"), std::string::npos) << log.str();
  EXPECT_NE(log.str().find("step 2: rasters now 80 px"), std::string::npos) << log.str();
  InterpreterNet resized = loadModel(c.model_out);
  EXPECT_EQ(resized->config().raster_size, 80);
  const NetworkOutput out = resized->forward(torch::rand({1, 1, 80, 80}));
  EXPECT_EQ(out.heatmap_logits.size(2), 20);
  EXPECT_TRUE(torch::isfinite(out.rotations6d).all().item<bool>());

  // The early steps saw other rasters than an 80 px run's.
  TrainConfig plain = c;
  plain.early_raster_steps = 0;
  plain.run_dir = (dir_ / "resized-plain" / "run").string();
  plain.model_out = (dir_ / "resized-plain" / "model.pt").string();
  train(plain, false, log);
  EXPECT_GT(weightDistance(resized, loadModel(plain.model_out)), 0);

  // Stopped inside the early steps and resumed, it ends as the unbroken run.
  TrainConfig part = c;
  part.run_dir = (dir_ / "resized-part" / "run").string();
  part.model_out = (dir_ / "resized-part" / "model.pt").string();
  part.steps = 1;
  part.early_raster_steps = 1;
  TrainConfig whole = c;
  for (TrainConfig* t : {&whole, &part}) {
    t->min_learning_rate = t->learning_rate;  // a schedule that does not depend on the length given
    t->warmup_steps = 0;
  }
  whole.run_dir = (dir_ / "resized-whole" / "run").string();
  whole.model_out = (dir_ / "resized-whole" / "model.pt").string();
  train(whole, false, log);
  train(part, false, log);
  part.steps = 4;
  part.early_raster_steps = 2;
  train(part, true, log);
  EXPECT_TRUE(sameWeights(loadModel(whole.model_out), loadModel(part.model_out)));

  TrainConfig bad = c;
  bad.early_raster_size = 100;
  EXPECT_THROW(train(bad, false, log), InputError);
  bad.early_raster_steps = 0;  // refused even while off, not only once switched on
  EXPECT_THROW(train(bad, false, log), InputError);
  bad = c;
  bad.early_raster_steps = c.steps + 1;
  EXPECT_THROW(train(bad, false, log), InputError);
}

TEST(TrainConfig, ReadsJsonAndRejectsMistakes) {
  const TrainConfig c = TrainConfig::fromJson(nlohmann::json::parse(R"({"steps": 10, "augment": "light"})"));
  EXPECT_EQ(c.steps, 10);
  EXPECT_EQ(c.augment, "light");
  EXPECT_THROW(TrainConfig::fromJson(nlohmann::json::parse(R"({"stepz": 10})")), InputError);
  EXPECT_THROW(TrainConfig::fromJson(nlohmann::json::parse(R"({"augment": "extreme"})")), InputError);
  EXPECT_THROW(TrainConfig::fromJson(nlohmann::json::parse(R"({"steps": "many"})")), InputError);
  // Each mistake is named, so the person can find it in the file.
  auto errorOf = [](const char* text) {
    try {
      TrainConfig::fromJson(nlohmann::json::parse(text));
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(errorOf(R"({"steps": "many"})").find("\"steps\" has the wrong type"), std::string::npos);
  EXPECT_NE(errorOf(R"({"loss": {"masks": [1]}})").find("\"masks\" has the wrong type"), std::string::npos);
  EXPECT_NE(errorOf(R"({"network": {"widths": "wide"}})").find("\"widths\" has the wrong type"), std::string::npos);
  EXPECT_NE(errorOf(R"({"network": {"raster": 96}})").find("unknown field \"raster\""), std::string::npos);
  EXPECT_THROW(TrainConfig::fromJson(nlohmann::json::parse(R"({"network": {"raster_size": 100}})")), InputError);
  EXPECT_THROW(TrainConfig::fromJson(nlohmann::json::parse(R"({"loss": {"joints4d": 1}})")), InputError);
  EXPECT_NE(errorOf(R"({"camera_front_share": 0.7, "camera_three_quarter_share": 0.5})").find("add up to at most 1"),
            std::string::npos);
  EXPECT_NE(errorOf(R"({"shape_sigma": 0.3})").find("shape_sigma must be in [0, 0.1]"), std::string::npos);
  EXPECT_NE(errorOf(R"({"core_pose_weight": -1})").find("core_pose_weight must be in (0, 100]"), std::string::npos);
  const TrainConfig weighted = TrainConfig::fromJson(nlohmann::json::parse(R"({"core_pose_weight": 2.5})"));
  EXPECT_EQ(trainingSynthOptions(TrainConfig::fromJson(weighted.toJson()), 0).poses.core_pose_weight, 2.5);
}

// A config that names its key poses keeps drawing from them when poses are
// added to the library (key_pose_set "all" would take the new ones in), and
// a misspelt name is refused with the name in the error.
TEST(TrainConfig, KeyPosesPinTheLibraryItTrainsOn) {
  const TrainConfig pinned = TrainConfig::fromJson(
      nlohmann::json::parse(R"({"key_pose_set": "all", "key_poses": ["archery_draw", "t_pose", "seiza"],
                                "held_out_poses": ["seiza"]})"));
  EXPECT_EQ(TrainConfig::fromJson(pinned.toJson()).key_poses, pinned.key_poses);
  std::vector<std::string> drawn;
  for (const poses::KeyPose* k : synth::keyPoseChoices(trainingSynthOptions(pinned, 0).poses)) {
    drawn.push_back(k->name);
  }
  EXPECT_EQ(drawn, (std::vector<std::string>{"archery_draw", "t_pose"}));
  try {
    TrainConfig::fromJson(nlohmann::json::parse(R"({"key_poses": ["t_pose", "t_pse"]})"));
    ADD_FAILURE() << "a misspelt key pose was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown key pose \"t_pse\""), std::string::npos) << e.what();
  }
}

// Every shipped config reads, and each that trains on extended poses names
// them, so that it reproduces its model after the library grows.
TEST(TrainConfig, ShippedConfigsReadAndPinTheirExtendedPoses) {
  int read = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(MANNEQUIN_SOURCE_DIR) / "models" / "configs")) {
    std::ifstream in(entry.path());
    const TrainConfig c = TrainConfig::fromJson(nlohmann::json::parse(in));
    ++read;
    if (c.key_pose_set == "all") {
      EXPECT_FALSE(c.key_poses.empty()) << entry.path();
    }
  }
  EXPECT_GE(read, 20);
}

// The shape spread reaches the training bodies (and the joint lifter's,
// which are drawn from the same options): a wider spread gives arms whose
// lengths differ more from figure to figure.
TEST(TrainConfig, ShapeSigmaDecidesHowMuchTheTrainingBodiesVary) {
  auto armLengthSpread = [](const TrainConfig& c) {
    const synth::SynthOptions o = trainingSynthOptions(c, 5);
    std::mt19937_64 rng(5);
    double sum = 0, sum_sq = 0;
    const int n = 400;
    for (int i = 0; i < n; ++i) {
      const double a = synth::samplePose(o.poses, rng).shape.arm_length;
      sum += a, sum_sq += a * a;
    }
    return std::sqrt(sum_sq / n - (sum / n) * (sum / n));
  };
  TrainConfig usual, wider;
  wider.shape_sigma = 0.06;
  EXPECT_NEAR(armLengthSpread(usual), 0.025, 0.006);
  EXPECT_GT(armLengthSpread(wider), 0.045);
}

// The camera shares reach the training data (and the joint lifter's and
// eval --style training's cameras with it): with fewer front and
// three-quarter views, more figures are seen from behind.
TEST(TrainConfig, CameraSharesDecideHowManyBackViewsTrainingSees) {
  auto backViewShare = [](const TrainConfig& c) {
    const synth::SynthOptions o = trainingSynthOptions(c, 5);
    std::mt19937_64 rng(5);
    int back = 0;
    const int n = 4000;
    for (int i = 0; i < n; ++i) back += std::abs(synth::sampleCamera(o.cameras, rng).azimuth_deg) > 115;
    return double(back) / n;
  };
  TrainConfig defaults, more_backs;
  more_backs.camera_front_share = 0.3;
  more_backs.camera_three_quarter_share = 0.2;
  const double usual = backViewShare(defaults), more = backViewShare(more_backs);
  EXPECT_NEAR(usual, 0.20 * 130.0 / 360.0, 0.02);
  EXPECT_NEAR(more, 0.50 * 130.0 / 360.0, 0.03);
}

TEST(HeatmapLoss, IsLeastForAGaussianOnTheTrueJointAndGrowsWithTheMiss) {
  const int H = 16;
  const torch::Tensor truth = torch::tensor({{0.1f, -0.3f}, {-0.6f, 0.5f}}).unsqueeze(0);  // [1, 2, 2]
  const torch::Tensor grid = (torch::arange(H).to(torch::kFloat) + 0.5) / H * 2 - 1;
  // Logits of a Gaussian of one cell's sigma at each point: [1, 2, H, H].
  auto gaussianAt = [&](const torch::Tensor& points) {
    const double sigma = 2.0 / H;
    const torch::Tensor dx = grid.view({1, 1, 1, H}) - points.select(2, 0).view({1, 2, 1, 1});
    const torch::Tensor dy = grid.view({1, 1, H, 1}) - points.select(2, 1).view({1, 2, 1, 1});
    return -(dx.pow(2) + dy.pow(2)) / (2 * sigma * sigma);
  };
  const double exact = heatmapDivergence(gaussianAt(truth), truth).item<double>();
  const double near = heatmapDivergence(gaussianAt(truth + 0.1), truth).item<double>();
  const double far = heatmapDivergence(gaussianAt(truth + 0.5), truth).item<double>();
  EXPECT_NEAR(exact, 0.0, 1e-4);
  EXPECT_GT(near, 0.05);
  EXPECT_GT(far, 4 * near);
  // A heatmap split between the joint and a wrong place (a left/right swap)
  // costs more than one on the joint, though its soft-argmax may agree.
  const torch::Tensor split = torch::logsumexp(torch::stack({gaussianAt(truth), gaussianAt(-truth)}), 0);
  EXPECT_GT(heatmapDivergence(split, truth).item<double>(), 0.5);
}

TEST(TrainConfig, JsonRoundTripKeepsEveryField) {
  TrainConfig c;
  c.name = "round trip";
  c.seed = 123456789012ull;
  c.steps = 77;
  c.severity = 1.5;
  c.two_piece_torso = false;
  c.camera_front_share = 0.25;
  c.camera_three_quarter_share = 0.5;
  c.shape_sigma = 0.07;
  c.init_from = "runs/x/model.pt";
  c.ema_decays = {0.999, 0.9995};
  c.ema_every = 3;
  c.early_raster_size = 112;
  c.early_raster_steps = 40;
  c.loss.depth_signs = 0.25;
  c.loss.joints3d = 7;
  c.loss.heatmaps = 0.3;
  c.network.depth_signs = true;
  c.network.lifter_input = "proxies";
  const TrainConfig back = TrainConfig::fromJson(c.toJson());
  EXPECT_EQ(back.toJson(), c.toJson());
  EXPECT_EQ(back.seed, c.seed);
  EXPECT_EQ(back.init_from, c.init_from);
  EXPECT_EQ(back.ema_decays, c.ema_decays);
  EXPECT_EQ(back.ema_every, 3);
  EXPECT_EQ(back.early_raster_size, 112);
  EXPECT_EQ(back.early_raster_steps, 40);
  EXPECT_DOUBLE_EQ(back.loss.depth_signs, 0.25);
  EXPECT_DOUBLE_EQ(back.loss.heatmaps, 0.3);
  EXPECT_TRUE(back.network.depth_signs);
  EXPECT_FALSE(back.two_piece_torso);
  EXPECT_DOUBLE_EQ(back.camera_front_share, 0.25);
  EXPECT_DOUBLE_EQ(back.camera_three_quarter_share, 0.5);
  EXPECT_DOUBLE_EQ(back.shape_sigma, 0.07);
}

}  // namespace
}  // namespace mannequin::interpret
