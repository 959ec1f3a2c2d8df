#include "mannequin/interpret/joint_lifter.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <numeric>
#include <ostream>
#include <random>
#include <vector>

#include "config_fields.h"
#include "training_loop.h"

#include "mannequin/body/forward_kinematics.h"
#include "mannequin/core/error.h"
#include "mannequin/synth/camera.h"
#include "mannequin/synth/pose_sampler.h"

namespace mannequin::interpret {
namespace {

using nlohmann::json;
constexpr int J = body::kJointCount;

template <typename Config, typename Visit>
void visitFields(Config& c, Visit&& visit) {
  visit("hidden", c.hidden);
  visit("layers", c.layers);
  visit("samples", c.samples);
  visit("epochs", c.epochs);
  visit("batch", c.batch);
  visit("learning_rate", c.learning_rate);
  visit("min_learning_rate", c.min_learning_rate);
  visit("bone_length_noise", c.bone_length_noise);
  visit("max_jitter", c.max_jitter);
  visit("swap_probability", c.swap_probability);
  visit("log_every", c.log_every);
}

// The distal joints of each limb, left and right, that a left/right
// confusion of the drawing swaps.
constexpr int kArmChains[2][3] = {{body::kLeftElbow, body::kLeftWrist, body::kLeftHand},
                                  {body::kRightElbow, body::kRightWrist, body::kRightHand}};
constexpr int kLegChains[2][3] = {{body::kLeftKnee, body::kLeftAnkle, body::kLeftFoot},
                                  {body::kRightKnee, body::kRightAnkle, body::kRightFoot}};

// One figure's image-plane joints (x right, y up, any unit) made as wrong as
// a reading of a drawing is (JointLifterConfig's noise fields).
void addReadingNoise(body::JointArray<Eigen::Vector2d>& xy, const JointLifterConfig& c, std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  body::JointArray<Eigen::Vector2d> bone;
  for (int j = 1; j < J; ++j) bone[j] = xy[j] - xy[body::jointParent(j)];
  for (int j = 1; j < J; ++j) xy[j] = xy[body::jointParent(j)] + bone[j] * (1.0 + c.bone_length_noise * normal(rng));
  for (const auto& chains : {kArmChains, kLegChains}) {
    if (uniform(rng) < c.swap_probability) {
      for (int k = 0; k < 3; ++k) std::swap(xy[chains[0][k]], xy[chains[1][k]]);
    }
  }
  double radius = 0;
  for (int j = 0; j < J; ++j) radius += (xy[j] - xy[0]).squaredNorm();
  const double sigma = uniform(rng) * c.max_jitter * std::sqrt(radius / J);
  for (Eigen::Vector2d& p : xy) p += sigma * Eigen::Vector2d(normal(rng), normal(rng));
}

// x right, y up -> the lifter's frame (pelvis-relative, in radii).
NormalisedJoints normaliseUp(body::JointArray<Eigen::Vector2d> xy) {
  NormalisedJoints n;
  double sum = 0;
  for (int j = 0; j < J; ++j) {
    n.xy[j] = xy[j] - xy[0];
    sum += n.xy[j].squaredNorm();
  }
  const double radius = std::sqrt(sum / J);
  if (!(radius > 1e-12)) {
    for (Eigen::Vector2d& p : n.xy) p.setZero();
    return n;
  }
  n.radius = radius;
  for (Eigen::Vector2d& p : n.xy) p /= radius;
  return n;
}

}  // namespace

NormalisedJoints normaliseImageJoints(const body::JointArray<Eigen::Vector2d>& image) {
  body::JointArray<Eigen::Vector2d> up;
  for (int j = 0; j < J; ++j) up[j] = Eigen::Vector2d(image[j].x(), -image[j].y());
  return normaliseUp(up);
}

bool JointLifterConfig::isValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = "joint_lifter config: " + m;
    return false;
  };
  if (hidden < 16 || hidden > 4096 || layers < 1 || layers > 6) {
    return fail("hidden must be in [16, 4096] and layers in [1, 6]");
  }
  if (epochs < 0 || batch < 1 || batch > 65536 || samples < batch) {
    return fail("epochs must be >= 0, batch in [1, 65536] and samples >= batch");
  }
  if (!detail::scheduleIsValid(learning_rate, min_learning_rate, log_every)) return fail(detail::kScheduleRule);
  if (!(bone_length_noise >= 0 && bone_length_noise <= 1) || !(max_jitter >= 0 && max_jitter <= 1) ||
      !(swap_probability >= 0 && swap_probability <= 1)) {
    return fail("bone_length_noise, max_jitter and swap_probability must each be in [0, 1]");
  }
  return true;
}

json JointLifterConfig::toJson() const {
  return detail::writeFields(*this, [](auto& c, auto&& visit) { visitFields(c, visit); });
}

JointLifterConfig JointLifterConfig::fromJson(const json& j) {
  return detail::readConfig<JointLifterConfig>(
      j, [](auto& c, auto&& visit) { visitFields(c, visit); }, "joint_lifter config");
}

JointLifterImpl::JointLifterImpl(int hidden, int layers) : hidden_(hidden), layers_(layers) {
  mlp_ = torch::nn::Sequential();
  int in = 2 * J;
  for (int k = 0; k < layers; ++k) {
    mlp_->push_back(torch::nn::Linear(in, hidden));
    mlp_->push_back(torch::nn::ReLU());
    in = hidden;
  }
  mlp_->push_back(torch::nn::Linear(in, J));
  register_module("mlp", mlp_);
}

torch::Tensor JointLifterImpl::forward(const torch::Tensor& joints) {
  return mlp_->forward(joints.reshape({joints.size(0), 2 * J}));
}

JointLifter trainJointLifter(const JointLifterConfig& config, const synth::SynthOptions& data, std::uint64_t seed,
                             std::ostream& log) {
  std::string why;
  if (!config.isValid(&why)) throw InputError(why);
  if (!config.enabled()) throw InputError("joint_lifter config: epochs must be > 0 to train a joint lifter");
  torch::manual_seed(seed);
  JointLifter lifter(config.hidden, config.layers);
  const auto start = std::chrono::steady_clock::now();
  auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  // The poses, once: their image-plane joints (x right, y up, metres) and depths.
  std::mt19937_64 rng(seed * 7919 + 17);
  const int N = config.samples;
  std::vector<body::JointArray<Eigen::Vector2d>> image(N);
  std::vector<body::JointArray<float>> depth(N);
  for (int n = 0; n < N; ++n) {
    const synth::SampledBody sampled = synth::samplePose(data.poses, rng);
    const synth::OrthoCamera camera = synth::sampleCamera(data.cameras, rng);
    const body::JointTransforms fk =
        body::forwardKinematics(body::Skeleton::fromShape(sampled.shape), sampled.pose);
    for (int j = 0; j < J; ++j) {
      const Eigen::Vector3d c = camera.rotation * fk.position[j];
      image[n][j] = c.head<2>();
      depth[n][j] = float(c.z());
    }
    if ((n + 1) % 200000 == 0 || n + 1 == N) {
      log << "joint lifter: " << n + 1 << "/" << N << " poses (" << int((n + 1) / std::max(seconds(), 1e-9))
          << " a second)" << std::endl;
    }
  }
  torch::optim::Adam optimizer(lifter->parameters(), torch::optim::AdamOptions(config.learning_rate));
  const int B = config.batch, per_epoch = N / B, total = per_epoch * config.epochs;
  std::vector<int> order(N);
  std::iota(order.begin(), order.end(), 0);
  std::vector<float> inputs(size_t(B) * J * 2), targets(size_t(B) * J);
  const double training_start = seconds();
  double running = 0;
  lifter->train();
  for (int step = 0; step < total; ++step) {
    if (step % per_epoch == 0) std::shuffle(order.begin(), order.end(), rng);
    const double t = double(step) / total;
    const double lr = detail::cosineDecay(config.learning_rate, config.min_learning_rate, t);
    for (auto& group : optimizer.param_groups()) static_cast<torch::optim::AdamOptions&>(group.options()).lr(lr);
    for (int b = 0; b < B; ++b) {
      const int n = order[size_t(step % per_epoch) * B + b];
      body::JointArray<Eigen::Vector2d> xy = image[n];
      addReadingNoise(xy, config, rng);
      const NormalisedJoints in = normaliseUp(xy);
      for (int j = 0; j < J; ++j) {
        inputs[(size_t(b) * J + j) * 2] = float(in.xy[j].x());
        inputs[(size_t(b) * J + j) * 2 + 1] = float(in.xy[j].y());
        // The target in the noisy figure's radii: the depth the drawn proportions imply.
        targets[size_t(b) * J + j] = float((depth[n][j] - depth[n][0]) / in.radius);
      }
    }
    const torch::Tensor x = torch::from_blob(inputs.data(), {B, J, 2});
    const torch::Tensor y = torch::from_blob(targets.data(), {B, J});
    const torch::Tensor loss = (lifter->forward(x) - y).abs().mean();
    optimizer.zero_grad();
    loss.backward();
    optimizer.step();
    const double value = loss.item<double>();
    running = step == 0 ? value : 0.98 * running + 0.02 * value;
    if ((step + 1) % config.log_every == 0 || step + 1 == total) {
      const double elapsed = seconds() - training_start;
      const double rate = double(step + 1) * B / std::max(elapsed, 1e-9);
      char line[200];
      std::snprintf(line, sizeof line, "joint lifter: step %d/%d  loss %.4f  lr %.1e  %.0f samples/s  ETA %s", step + 1,
                    total, running, lr, rate, detail::clock((total - step - 1) * double(B) / rate).c_str());
      log << line << std::endl;
    }
  }
  lifter->eval();
  log << "joint lifter: trained in " << detail::clock(seconds()) << "\n";
  return lifter;
}

body::JointArray<double> liftDepth(JointLifter& lifter, const NormalisedJoints& joints, bool mirror_average) {
  torch::NoGradGuard no_grad;
  const int readings = mirror_average ? 2 : 1;
  torch::Tensor x = torch::empty({readings, J, 2});
  auto a = x.accessor<float, 3>();
  for (int j = 0; j < J; ++j) {
    a[0][j][0] = float(joints.xy[j].x());
    a[0][j][1] = float(joints.xy[j].y());
    if (readings > 1) {  // joint j of the mirrored figure is the figure's mirroredJoint(j), x negated
      const int k = body::mirroredJoint(j);
      a[1][j][0] = float(-joints.xy[k].x());
      a[1][j][1] = float(joints.xy[k].y());
    }
  }
  const torch::Tensor z = lifter->forward(x).contiguous();
  const auto d = z.accessor<float, 2>();
  body::JointArray<double> depth;
  for (int j = 0; j < J; ++j) {
    const double lifted = readings > 1 ? (d[0][j] + d[1][body::mirroredJoint(j)]) / 2 : d[0][j];
    depth[j] = j == body::kPelvis ? 0.0 : lifted * joints.radius;
  }
  return depth;
}

}  // namespace mannequin::interpret
