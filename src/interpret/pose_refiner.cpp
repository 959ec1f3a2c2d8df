#include "mannequin/interpret/pose_refiner.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <mutex>
#include <ostream>
#include <random>
#include <thread>
#include <vector>

#include "config_fields.h"
#include "training_loop.h"

#include "mannequin/body/forward_kinematics.h"
#include "mannequin/body/pose.h"
#include "mannequin/core/error.h"

namespace mannequin::interpret {
namespace {

using nlohmann::json;
constexpr int J = body::kJointCount;
constexpr int kOutputs = 3 * J;

template <typename Config, typename Visit>
void visitFields(Config& c, Visit&& visit) {
  visit("hidden", c.hidden);
  visit("samples", c.samples);
  visit("epochs", c.epochs);
  visit("batch", c.batch);
  visit("learning_rate", c.learning_rate);
  visit("min_learning_rate", c.min_learning_rate);
  visit("weight_decay", c.weight_decay);
  visit("dropout", c.dropout);
  visit("log_every", c.log_every);
}

// The RMS distance of the joints from the pelvis in the image plane (x, y).
double radius2d(const body::JointPositions& p) {
  double sum = 0;
  for (int j = 0; j < J; ++j) sum += (p[j] - p[body::kPelvis]).head<2>().squaredNorm();
  return std::max(std::sqrt(sum / J), 1e-9);
}

}  // namespace

bool PoseRefinerConfig::isValid(std::string* why) const {
  auto fail = [&](const char* message) {
    if (why) *why = std::string("pose_refiner config: ") + message;
    return false;
  };
  if (hidden < 8 || hidden > 4096) return fail("hidden must be in [8, 4096]");
  if (samples < 0 || epochs < 1 || batch < 1 || batch > 65536) {
    return fail("samples must be >= 0, epochs >= 1 and batch in [1, 65536]");
  }
  if (!detail::scheduleIsValid(learning_rate, min_learning_rate, log_every)) return fail(detail::kScheduleRule);
  if (!(weight_decay >= 0 && weight_decay <= 1) || !(dropout >= 0 && dropout < 1)) {
    return fail("weight_decay must be in [0, 1] and dropout in [0, 1)");
  }
  return true;
}

json PoseRefinerConfig::toJson() const {
  return detail::writeFields(*this, [](auto& c, auto&& visit) { visitFields(c, visit); });
}

PoseRefinerConfig PoseRefinerConfig::fromJson(const json& j) {
  return detail::readConfig<PoseRefinerConfig>(
      j, [](auto& c, auto&& visit) { visitFields(c, visit); }, "pose_refiner config");
}

RefinerInput refinerInput(const InterpretResult& a) {
  const body::Skeleton skeleton = body::Skeleton::fromShape(a.shape);
  const body::JointPositions fitted = body::forwardKinematics(skeleton, a.pose).position;
  const body::JointPositions lifted = body::forwardKinematics(skeleton, a.lifted).position;
  RefinerInput in;
  in.radius = radius2d(fitted);
  const double lifted_radius = radius2d(lifted);
  float* f = in.features.data();
  for (int j = 0; j < J; ++j) {
    for (int k = 0; k < 3; ++k) *f++ = float((fitted[j][k] - fitted[body::kPelvis][k]) / in.radius);
  }
  // The detections into the camera frame (input pixels, y down -> metres, y up), about the detected pelvis.
  auto camera = [&](const Eigen::Vector2d& pixel) {
    return Eigen::Vector2d((pixel.x() - a.offset.x()) / a.scale, (a.offset.y() - pixel.y()) / a.scale);
  };
  const Eigen::Vector2d pelvis = camera(a.detected[body::kPelvis]);
  for (int j = 0; j < J; ++j) {
    const Eigen::Vector2d d = (camera(a.detected[j]) - pelvis) / in.radius;
    *f++ = float(d.x());
    *f++ = float(d.y());
  }
  for (int j = 0; j < J; ++j) *f++ = float(a.confidence[j]);
  for (int j = 0; j < J; ++j) *f++ = float(a.toward_viewer[j] - 0.5);
  for (int j = 0; j < J; ++j) {
    for (int k = 0; k < 3; ++k) *f++ = float((lifted[j][k] - lifted[body::kPelvis][k]) / lifted_radius);
  }
  return in;
}

std::array<float, kOutputs> refinerTarget(const body::JointPositions& joints) {
  const double radius = radius2d(joints);
  std::array<float, kOutputs> t{};
  for (int j = 0; j < J; ++j) {
    for (int k = 0; k < 3; ++k) t[3 * j + k] = float((joints[j][k] - joints[body::kPelvis][k]) / radius);
  }
  return t;
}

PoseRefinerImpl::PoseRefinerImpl(int hidden, double dropout) : hidden_(hidden) {
  mlp_ = torch::nn::Sequential(torch::nn::Linear(kRefinerInputs, hidden), torch::nn::ReLU(),
                               torch::nn::Dropout(dropout), torch::nn::Linear(hidden, hidden), torch::nn::ReLU(),
                               torch::nn::Dropout(dropout), torch::nn::Linear(hidden, kOutputs));
  register_module("mlp", mlp_);
}

torch::Tensor PoseRefinerImpl::forward(const torch::Tensor& features) {
  const torch::Tensor fitted = features.slice(1, 0, kOutputs);
  return (fitted + mlp_->forward(features)).reshape({features.size(0), J, 3});
}

InterpretResult mirroredAnswer(const InterpretResult& a) {
  InterpretResult m = a;
  m.pose = body::mirrorPose(a.pose);
  m.lifted = body::mirrorPose(a.lifted);
  // Reflected about the camera's x = 0 column, where mirrorPose puts the
  // mirrored mannequin (translation x -> -x), so the detections sit about
  // it as the answer's do about its own.
  const double column = a.offset.x();
  for (int j = 0; j < J; ++j) {
    const int k = body::mirroredJoint(j);
    m.detected[j] = Eigen::Vector2d(2 * column - a.detected[k].x(), a.detected[k].y());
    m.confidence[j] = a.confidence[k];
    m.toward_viewer[j] = a.toward_viewer[k];
  }
  return m;
}

body::JointPositions refinedJoints(PoseRefiner& refiner, const InterpretResult& answer, bool mirror_average) {
  // One row per reading, in one pass: the answer, and with mirror_average
  // the answer mirrored.
  std::vector<RefinerInput> in = {refinerInput(answer)};
  if (mirror_average) in.push_back(refinerInput(mirroredAnswer(answer)));
  const int64_t readings = int64_t(in.size());
  torch::Tensor features = torch::empty({readings, kRefinerInputs});
  for (int64_t r = 0; r < readings; ++r) {
    std::copy(in[r].features.begin(), in[r].features.end(), features[r].data_ptr<float>());
  }
  torch::NoGradGuard no_grad;
  const torch::Tensor out = refiner->forward(features).contiguous();
  const auto o = out.accessor<float, 3>();
  // The refined joints are in units of the true figure's 2D radius, which
  // is not the fitted one's; scaled by least squares onto the fitted
  // joints (the first features), so a target a few per cent larger than
  // the bones does not have the solve bend limbs to fit it.
  auto reading = [&](int64_t r) {
    body::JointPositions joints;
    double along = 0, squared = 0;
    for (int j = 0; j < J; ++j) {
      joints[j] = Eigen::Vector3d(o[r][j][0], o[r][j][1], o[r][j][2]);
      const Eigen::Vector3d fitted(in[r].features[3 * j], in[r].features[3 * j + 1], in[r].features[3 * j + 2]);
      along += joints[j].dot(fitted), squared += joints[j].squaredNorm();
    }
    const double scale = in[r].radius * (squared > 0 ? along / squared : 1.0);
    for (Eigen::Vector3d& p : joints) p *= scale;
    return joints;
  };
  body::JointPositions joints = reading(0);
  if (readings > 1) {  // the mirrored reading, mirrored back
    const body::JointPositions mirrored = reading(1);
    for (int j = 0; j < J; ++j) {
      const Eigen::Vector3d& q = mirrored[body::mirroredJoint(j)];
      joints[j] = 0.5 * (joints[j] + Eigen::Vector3d(-q.x(), q.y(), q.z()));
    }
  }
  return joints;
}

PoseRefiner trainPoseRefiner(const PoseRefinerConfig& config, Interpreter& interpreter,
                             const synth::SynthOptions& data, std::uint64_t first_index, int threads,
                             std::ostream& log) {
  std::string why;
  if (!config.isValid(&why)) throw InputError(why);
  if (!config.enabled()) throw InputError("pose_refiner config: samples must be > 0 to train a pose refiner");
  const auto start = std::chrono::steady_clock::now();
  auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };

  // The answers, once: `threads` workers take the sketches in turn, each
  // answer stored at its index. A sketch that draws nothing or that the
  // interpreter refuses is left out.
  const int N = config.samples;
  std::vector<std::array<float, kRefinerInputs>> inputs(N);
  std::vector<std::array<float, kOutputs>> targets(N);
  std::vector<char> kept(N, 0);
  std::atomic<int> next{0}, done{0};
  std::mutex log_mutex;
  const int every = std::max(1, N / 20);
  auto work = [&] {
    synth::SampleGenerator generator(data);
    InterpretOptions options;
    options.pose_refiner = false;
    options.max_alternatives = 0;  // they leave the answer as it is
    for (int n; (n = next++) < N;) {
      const synth::SyntheticSample s = generator.generate(first_index + std::uint64_t(n));
      if (!s.drawn.rendered.sketch.strokes.empty()) {
        try {
          const InterpretResult answer = interpreter.interpret(s.drawn.rendered.sketch, options);
          inputs[n] = refinerInput(answer).features;
          targets[n] = refinerTarget(
              body::forwardKinematics(body::Skeleton::fromShape(s.body.shape), s.camera_pose).position);
          kept[n] = 1;
        } catch (const InputError&) {
          // An unreadable sketch teaches nothing; the others still count.
        }
      }
      const int finished = ++done;
      if (finished % every == 0 || finished == N) {
        const std::lock_guard<std::mutex> lock(log_mutex);
        const double rate = finished / std::max(seconds(), 1e-9);
        log << "pose refiner: " << finished << "/" << N << " sketches interpreted (" << int(rate)
            << " a second)  ETA " << detail::clock((N - finished) / std::max(rate, 1e-9)) << std::endl;
      }
    }
  };
  std::vector<std::thread> workers;
  for (int t = 0; t < std::max(1, threads); ++t) workers.emplace_back(work);
  for (std::thread& w : workers) w.join();
  torch::set_num_threads(std::max(1, threads));  // the interpreter may have set one per worker
  std::vector<int> order;
  for (int n = 0; n < N; ++n) {
    if (kept[n]) order.push_back(n);
  }
  const int M = int(order.size());
  if (M < config.batch) {
    throw InputError("pose refiner: only " + std::to_string(M) + " of " + std::to_string(N) +
                     " sketches could be read, fewer than a batch; give more samples");
  }

  PoseRefiner refiner(config.hidden, config.dropout);
  torch::optim::AdamW optimizer(refiner->parameters(),
                                torch::optim::AdamWOptions(config.learning_rate).weight_decay(config.weight_decay));
  const int B = config.batch, per_epoch = M / B, total = per_epoch * config.epochs;
  std::mt19937_64 rng(first_index * 31 + 7);
  std::vector<float> x(size_t(B) * kRefinerInputs), y(size_t(B) * kOutputs);
  const double training_start = seconds();
  double running = 0;
  refiner->train();
  for (int step = 0; step < total; ++step) {
    if (step % per_epoch == 0) std::shuffle(order.begin(), order.end(), rng);
    const double lr = detail::cosineDecay(config.learning_rate, config.min_learning_rate, double(step) / total);
    for (auto& group : optimizer.param_groups()) static_cast<torch::optim::AdamWOptions&>(group.options()).lr(lr);
    for (int b = 0; b < B; ++b) {
      const int n = order[size_t(step % per_epoch) * B + b];
      std::memcpy(&x[size_t(b) * kRefinerInputs], inputs[n].data(), sizeof(float) * kRefinerInputs);
      std::memcpy(&y[size_t(b) * kOutputs], targets[n].data(), sizeof(float) * kOutputs);
    }
    const torch::Tensor predicted = refiner->forward(torch::from_blob(x.data(), {B, kRefinerInputs}));
    // The mean joint distance, in radii.
    const torch::Tensor loss = (predicted - torch::from_blob(y.data(), {B, J, 3})).norm(2, 2).mean();
    optimizer.zero_grad();
    loss.backward();
    optimizer.step();
    const double value = loss.item<double>();
    running = step == 0 ? value : 0.98 * running + 0.02 * value;
    if ((step + 1) % config.log_every == 0 || step + 1 == total) {
      const double rate = double(step + 1) * B / std::max(seconds() - training_start, 1e-9);
      char line[200];
      std::snprintf(line, sizeof line, "pose refiner: step %d/%d  loss %.4f  lr %.1e  %.0f samples/s  ETA %s",
                    step + 1, total, running, lr, rate, detail::clock((total - step - 1) * double(B) / rate).c_str());
      log << line << std::endl;
    }
  }
  refiner->eval();
  log << "pose refiner: " << M << " answers, trained in " << detail::clock(seconds()) << "\n";
  return refiner;
}

}  // namespace mannequin::interpret
