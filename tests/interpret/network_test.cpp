#include "mannequin/interpret/network.h"

#include <random>

#include <gtest/gtest.h>

namespace mannequin::interpret {
namespace {

NetworkConfig tiny() {
  NetworkConfig c;
  c.raster_size = 64;
  c.widths = {8, 16, 24, 32};
  c.lifter_hidden = 64;
  return c;
}

TEST(Network, OutputShapesAndRanges) {
  torch::manual_seed(0);
  InterpreterNet net(tiny());
  net->eval();
  torch::NoGradGuard guard;
  const NetworkOutput out = net->forward(torch::rand({2, 1, 64, 64}));
  EXPECT_EQ(out.heatmap_logits.sizes(), (std::vector<int64_t>{2, 24, 16, 16}));
  EXPECT_EQ(out.mask_logits.sizes(), (std::vector<int64_t>{2, kMaskClasses, 16, 16}));
  EXPECT_EQ(out.joints.sizes(), (std::vector<int64_t>{2, 24, 2}));
  EXPECT_EQ(out.rotations6d.sizes(), (std::vector<int64_t>{2, 24, 6}));
  EXPECT_EQ(out.shape.sizes(), (std::vector<int64_t>{2, kShapeSize}));
  EXPECT_LE(out.joints.abs().max().item<float>(), 1.0f);
  EXPECT_GE(out.confidence.min().item<float>(), 0.0f);
  EXPECT_LE(out.confidence.max().item<float>(), 1.0f + 1e-5f);
  EXPECT_FALSE(out.depth_sign_logits.defined());
}

// A stride-2 model reads its joints off maps twice as fine (one decoder
// stage more, on the stem's features); the part masks stay at S / 4, and a
// joint's confidence means the same at either stride.
TEST(Network, StrideTwoHeatmapsAreTwiceAsFineAndKeepTheMasks) {
  torch::manual_seed(0);
  NetworkConfig c = tiny();
  c.heatmap_stride = 2;
  c.depth_signs = true;
  InterpreterNet net(c);
  net->eval();
  torch::NoGradGuard guard;
  const NetworkOutput out = net->forward(torch::rand({2, 1, 64, 64}));
  EXPECT_EQ(out.heatmap_logits.sizes(), (std::vector<int64_t>{2, 24, 32, 32}));
  EXPECT_EQ(out.mask_logits.sizes(), (std::vector<int64_t>{2, kMaskClasses, 16, 16}));
  EXPECT_EQ(out.depth_sign_logits.sizes(), (std::vector<int64_t>{2, 24}));
  EXPECT_GE(out.confidence.min().item<float>(), 0.0f);
  EXPECT_LE(out.confidence.max().item<float>(), 1.0f + 1e-5f);
  // A joint a map puts at one point is found there to within a fine cell.
  torch::Tensor logits = torch::full({1, 24, 32, 32}, -30.0f);
  logits.index_put_({0, 5, 20, 9}, 30.0f);  // row 20, column 9
  const torch::Tensor joint = softArgmax(logits, 2)[0][5];
  EXPECT_NEAR(joint[0].item<float>(), (9 + 0.5f) / 32 * 2 - 1, 1e-4);
  EXPECT_NEAR(joint[1].item<float>(), (20 + 0.5f) / 32 * 2 - 1, 1e-4);

  EXPECT_EQ(NetworkConfig::fromJson(c.toJson()).heatmap_stride, 2);
  EXPECT_EQ(NetworkConfig::fromJson(nlohmann::json::object()).heatmap_stride, 4);  // older models
  c.heatmap_stride = 3;
  std::string why;
  EXPECT_FALSE(c.isValid(&why));
  EXPECT_NE(why.find("heatmap_stride"), std::string::npos) << why;
}

TEST(Network, DepthSignHeadGivesOneLogitPerBone) {
  torch::manual_seed(0);
  NetworkConfig c = tiny();
  c.depth_signs = true;
  InterpreterNet net(c);
  net->eval();
  torch::NoGradGuard guard;
  const NetworkOutput out = net->forward(torch::rand({3, 1, 64, 64}));
  ASSERT_TRUE(out.depth_sign_logits.defined());
  EXPECT_EQ(out.depth_sign_logits.sizes(), (std::vector<int64_t>{3, 24}));
  EXPECT_TRUE(torch::isfinite(out.depth_sign_logits).all().item<bool>());
  EXPECT_TRUE(NetworkConfig::fromJson(c.toJson()).depth_signs);
  EXPECT_FALSE(NetworkConfig::fromJson(nlohmann::json::object()).depth_signs);  // older models
}

TEST(Network, BoneFeaturesWidenOnlyTheLifterInput) {
  torch::manual_seed(0);
  NetworkConfig joints_only = tiny();
  joints_only.depth_signs = true;
  NetworkConfig bones = joints_only;
  bones.bone_features = true;
  InterpreterNet a(joints_only), b(bones);
  const auto pa = a->named_parameters(), pb = b->named_parameters();
  EXPECT_EQ(pa.size(), pb.size());
  // One more block of decoder features (the heatmap head's input width) per bone.
  const int64_t width = pa["heatmap_head.weight"].size(1);
  EXPECT_EQ(pb["lifter.0.weight"].size(1) - pa["lifter.0.weight"].size(1), 24 * width);
  EXPECT_EQ(pa["sign_head.0.weight"].sizes(), pb["sign_head.0.weight"].sizes());
  b->eval();
  torch::NoGradGuard guard;
  const NetworkOutput out = b->forward(torch::rand({2, 1, 64, 64}));
  EXPECT_EQ(out.rotations6d.sizes(), (std::vector<int64_t>{2, 24, 6}));
  EXPECT_TRUE(torch::isfinite(out.rotations6d).all().item<bool>());
  EXPECT_TRUE(NetworkConfig::fromJson(bones.toJson()).bone_features);
  EXPECT_FALSE(NetworkConfig::fromJson(nlohmann::json::object()).bone_features);  // older models
  bones.depth_signs = false;  // the midpoints are found from the joints' head
  std::string why;
  EXPECT_FALSE(bones.isValid(&why));
  EXPECT_NE(why.find("bone_features"), std::string::npos) << why;
}

TEST(Network, DeeperLifterAddsLayersAndKeepsTheOlderNames) {
  NetworkConfig c = tiny();
  c.lifter_layers = 3;
  InterpreterNet deeper(c);
  InterpreterNet older(tiny());
  auto lifterWeights = [](InterpreterNet& net) {
    std::vector<std::string> names;
    for (const auto& p : net->named_parameters()) {
      if (p.key().rfind("lifter.", 0) == 0) names.push_back(p.key());
    }
    return names;
  };
  EXPECT_EQ(lifterWeights(deeper).size(), 8u);  // four linear layers
  ASSERT_EQ(lifterWeights(older).size(), 6u);
  EXPECT_EQ(lifterWeights(older), (std::vector<std::string>{"lifter.0.weight", "lifter.0.bias", "lifter.2.weight",
                                                            "lifter.2.bias", "lifter.4.weight", "lifter.4.bias"}));
  EXPECT_EQ(NetworkConfig::fromJson(c.toJson()).lifter_layers, 3);
  EXPECT_EQ(NetworkConfig::fromJson(nlohmann::json::object()).lifter_layers, 2);  // older models
  c.lifter_layers = 0;
  EXPECT_FALSE(c.isValid());
}

TEST(Network, Bfloat16TrunkReadsLikeFloat32AndTrains) {
  torch::manual_seed(0);
  NetworkConfig full = tiny(), half = tiny();
  full.depth_signs = half.depth_signs = true;
  half.precision = "bfloat16";
  InterpreterNet a(full), b(half);
  {
    torch::NoGradGuard guard;
    auto pb = b->named_parameters();
    for (const auto& p : a->named_parameters()) pb[p.key()].copy_(p.value());
  }
  a->eval();
  b->eval();
  const torch::Tensor raster = torch::rand({2, 1, 64, 64}).gt(0.8).to(torch::kFloat);
  NetworkOutput x, y;
  {
    torch::NoGradGuard guard;
    x = a->forward(raster);
    y = b->forward(raster);
  }
  // Every output crossing the module boundary stays float32.
  for (const torch::Tensor& t : {y.heatmap_logits, y.joints, y.confidence, y.mask_logits, y.rotations6d, y.shape,
                                 y.depth_sign_logits}) {
    EXPECT_EQ(t.scalar_type(), torch::kFloat);
  }
  const float joint_difference = (x.joints - y.joints).abs().max().item<float>();
  EXPECT_LT(joint_difference, 0.02f);  // under a pixel of the 64 px raster
  if (bfloat16Available()) {
    EXPECT_GT(joint_difference, 0.0f);  // the trunk did run in bfloat16
  }
  EXPECT_LT((x.rotations6d - y.rotations6d).abs().max().item<float>(), 0.05f);
  // Gradients reach the first convolution through the bfloat16 trunk.
  b->train();
  const NetworkOutput z = b->forward(raster);
  (z.joints.sum() + z.rotations6d.sum() + z.mask_logits.mean()).backward();
  const torch::Tensor stem_grad = b->named_parameters()["stem.0.weight"].grad();
  ASSERT_TRUE(stem_grad.defined());
  EXPECT_EQ(stem_grad.scalar_type(), torch::kFloat);
  EXPECT_GT(stem_grad.abs().sum().item<float>(), 0.0f);
  // The precision travels with the model; older models are float32.
  EXPECT_EQ(NetworkConfig::fromJson(half.toJson()).precision, "bfloat16");
  EXPECT_EQ(NetworkConfig::fromJson(nlohmann::json::object()).precision, "float32");
  half.precision = "half";
  EXPECT_FALSE(half.isValid());
}

TEST(Network, SampledFeaturesAreTheMapsValuesAtThePoints) {
  // Channel 0 holds each pixel's x in [-1, 1] (pixel centres), channel 1 its y.
  const int H = 16;
  const torch::Tensor grid = (torch::arange(H).to(torch::kFloat) + 0.5) / H * 2 - 1;
  const torch::Tensor maps = torch::stack({grid.view({1, H}).expand({H, H}), grid.view({H, 1}).expand({H, H})}).unsqueeze(0);
  const torch::Tensor points = torch::tensor({{-0.5f, 0.25f}, {0.3f, -0.7f}, {0.0f, 0.0f}}).unsqueeze(0);
  const torch::Tensor sampled = sampleFeatures(maps, points);  // [1, 3, 2]
  ASSERT_EQ(sampled.sizes(), (std::vector<int64_t>{1, 3, 2}));
  EXPECT_TRUE(torch::allclose(sampled[0], points[0], 1e-4, 1e-5)) << sampled;
}

TEST(Network, SoftArgmaxNearThePeakPicksTheStrongerOfTwoStrokes) {
  // One joint's heatmap split between two places (cells (2, 3) and (12, 10)
  // of 16 x 16, row then column), the first a little stronger: over the
  // whole map the joint lands between them, near the peak on the first.
  const int H = 16;
  const auto centre = [&](int cell) { return (cell + 0.5f) / H * 2 - 1; };
  torch::Tensor logits = torch::full({1, 2, H, H}, -20.0f);
  logits[0][0][2][3] = 1.0f;
  logits[0][0][12][10] = 0.8f;
  logits[0][1][7][7] = 5.0f;  // a second joint, one clear peak
  const torch::Tensor whole = softArgmax(logits), near = softArgmax(logits, 2);
  ASSERT_EQ(near.sizes(), (std::vector<int64_t>{1, 2, 2}));
  EXPECT_NEAR(near[0][0][0].item<float>(), centre(3), 1e-4);  // x: the column
  EXPECT_NEAR(near[0][0][1].item<float>(), centre(2), 1e-4);  // y: the row
  EXPECT_GT((whole[0][0] - near[0][0]).norm().item<float>(), 0.5f);
  EXPECT_NEAR(whole[0][0][0].item<float>(), (0.55f * centre(3) + 0.45f * centre(10)), 0.01f);
  // A single peak reads the same both ways.
  EXPECT_TRUE(torch::allclose(whole[0][1], near[0][1], 1e-4, 1e-5));
  EXPECT_NEAR(near[0][1][0].item<float>(), centre(7), 1e-4);
}

TEST(Network, SixDRepresentationRoundTripsRotations) {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> n(0, 1);
  torch::Tensor m = torch::zeros({50, 3, 3});
  for (int i = 0; i < 50; ++i) {
    const Eigen::Matrix3d R = body::axisAngleToQuaternion(Eigen::Vector3d(n(rng), n(rng), n(rng))).toRotationMatrix();
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) m[i][a][b] = R(a, b);
    }
  }
  EXPECT_LT((rotationFrom6d(rotationTo6d(m)) - m).abs().max().item<float>(), 1e-5f);
  // Any 6 numbers give a proper rotation.
  const torch::Tensor r = rotationFrom6d(torch::randn({20, 6}));
  const torch::Tensor eye = torch::eye(3).expand({20, 3, 3});
  EXPECT_LT((torch::matmul(r.transpose(1, 2), r) - eye).abs().max().item<float>(), 1e-5f);
  EXPECT_LT((torch::linalg_det(r) - 1).abs().max().item<float>(), 1e-5f);
}

TEST(Network, BatchedForwardKinematicsMatchesTheBodyModule) {
  std::mt19937_64 rng(2);
  std::normal_distribution<double> n(0, 0.5);
  body::Pose pose;
  for (auto& q : pose.rotation) q = body::axisAngleToQuaternion(Eigen::Vector3d(n(rng), n(rng), n(rng)));
  const body::Skeleton s = body::Skeleton::fromShape(body::BodyShape{});
  const body::JointTransforms fk = body::forwardKinematics(s, pose);
  torch::Tensor rot = torch::zeros({1, 24, 3, 3}, torch::kFloat64), off = torch::zeros({1, 24, 3}, torch::kFloat64);
  for (int j = 0; j < 24; ++j) {
    const Eigen::Matrix3d R = pose.rotation[j].toRotationMatrix();
    for (int a = 0; a < 3; ++a) {
      off[0][j][a] = s.offset[j][a];
      for (int b = 0; b < 3; ++b) rot[0][j][a][b] = R(a, b);
    }
  }
  const torch::Tensor p = forwardKinematics(rot, off);
  for (int j = 0; j < 24; ++j) {
    const Eigen::Vector3d expected = fk.position[j] - fk.position[0];
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(p[0][j][a].item<double>(), expected[a], 1e-9);
  }
}

TEST(Network, ShapeVectorRoundTrip) {
  body::BodyShape s;
  s.stature = 1.82;
  s.girth = 1.1;
  s.arm_length = 0.95;
  const auto v = shapeToVector(s);
  const body::BodyShape back = shapeFromVector(v.data());
  EXPECT_NEAR(back.stature, 1.82, 1e-6);
  EXPECT_NEAR(back.girth, 1.1, 1e-6);
  EXPECT_NEAR(back.arm_length, 0.95, 1e-6);
}

}  // namespace
}  // namespace mannequin::interpret
