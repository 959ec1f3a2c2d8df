// The joint lifter: its frame, its config, that a short training learns
// depth from 2D joints, and that it travels inside a model file.
#include "mannequin/interpret/joint_lifter.h"

#include <cmath>
#include <filesystem>
#include <random>
#include <sstream>

#include <gtest/gtest.h>

#include "mannequin/body/forward_kinematics.h"
#include "mannequin/core/error.h"
#include "mannequin/interpret/training.h"
#include "mannequin/synth/camera.h"
#include "mannequin/synth/pose_sampler.h"

namespace mannequin::interpret {
namespace {

namespace fs = std::filesystem;
constexpr int J = body::kJointCount;

body::JointArray<Eigen::Vector2d> someImageJoints() {
  body::JointArray<Eigen::Vector2d> image;
  for (int j = 0; j < J; ++j) image[j] = Eigen::Vector2d(200 + 7 * j + (j % 3) * 11, 300 - 9 * j + (j % 5) * 4);
  return image;
}

TEST(NormaliseImageJoints, PelvisAtTheOriginYUpUnitRadius) {
  const body::JointArray<Eigen::Vector2d> image = someImageJoints();
  const NormalisedJoints n = normaliseImageJoints(image);
  EXPECT_NEAR(n.xy[body::kPelvis].norm(), 0.0, 1e-12);
  double squared = 0;
  for (int j = 0; j < J; ++j) squared += n.xy[j].squaredNorm();
  EXPECT_NEAR(std::sqrt(squared / J), 1.0, 1e-9);
  // y flips: a joint drawn above the pelvis (smaller v) has positive y.
  EXPECT_GT(n.xy[body::kHead].y(), 0.0);
  EXPECT_NEAR(n.xy[body::kHead].x() * n.radius, image[body::kHead].x() - image[body::kPelvis].x(), 1e-9);
}

TEST(NormaliseImageJoints, TheSameFigureAtAnySizeAndPlaceReadsTheSame) {
  const body::JointArray<Eigen::Vector2d> image = someImageJoints();
  body::JointArray<Eigen::Vector2d> moved;
  for (int j = 0; j < J; ++j) moved[j] = 3.0 * image[j] + Eigen::Vector2d(-40, 1000);
  const NormalisedJoints a = normaliseImageJoints(image), b = normaliseImageJoints(moved);
  EXPECT_NEAR(b.radius, 3.0 * a.radius, 1e-9);
  for (int j = 0; j < J; ++j) EXPECT_LT((a.xy[j] - b.xy[j]).norm(), 1e-9);
  // All joints in one place: no figure, no division by zero.
  body::JointArray<Eigen::Vector2d> dot;
  dot.fill(Eigen::Vector2d(5, 5));
  const NormalisedJoints d = normaliseImageJoints(dot);
  EXPECT_EQ(d.radius, 1.0);
  for (int j = 0; j < J; ++j) EXPECT_EQ(d.xy[j].norm(), 0.0);
}

TEST(LiftDepth, MirrorAverageMeansTheFigureAndItsMirrorImage) {
  torch::manual_seed(3);
  JointLifter lifter(32, 2);  // untrained: it reads a figure and its mirror image differently
  const body::JointArray<Eigen::Vector2d> image = someImageJoints();
  body::JointArray<Eigen::Vector2d> mirrored;  // x negated, left and right swapped
  for (int j = 0; j < J; ++j) {
    const Eigen::Vector2d& p = image[body::mirroredJoint(j)];
    mirrored[j] = Eigen::Vector2d(-p.x(), p.y());
  }
  const NormalisedJoints figure = normaliseImageJoints(image), reflection = normaliseImageJoints(mirrored);
  const body::JointArray<double> once = liftDepth(lifter, figure), other = liftDepth(lifter, reflection);
  const body::JointArray<double> averaged = liftDepth(lifter, figure, true);
  const body::JointArray<double> averaged_reflection = liftDepth(lifter, reflection, true);
  double apart = 0;
  for (int j = 0; j < J; ++j) {
    const double back = other[body::mirroredJoint(j)];  // a mirror keeps each joint's depth
    EXPECT_NEAR(averaged[j], (once[j] + back) / 2, 1e-5 * figure.radius) << body::jointName(j);
    // So the mirrored figure reads as the figure's depths, mirrored.
    EXPECT_NEAR(averaged_reflection[body::mirroredJoint(j)], averaged[j], 1e-5 * figure.radius) << body::jointName(j);
    apart += std::abs(once[j] - back);
  }
  EXPECT_GT(apart, 1e-3 * figure.radius) << "the test needs a lifter that is not symmetric already";
}

TEST(JointLifterConfig, RoundTripsAndNamesWhatIsWrong) {
  JointLifterConfig c;
  c.hidden = 96;
  c.epochs = 2;
  c.swap_probability = 0.1;
  const JointLifterConfig back = JointLifterConfig::fromJson(c.toJson());
  EXPECT_EQ(back.toJson(), c.toJson());
  EXPECT_FALSE(JointLifterConfig().enabled());
  try {
    JointLifterConfig::fromJson({{"hiden", 64}});
    FAIL() << "a misspelt field was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("hiden"), std::string::npos) << e.what();
  }
  EXPECT_THROW(JointLifterConfig::fromJson({{"layers", 9}}), InputError);
  EXPECT_THROW(JointLifterConfig::fromJson({{"max_jitter", -0.1}}), InputError);
  EXPECT_THROW(JointLifterConfig::fromJson({{"samples", 10}, {"batch", 64}}), InputError);
  std::ostringstream log;
  EXPECT_THROW(trainJointLifter(JointLifterConfig(), synth::SynthOptions(), 1, log), InputError) << "0 epochs";
  // Inside a training config, under "joint_lifter".
  TrainConfig t;
  t.joint_lifter = c;
  EXPECT_EQ(TrainConfig::fromJson(t.toJson()).joint_lifter.toJson(), c.toJson());
}

JointLifterConfig smallConfig() {
  JointLifterConfig c;
  c.hidden = 128;
  c.layers = 2;
  c.samples = 30000;
  c.epochs = 8;
  c.batch = 256;
  c.log_every = 50;
  return c;
}

// Mean absolute depth error (metres) of the lifter on fresh, clean
// (pose, camera) pairs, and that of answering zero depth.
std::pair<double, double> depthErrors(JointLifter& lifter, const synth::SynthOptions& data, int count) {
  std::mt19937_64 rng(987654321);
  double lifted = 0, flat = 0;
  for (int n = 0; n < count; ++n) {
    const synth::SampledBody b = synth::samplePose(data.poses, rng);
    const synth::OrthoCamera camera = synth::sampleCamera(data.cameras, rng);
    const body::JointTransforms fk = body::forwardKinematics(body::Skeleton::fromShape(b.shape), b.pose);
    body::JointArray<Eigen::Vector2d> image;
    body::JointArray<double> z;
    for (int j = 0; j < J; ++j) {
      const Eigen::Vector3d c = camera.rotation * fk.position[j];
      image[j] = Eigen::Vector2d(100 * c.x(), -100 * c.y());  // 100 px per metre, y down
      z[j] = c.z();
    }
    const body::JointArray<double> depth = liftDepth(lifter, normaliseImageJoints(image));
    for (int j = 1; j < J; ++j) {
      lifted += std::abs(depth[j] / 100 - (z[j] - z[0]));
      flat += std::abs(z[j] - z[0]);
    }
  }
  return {lifted / (count * (J - 1)), flat / (count * (J - 1))};
}

TEST(JointLifterTraining, LearnsDepthFromTwoDJointsShowsProgressAndRepeats) {
  const synth::SynthOptions data;
  std::ostringstream log;
  JointLifter lifter = trainJointLifter(smallConfig(), data, 5, log);
  EXPECT_NE(log.str().find("samples/s"), std::string::npos) << log.str();
  EXPECT_NE(log.str().find("ETA"), std::string::npos);
  const auto [lifted, flat] = depthErrors(lifter, data, 300);
  // Zero depth misses by about 0.2 m a joint; seconds of training already
  // read over a third of that back from the 2D joints alone (the error was
  // 0.57 of flat's when this was written).
  EXPECT_LT(lifted, 0.65 * flat) << "lifted " << lifted << " m, flat " << flat << " m";
  // Deterministic from the seed.
  JointLifterConfig tiny = smallConfig();
  tiny.samples = 2048;
  tiny.epochs = 1;
  std::ostringstream quiet;
  JointLifter a = trainJointLifter(tiny, data, 9, quiet), b = trainJointLifter(tiny, data, 9, quiet);
  const auto pa = a->parameters(), pb = b->parameters();
  ASSERT_EQ(pa.size(), pb.size());
  for (size_t i = 0; i < pa.size(); ++i) EXPECT_TRUE(torch::equal(pa[i], pb[i]));
}

TEST(JointLifterModelFile, TravelsWithTheNetworkAndReadsTheSame) {
  const fs::path dir = fs::temp_directory_path() / ("mannequin_joint_lifter_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  NetworkConfig small;
  small.raster_size = 64;
  small.widths = {8, 16, 24, 32};
  small.lifter_hidden = 32;
  InterpreterNet net(small);
  JointLifterConfig c = smallConfig();
  c.samples = 2048;
  c.epochs = 1;
  std::ostringstream log;
  JointLifter lifter = trainJointLifter(c, synth::SynthOptions(), 3, log);
  const std::string with = (dir / "with.pt").string(), without = (dir / "without.pt").string();
  saveModel(with, net, nlohmann::json::object(), lifter);
  saveModel(without, net, nlohmann::json::object());
  EXPECT_FALSE(loadJointLifter(without));
  JointLifter loaded = loadJointLifter(with);
  ASSERT_TRUE(loaded);
  EXPECT_EQ(loaded->hidden(), 128);
  EXPECT_EQ(loaded->layers(), 2);
  // Stored in float16: the same depths to a fraction of a percent of the radius.
  const NormalisedJoints joints = normaliseImageJoints(someImageJoints());
  const body::JointArray<double> a = liftDepth(lifter, joints), b = liftDepth(loaded, joints);
  for (int j = 0; j < J; ++j) EXPECT_NEAR(a[j], b[j], 5e-3 * joints.radius) << body::jointName(j);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace mannequin::interpret
