// The pose refiner: its frame, its config, that a short training on a
// model's answers corrects them, that it travels inside the model file,
// and that the interpreter solves the pose again to its joints.
#include "mannequin/interpret/pose_refiner.h"

#include <cmath>
#include <filesystem>
#include <sstream>

#include <gtest/gtest.h>

#include "mannequin/body/forward_kinematics.h"
#include "mannequin/body/joint_limits.h"
#include "mannequin/core/error.h"
#include "mannequin/interpret/training.h"
#include "mannequin/synth/pose_sampler.h"

namespace mannequin::interpret {
namespace {

namespace fs = std::filesystem;
constexpr int J = body::kJointCount;

// An answer as the interpreter gives one: a sampled pose, its lifted
// reading a little off, detections on its image points.
InterpretResult someAnswer(double scale, const Eigen::Vector2d& offset) {
  std::mt19937_64 rng(4);
  const synth::SampledBody sampled = synth::samplePose(synth::PoseSamplerOptions{}, rng);
  InterpretResult a;
  a.pose = sampled.pose;
  a.pose.translation.setZero();
  a.lifted = a.pose;
  a.lifted.rotation[body::kLeftElbow] = Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitY()));
  a.shape = sampled.shape;
  a.scale = scale;
  a.offset = offset;
  const body::JointPositions p = body::forwardKinematics(body::Skeleton::fromShape(a.shape), a.pose).position;
  for (int j = 0; j < J; ++j) {
    a.detected[j] = a.project(p[j]) + Eigen::Vector2d(0.01 * j, -0.02 * j) * scale;
    a.confidence[j] = 0.5 + 0.02 * j;
    a.toward_viewer[j] = 0.3;
  }
  return a;
}

TEST(RefinerInput, DoesNotSeeTheInputsPixelsOnlyTheFigure) {
  const RefinerInput small = refinerInput(someAnswer(200, {40, 60})), big = refinerInput(someAnswer(900, {512, 300}));
  for (int k = 0; k < kRefinerInputs; ++k) EXPECT_NEAR(small.features[k], big.features[k], 1e-5) << "feature " << k;
  // The first 72 are the fitted joints as a target reads them: pelvis at
  // the origin, unit 2D radius.
  const InterpretResult a = someAnswer(200, {40, 60});
  const auto target = refinerTarget(body::forwardKinematics(body::Skeleton::fromShape(a.shape), a.pose).position);
  double squared_radius = 0;
  for (int j = 0; j < J; ++j) {
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(small.features[3 * j + k], target[3 * j + k], 1e-5);
    squared_radius += target[3 * j] * target[3 * j] + target[3 * j + 1] * target[3 * j + 1];
  }
  EXPECT_NEAR(squared_radius / J, 1.0, 1e-5);
  EXPECT_EQ(target[0], 0.0f);
  EXPECT_GT(small.radius, 0.1) << "metres: a body's 2D radius";
  EXPECT_LT(small.radius, 1.0);
}

TEST(PoseRefiner, AddsItsCorrectionToTheFittedJoints) {
  PoseRefiner refiner(16);
  torch::NoGradGuard no_grad;
  for (auto& p : refiner->parameters()) p.zero_();  // no correction
  const InterpretResult a = someAnswer(300, {100, 100});
  const body::JointPositions refined = refinedJoints(refiner, a);
  const body::JointPositions fitted = body::forwardKinematics(body::Skeleton::fromShape(a.shape), a.pose).position;
  for (int j = 0; j < J; ++j) EXPECT_LT((refined[j] - fitted[j]).norm(), 1e-6) << body::jointName(j);
}

// The mirrored answer reads as the mirrored figure: every joint's x
// negated and left and right swapped, in each of the refiner's inputs.
TEST(RefinerInput, OfTheMirroredAnswerIsTheFigureMirrored) {
  InterpretResult a = someAnswer(250, {120, 80});
  a.pose.translation = Eigen::Vector3d(0.1, -0.05, 0.0);  // off the camera's axis
  const RefinerInput in = refinerInput(a), mirrored = refinerInput(mirroredAnswer(a));
  constexpr int kDetected = 3 * J, kConfidence = 5 * J, kTowardViewer = 6 * J, kLifted = 7 * J;
  for (int j = 0; j < J; ++j) {
    const int k = body::mirroredJoint(j);
    for (const int block : {0, kLifted}) {
      EXPECT_NEAR(mirrored.features[block + 3 * j], -in.features[block + 3 * k], 1e-5) << body::jointName(j);
      EXPECT_NEAR(mirrored.features[block + 3 * j + 1], in.features[block + 3 * k + 1], 1e-5);
      EXPECT_NEAR(mirrored.features[block + 3 * j + 2], in.features[block + 3 * k + 2], 1e-5);
    }
    EXPECT_NEAR(mirrored.features[kDetected + 2 * j], -in.features[kDetected + 2 * k], 1e-5) << body::jointName(j);
    EXPECT_NEAR(mirrored.features[kDetected + 2 * j + 1], in.features[kDetected + 2 * k + 1], 1e-5);
    EXPECT_EQ(mirrored.features[kConfidence + j], in.features[kConfidence + k]);
    EXPECT_EQ(mirrored.features[kTowardViewer + j], in.features[kTowardViewer + k]);
  }
}

// Averaged with its reading of the mirrored answer, a refiner that corrects
// nothing still answers the fit; one that does answers between its two readings.
TEST(PoseRefiner, MirrorAverageMeansItsTwoReadings) {
  PoseRefiner refiner(16);
  torch::NoGradGuard no_grad;
  for (auto& p : refiner->parameters()) p.zero_();
  const InterpretResult a = someAnswer(300, {100, 100});
  const body::JointPositions fitted = body::forwardKinematics(body::Skeleton::fromShape(a.shape), a.pose).position;
  const body::JointPositions quiet = refinedJoints(refiner, a, true);
  for (int j = 0; j < J; ++j) EXPECT_LT((quiet[j] - fitted[j]).norm(), 1e-6) << body::jointName(j);
  torch::manual_seed(5);
  PoseRefiner busy(16);
  const body::JointPositions once = refinedJoints(busy, a), averaged = refinedJoints(busy, a, true);
  const body::JointPositions mirrored = refinedJoints(busy, mirroredAnswer(a));
  double apart = 0;
  for (int j = 0; j < J; ++j) {
    const Eigen::Vector3d& q = mirrored[body::mirroredJoint(j)];
    const Eigen::Vector3d back(-q.x(), q.y(), q.z());
    EXPECT_LT((averaged[j] - 0.5 * (once[j] + back)).norm(), 1e-6) << body::jointName(j);
    apart += (once[j] - back).norm();
  }
  EXPECT_GT(apart, 1e-3) << "an untrained refiner reads the mirror image otherwise";
}

TEST(PoseRefinerConfig, RoundTripsAndNamesWhatIsWrong) {
  PoseRefinerConfig c;
  EXPECT_FALSE(c.enabled()) << "off unless asked for";
  c.samples = 5000;
  c.hidden = 128;
  const PoseRefinerConfig back = PoseRefinerConfig::fromJson(c.toJson());
  EXPECT_EQ(back.samples, 5000);
  EXPECT_EQ(back.hidden, 128);
  EXPECT_TRUE(back.enabled());
  try {
    PoseRefinerConfig::fromJson({{"dropout", 1.5}});
    FAIL() << "a dropout of 1.5 was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("dropout"), std::string::npos) << e.what();
  }
  EXPECT_THROW(PoseRefinerConfig::fromJson({{"sampels", 10}}), InputError) << "a misspelt field is named, not ignored";
  // A train config carries it.
  TrainConfig t;
  t.pose_refiner.samples = 300;
  EXPECT_EQ(TrainConfig::fromJson(t.toJson()).pose_refiner.samples, 300);
}

// A model of the shipped network's size is not needed: a tiny untrained
// network's answers are poor, which leaves the refiner much to correct.
class TinyRefinedModel : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("mannequin_pose_refiner_test_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    TrainConfig c;
    c.name = "tiny";
    c.seed = 3;
    c.steps = 2;
    c.batch = 2;
    c.warmup_steps = 1;
    c.log_every = 1;
    c.threads = 1;
    c.augment = "none";
    c.run_dir = (dir_ / "run").string();
    c.model_out = (dir_ / "tiny.pt").string();
    c.network.raster_size = 64;
    c.network.widths = {8, 16, 24, 32};
    c.network.lifter_hidden = 32;
    c.network.depth_signs = true;
    c.pose_refiner.samples = 2000;
    c.pose_refiner.epochs = 30;
    c.pose_refiner.batch = 64;
    c.pose_refiner.hidden = 64;
    c.pose_refiner.log_every = 50;
    config_ = c;
    std::ostringstream log;
    train(c, false, log);
    log_ = log.str();
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static fs::path dir_;
  static std::string log_;
  static TrainConfig config_;
};
fs::path TinyRefinedModel::dir_;
std::string TinyRefinedModel::log_;
TrainConfig TinyRefinedModel::config_;

TEST_F(TinyRefinedModel, TrainingShowsProgressAndTheModelFileHoldsTheRefiner) {
  EXPECT_NE(log_.find("2000/2000 sketches interpreted"), std::string::npos) << log_;
  EXPECT_NE(log_.find("pose refiner: step 50/"), std::string::npos) << log_;
  EXPECT_NE(log_.find("ETA"), std::string::npos);
  nlohmann::json meta;
  PoseRefiner refiner{nullptr};
  loadModel(config_.model_out, &meta, nullptr, &refiner);
  ASSERT_TRUE(refiner);
  EXPECT_EQ(refiner->hidden(), 64);
  EXPECT_GT(meta["pose_refiner_seconds"].get<double>(), 0.0);
  EXPECT_EQ(meta["train_config"]["pose_refiner"]["samples"], 2000);
  PoseRefiner none{nullptr};
  const fs::path plain = dir_ / "plain.pt";
  InterpreterNet net = loadModel(config_.model_out);
  saveModel(plain.string(), net, nlohmann::json::object());
  loadModel(plain.string(), nullptr, nullptr, &none);
  EXPECT_FALSE(none) << "a model saved without a refiner has none";
}

// On sketches of the training style the network never drew, the refined
// joints are nearer the truth than the fitted ones, and the interpreter's
// answer, solved again to them, is within limits and nearer too.
TEST_F(TinyRefinedModel, CorrectsTheAnswersOnNewSketches) {
  Interpreter interpreter(config_.model_out);
  PoseRefiner refiner{nullptr};
  loadModel(config_.model_out, nullptr, nullptr, &refiner);
  synth::SynthOptions data = trainingSynthOptions(config_, config_.seed);
  data.raster = false;
  synth::SampleGenerator generator(data);
  InterpretOptions off, on;
  off.pose_refiner = false;
  double fitted_error = 0, refined_error = 0, solved_error = 0;
  int n = 0;
  for (std::uint64_t i = 0; i < 60; ++i) {
    const synth::SyntheticSample s = generator.generate((std::uint64_t(1) << 42) + i);
    if (s.drawn.rendered.sketch.strokes.empty()) continue;
    const InterpretResult plain = interpreter.interpret(s.drawn.rendered.sketch, off);
    const InterpretResult solved = interpreter.interpret(s.drawn.rendered.sketch, on);
    EXPECT_TRUE(body::withinLimits(solved.pose));
    const auto truth =
        refinerTarget(body::forwardKinematics(body::Skeleton::fromShape(s.body.shape), s.camera_pose).position);
    const body::Skeleton skeleton = body::Skeleton::fromShape(plain.shape);
    const auto fitted = refinerTarget(body::forwardKinematics(skeleton, plain.pose).position);
    const auto resolved = refinerTarget(body::forwardKinematics(skeleton, solved.pose).position);
    const auto refined = refinerTarget(refinedJoints(refiner, plain));
    for (int j = 0; j < J; ++j) {
      auto distance = [&](const std::array<float, 3 * J>& p) {
        return std::hypot(p[3 * j] - truth[3 * j], p[3 * j + 1] - truth[3 * j + 1], p[3 * j + 2] - truth[3 * j + 2]);
      };
      fitted_error += distance(fitted), refined_error += distance(refined), solved_error += distance(resolved);
    }
    ++n;
  }
  ASSERT_GT(n, 40);
  // 0.89 and 0.91 of the fit's error when this was written.
  EXPECT_LT(refined_error, 0.93 * fitted_error) << "radii summed over " << n << " sketches";
  EXPECT_LT(solved_error, 0.96 * fitted_error);
}

}  // namespace
}  // namespace mannequin::interpret
