#include "mannequin/interpret/training.h"

#include "config_fields.h"
#include "heatmap_grid.h"
#include "training_loop.h"

#include <cairo.h>
#include <malloc.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <limits>
#include <mutex>
#include <numbers>
#include <sstream>
#include <string>
#include <thread>

#include "mannequin/core/error.h"
#include "mannequin/core/png.h"
#include "mannequin/interpret/interpreter.h"
#include "mannequin/synth/sample.h"

namespace mannequin::interpret {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// One batch of inputs and targets (shapes in the comments).
struct Batch {
  torch::Tensor raster;     // [B, 1, S, S]
  torch::Tensor joints2d;   // [B, 24, 2] in [-1, 1] over the raster
  torch::Tensor masks;      // [B, H, H] int64 labels
  torch::Tensor rotations;  // [B, 24, 3, 3] camera-frame global orientation, then local rotations
  torch::Tensor joints3d;   // [B, 24, 3] camera frame, metres, relative to the pelvis
  torch::Tensor offsets;    // [B, 24, 3] rest offsets of each sample's shape
  torch::Tensor shape;      // [B, 7]
};

// The pose sampler's options a config asks for: one mapping for the
// training data and for the config's own validation.
synth::PoseSamplerOptions poseSamplerOptions(const TrainConfig& c) {
  synth::PoseSamplerOptions o;
  o.shape_sigma = c.shape_sigma;
  o.key_pose_set = c.key_pose_set;
  o.key_poses = c.key_poses;
  o.held_out_poses = c.held_out_poses;
  o.core_pose_weight = c.core_pose_weight;
  o.allow_key_pose_contacts = c.allow_key_pose_contacts;
  return o;
}

}  // namespace

synth::SynthOptions trainingSynthOptions(const TrainConfig& c, std::uint64_t seed) {
  synth::SynthOptions o;
  o.seed = seed;
  o.augment = synth::AugmentOptions::preset_named(c.augment);
  o.augment.severity *= c.severity;
  o.hidden_lines_probability = c.hidden_lines_probability;
  o.primitives.two_piece_torso = c.two_piece_torso;
  o.cameras.front_share = c.camera_front_share;
  o.cameras.three_quarter_share = c.camera_three_quarter_share;
  o.poses = poseSamplerOptions(c);
  o.raster = true;
  o.raster_options.size = c.network.raster_size;
  o.mask_size = c.network.maskSize();
  return o;
}

namespace {

// The config with the network at another raster size: what progressive
// resizing's early steps train, and what their sizes are checked against.
TrainConfig atRasterSize(TrainConfig c, int raster_size) {
  c.network.raster_size = raster_size;
  return c;
}

// Synthesises batches in a background thread, in order of step. A sample's
// sketch depends on its index alone; the step picks the raster size.
class BatchProducer {
 public:
  BatchProducer(const TrainConfig& c, int first_step)
      : config_(c),
        generator_(trainingSynthOptions(c, c.seed)),
        early_generator_(trainingSynthOptions(atRasterSize(c, c.early_raster_size), c.seed)),
        next_step_(first_step) {
    thread_ = std::thread([this] { run(); });
  }
  ~BatchProducer() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  Batch next() {
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait(lock, [this] { return !queue_.empty() || error_; });
    if (error_) throw *error_;
    Batch b = std::move(queue_.front());
    queue_.pop_front();
    cv_.notify_all();
    return b;
  }

 private:
  void run() {
    try {
      for (;;) {
        Batch b = make(next_step_++);
        std::unique_lock<std::mutex> lock(mutex_);
        cv_.wait(lock, [this] { return queue_.size() < 3 || stop_; });
        if (stop_) return;
        queue_.push_back(std::move(b));
        cv_.notify_all();
      }
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(mutex_);
      error_ = std::make_unique<std::runtime_error>(e.what());
      cv_.notify_all();
    }
  }

  Batch make(int step) {
    const bool early = step < config_.early_raster_steps;
    synth::SampleGenerator& generator = early ? early_generator_ : generator_;
    const synth::SynthOptions& sizes = generator.options();
    const int B = config_.batch, S = sizes.raster_options.size, H = sizes.mask_size;
    Batch b;
    b.raster = torch::zeros({B, 1, S, S});
    b.joints2d = torch::zeros({B, body::kJointCount, 2});
    b.masks = torch::zeros({B, H, H}, torch::kLong);
    b.rotations = torch::zeros({B, body::kJointCount, 3, 3});
    b.joints3d = torch::zeros({B, body::kJointCount, 3});
    b.offsets = torch::zeros({B, body::kJointCount, 3});
    b.shape = torch::zeros({B, kShapeSize});
    // Sample indices are step * B + i; an index whose sketch came out empty
    // is replaced by one from a range no other step uses.
    std::uint64_t spare = (std::uint64_t(1) << 40) + std::uint64_t(step) * B * 4;
    for (int i = 0; i < B; ++i) {
      synth::SyntheticSample s = generator.generate(std::uint64_t(step) * B + i);
      while (s.raster.pixels.empty()) s = generator.generate(spare++);
      std::memcpy(b.raster[i].data_ptr<float>(), s.raster.pixels.data(), sizeof(float) * S * S);
      auto j2 = b.joints2d.accessor<float, 3>();
      auto j3 = b.joints3d.accessor<float, 3>();
      auto off = b.offsets.accessor<float, 3>();
      auto rot = b.rotations.accessor<float, 4>();
      const body::Skeleton skeleton = body::Skeleton::fromShape(s.body.shape);
      for (int j = 0; j < body::kJointCount; ++j) {
        const Eigen::Vector2d p = s.to_raster.apply(s.drawn.rendered.joints_image[j]) / S * 2.0 - Eigen::Vector2d::Ones();
        j2[i][j][0] = float(p.x());
        j2[i][j][1] = float(p.y());
        const Eigen::Matrix3d R = s.camera_pose.rotation[j].toRotationMatrix();
        for (int r = 0; r < 3; ++r) {
          for (int c = 0; c < 3; ++c) rot[i][j][r][c] = float(R(r, c));
          j3[i][j][r] = float(s.drawn.rendered.joints_camera[j][r]);
          off[i][j][r] = float(skeleton.offset[j][r]);
        }
      }
      auto m = b.masks.accessor<int64_t, 3>();
      for (int y = 0; y < H; ++y) {
        for (int x = 0; x < H; ++x) m[i][y][x] = s.masks[size_t(y) * H + x];
      }
      const auto sv = shapeToVector(s.body.shape);
      for (int k = 0; k < kShapeSize; ++k) b.shape[i][k] = sv[k];
    }
    return b;
  }

  const TrainConfig config_;
  synth::SampleGenerator generator_, early_generator_;
  int next_step_;
  std::thread thread_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Batch> queue_;
  bool stop_ = false;
  std::unique_ptr<std::runtime_error> error_;
};

struct Losses {
  torch::Tensor total, joints2d, masks, rotations, joints3d, shape, depth_signs, heatmaps;
};

// Every loss term once, in the order of log.csv's columns after "total":
// its column, its tag on the progress line, its label and colour on the
// training curve. A new loss is one more row.
struct LossTerm {
  const char* column;
  const char* tag;
  const char* label;
  torch::Tensor Losses::*value;
  double rgb[3];
};
const LossTerm kLossTerms[] = {
    {"joints2d", "j2d", "joints2d", &Losses::joints2d, {0.85, 0.2, 0.2}},
    {"masks", "mask", "masks", &Losses::masks, {0.2, 0.5, 0.85}},
    {"rotations", "rot", "rotations", &Losses::rotations, {0.2, 0.65, 0.3}},
    {"joints3d", "j3d", "joints3d", &Losses::joints3d, {0.9, 0.55, 0.1}},
    {"shape", "shape", "shape", &Losses::shape, {0.55, 0.35, 0.7}},
    {"depth_signs", "sign", "depth signs", &Losses::depth_signs, {0.4, 0.4, 0.4}},
    {"heatmaps", "hm", "heatmaps", &Losses::heatmaps, {0.1, 0.7, 0.75}},
};
constexpr int kLossTermCount = sizeof kLossTerms / sizeof kLossTerms[0];

// Bone parent(j) -> j for every joint (the pelvis points at itself).
torch::Tensor parentIndex() {
  std::vector<int64_t> parent(body::kJointCount, 0);
  for (int j = 1; j < body::kJointCount; ++j) parent[j] = body::jointParent(j);
  return torch::tensor(parent, torch::kLong);
}

Losses computeLosses(const NetworkOutput& out, const Batch& b, const LossWeights& w) {
  namespace F = torch::nn::functional;
  Losses l;
  l.joints2d = F::smooth_l1_loss(out.joints, b.joints2d, F::SmoothL1LossFuncOptions().beta(0.02));
  l.masks = F::cross_entropy(out.mask_logits, b.masks);
  const torch::Tensor R = rotationFrom6d(out.rotations6d);
  l.rotations = (R - b.rotations).pow(2).sum({2, 3}).mean();
  l.joints3d = (forwardKinematics(R, b.offsets) - b.joints3d).abs().sum(2).mean();
  l.shape = (out.shape - b.shape).pow(2).mean();
  if (out.depth_sign_logits.defined()) {
    const torch::Tensor bone = b.joints3d - b.joints3d.index_select(1, parentIndex());  // [B, 24, 3]
    const torch::Tensor dz = bone.select(2, 2).slice(1, 1);
    const torch::Tensor out_of_plane = (dz.abs() / bone.norm(2, 2).slice(1, 1).clamp_min(1e-6)).clamp(0, 1);
    const torch::Tensor ce = F::binary_cross_entropy_with_logits(
        out.depth_sign_logits.slice(1, 1), (dz > 0).to(torch::kFloat),
        F::BinaryCrossEntropyWithLogitsFuncOptions().reduction(torch::kNone));
    l.depth_signs = (out_of_plane * ce).sum() / out_of_plane.sum().clamp_min(1e-6);
  } else {
    l.depth_signs = torch::zeros({});
  }
  l.heatmaps = w.heatmaps > 0 ? heatmapDivergence(out.heatmap_logits, b.joints2d) : torch::zeros({});
  l.total = w.joints2d * l.joints2d + w.masks * l.masks + w.rotations * l.rotations + w.joints3d * l.joints3d +
            w.shape * l.shape + w.depth_signs * l.depth_signs + w.heatmaps * l.heatmaps;
  return l;
}

}  // namespace

torch::Tensor heatmapDivergence(const torch::Tensor& heatmap_logits, const torch::Tensor& joints) {
  const int64_t B = heatmap_logits.size(0), J = heatmap_logits.size(1), H = heatmap_logits.size(2);
  // Sigma one cell.
  const torch::Tensor grid = detail::heatmapCellCentres(H, heatmap_logits.options());
  const double sigma = 2.0 / H;
  auto profile = [&](const torch::Tensor& coordinate) {  // [B, J] -> [B, J, H], normalised
    const torch::Tensor p = torch::exp(-(grid.view({1, 1, H}) - coordinate.unsqueeze(2)).pow(2) / (2 * sigma * sigma));
    return p / p.sum(2, true).clamp_min(1e-12);
  };
  const torch::Tensor target =
      (profile(joints.select(2, 1)).unsqueeze(3) * profile(joints.select(2, 0)).unsqueeze(2)).view({B, J, H * H});
  const torch::Tensor log_p = torch::log_softmax(heatmap_logits.reshape({B, J, H * H}), 2);
  return (target * (torch::log(target.clamp_min(1e-12)) - log_p)).sum(2).mean();
}

namespace {

// libtorch's CPU tensors come from malloc. A training step's activations
// are buffers of several MB each, which glibc serves by mmap and unmaps at
// free, so every step faulted its gigabytes of pages in afresh (a third of
// the step's time in the kernel). Served from the heap and kept there, the
// pages are reused from step to step; the process holds its peak instead.
void keepLargeBuffersForReuse() {
  mallopt(M_MMAP_THRESHOLD, 32 << 20);  // glibc's largest
  mallopt(M_TRIM_THRESHOLD, std::numeric_limits<int>::max());
}

double learningRate(const TrainConfig& c, int step) {
  if (step < c.warmup_steps) return c.learning_rate * (step + 1) / c.warmup_steps;
  const double t = double(step - c.warmup_steps) / std::max(1, c.steps - c.warmup_steps);
  return detail::cosineDecay(c.learning_rate, c.min_learning_rate, t);
}

// Copies parameters and buffers (batch-norm statistics) whose names and
// shapes match; answers how many tensors were copied.
int copyMatchingWeights(const torch::nn::Module& from, torch::nn::Module& to) {
  torch::NoGradGuard no_grad;
  int copied = 0;
  auto copy = [&](const torch::OrderedDict<std::string, torch::Tensor>& source,
                  torch::OrderedDict<std::string, torch::Tensor> target) {
    for (auto& item : target) {
      const torch::Tensor* s = source.find(item.key());
      if (s && s->sizes() == item.value().sizes()) {
        item.value().copy_(*s);
        ++copied;
      }
    }
  };
  copy(from.named_parameters(), to.named_parameters());
  copy(from.named_buffers(), to.named_buffers());
  return copied;
}

// Module::to(dtype) would also turn batch norm's integer step counts into
// floats; only the weights and running statistics change type here.
void castFloatingTensors(torch::nn::Module& module, torch::ScalarType type) {
  torch::NoGradGuard no_grad;
  for (torch::Tensor& p : module.parameters()) p.set_data(p.to(type));
  for (torch::Tensor& b : module.buffers()) {
    if (b.is_floating_point()) b.set_data(b.to(type));
  }
}

template <typename T>
void atomicSave(const T& object, const fs::path& path) {
  const fs::path tmp = path.string() + ".tmp";
  torch::save(object, tmp.string());
  fs::rename(tmp, path);
}

// The floating-point tensors of a network that an average covers: every
// parameter, then the batch-norm running statistics (their step counts are
// integers and are taken from the trained network as they are).
std::vector<torch::Tensor> floatingTensors(InterpreterNet& net) {
  std::vector<torch::Tensor> tensors = net->parameters();
  for (const torch::Tensor& b : net->buffers()) {
    if (b.is_floating_point()) tensors.push_back(b);
  }
  return tensors;
}

// Exponential moving averages of the weights, one per decay (TrainConfig::
// ema_decays). They start at the network's weights, are held in float32
// beside it, and are saved with each checkpoint so a resumed run averages
// as an unbroken one would.
class WeightAverages {
 public:
  WeightAverages(InterpreterNet& net, std::vector<double> decays, int every) : decays_(std::move(decays)), every_(every) {
    torch::NoGradGuard no_grad;
    for (std::size_t k = 0; k < decays_.size(); ++k) {
      std::vector<torch::Tensor> copy;
      for (const torch::Tensor& t : floatingTensors(net)) copy.push_back(t.detach().clone());
      averages_.push_back(std::move(copy));
    }
  }
  bool empty() const { return decays_.empty(); }
  const std::vector<double>& decays() const { return decays_; }

  // After the optimizer's step that completed `steps_done` steps.
  void update(InterpreterNet& net, int steps_done) {
    if (empty() || steps_done % every_ != 0) return;
    torch::NoGradGuard no_grad;
    const std::vector<torch::Tensor> current = floatingTensors(net);
    for (std::size_t k = 0; k < decays_.size(); ++k) {
      const double weight = 1.0 - std::pow(decays_[k], every_);
      for (std::size_t i = 0; i < current.size(); ++i) averages_[k][i].lerp_(current[i], weight);
    }
  }

  // The network with average k's weights (and `net`'s integer buffers).
  InterpreterNet averaged(InterpreterNet& net, std::size_t k) const {
    InterpreterNet out(net->config());
    copyMatchingWeights(*net, *out);
    torch::NoGradGuard no_grad;
    const std::vector<torch::Tensor> target = floatingTensors(out);
    for (std::size_t i = 0; i < target.size(); ++i) target[i].copy_(averages_[k][i]);
    out->eval();
    return out;
  }

  void save(const fs::path& path) const {
    if (empty()) return;
    std::vector<torch::Tensor> all;
    for (const auto& a : averages_) all.insert(all.end(), a.begin(), a.end());
    atomicSave(all, path);
  }
  // False when the file is missing or holds another set of averages (the
  // averages then start again from the resumed weights).
  bool load(const fs::path& path) {
    if (empty() || !fs::exists(path)) return false;
    std::vector<torch::Tensor> all;
    torch::load(all, path.string());
    const std::size_t per = averages_.front().size();
    if (all.size() != per * decays_.size()) return false;
    for (std::size_t n = 0; n < all.size(); ++n) {
      if (all[n].sizes() != averages_[n / per][n % per].sizes()) return false;
    }
    torch::NoGradGuard no_grad;
    for (std::size_t n = 0; n < all.size(); ++n) averages_[n / per][n % per].copy_(all[n]);
    return true;
  }

 private:
  std::vector<double> decays_;
  int every_;
  std::vector<std::vector<torch::Tensor>> averages_;  // [decay][tensor], as floatingTensors orders them
};

std::string decayName(double decay) {
  std::ostringstream name;
  name << decay;
  return name.str();
}

}  // namespace

bool TrainConfig::isValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = "train config: " + m;
    return false;
  };
  if (steps < 0 || (steps == 0 && init_from.empty()) || batch < 1 || batch > 1024) {
    return fail("steps must be >= 1 (or 0 with init_from) and batch in [1, 1024]");
  }
  if (!(learning_rate > 0) || !(min_learning_rate >= 0) || warmup_steps < 0) return fail("learning rates must be > 0");
  if (threads < 1 || threads > 64 || checkpoint_every < 1 || log_every < 1) {
    return fail("threads, checkpoint_every and log_every must be >= 1");
  }
  if (!(severity >= 0 && severity <= 3) || !(hidden_lines_probability >= 0 && hidden_lines_probability <= 1)) {
    return fail("severity must be in [0, 3] and hidden_lines_probability in [0, 1]");
  }
  if (!(camera_front_share >= 0 && camera_three_quarter_share >= 0 &&
        camera_front_share + camera_three_quarter_share <= 1)) {
    return fail("camera_front_share and camera_three_quarter_share must be >= 0 and add up to at most 1");
  }
  synth::PoseSamplerOptions sigma_only;  // its own rule decides the range
  sigma_only.shape_sigma = shape_sigma;
  if (!sigma_only.isValid()) return fail("shape_sigma must be in [0, 0.1]");
  std::string pose_problem;
  if (!poseSamplerOptions(*this).isValid(&pose_problem)) return fail(pose_problem);
  if (run_dir.empty() || model_out.empty()) return fail("run_dir and model_out must be set");
  if (ema_every < 1 || std::any_of(ema_decays.begin(), ema_decays.end(), [](double d) { return !(d > 0 && d < 1); })) {
    return fail("ema_decays must each be in (0, 1) and ema_every >= 1");
  }
  if (early_raster_steps < 0 || early_raster_steps > steps) return fail("early_raster_steps must be in [0, steps]");
  if (!atRasterSize(*this, early_raster_size).network.isValid()) {
    return fail("early_raster_size must be a multiple of 16 in [64, 256]");
  }
  if (!joint_lifter.isValid(why) || !pose_refiner.isValid(why)) return false;
  return network.isValid(why);
}

// Every plain field of a config with its JSON key, for both directions of
// the conversion (the network has its own, NetworkConfig::toJson).
template <typename Config, typename Visit>
void visitFields(Config& c, Visit&& visit) {
  visit("name", c.name);
  visit("seed", c.seed);
  visit("steps", c.steps);
  visit("batch", c.batch);
  visit("learning_rate", c.learning_rate);
  visit("min_learning_rate", c.min_learning_rate);
  visit("warmup_steps", c.warmup_steps);
  visit("augment", c.augment);
  visit("severity", c.severity);
  visit("hidden_lines_probability", c.hidden_lines_probability);
  visit("two_piece_torso", c.two_piece_torso);
  visit("camera_front_share", c.camera_front_share);
  visit("camera_three_quarter_share", c.camera_three_quarter_share);
  visit("shape_sigma", c.shape_sigma);
  visit("key_pose_set", c.key_pose_set);
  visit("key_poses", c.key_poses);
  visit("held_out_poses", c.held_out_poses);
  visit("core_pose_weight", c.core_pose_weight);
  visit("allow_key_pose_contacts", c.allow_key_pose_contacts);
  visit("threads", c.threads);
  visit("checkpoint_every", c.checkpoint_every);
  visit("log_every", c.log_every);
  visit("run_dir", c.run_dir);
  visit("model_out", c.model_out);
  visit("init_from", c.init_from);
  visit("ema_decays", c.ema_decays);
  visit("ema_every", c.ema_every);
  visit("early_raster_size", c.early_raster_size);
  visit("early_raster_steps", c.early_raster_steps);
}

template <typename Weights, typename Visit>
void visitLossWeights(Weights& w, Visit&& visit) {
  visit("joints2d", w.joints2d);
  visit("masks", w.masks);
  visit("rotations", w.rotations);
  visit("joints3d", w.joints3d);
  visit("shape", w.shape);
  visit("depth_signs", w.depth_signs);
  visit("heatmaps", w.heatmaps);
}

json TrainConfig::toJson() const {
  json j = json::object(), weights = json::object();
  visitFields(*this, [&](const char* key, const auto& value) { j[key] = value; });
  visitLossWeights(loss, [&](const char* key, double value) { weights[key] = value; });
  j["network"] = network.toJson();
  j["loss"] = weights;
  j["joint_lifter"] = joint_lifter.toJson();
  j["pose_refiner"] = pose_refiner.toJson();
  return j;
}

TrainConfig TrainConfig::fromJson(const json& j) {
  if (!j.is_object()) throw InputError("train config must be a JSON object");
  TrainConfig c;
  try {
    json plain = j;
    if (plain.contains("network")) c.network = NetworkConfig::fromJson(plain["network"]);
    if (plain.contains("joint_lifter")) c.joint_lifter = JointLifterConfig::fromJson(plain["joint_lifter"]);
    if (plain.contains("pose_refiner")) c.pose_refiner = PoseRefinerConfig::fromJson(plain["pose_refiner"]);
    if (plain.contains("loss")) {
      detail::readFields(plain["loss"], c.loss, [](LossWeights& w, auto&& v) { visitLossWeights(w, v); }, "train config",
                         "loss weight");
    }
    plain.erase("network");
    plain.erase("loss");
    plain.erase("joint_lifter");
    plain.erase("pose_refiner");
    detail::readFields(plain, c, [](TrainConfig& t, auto&& v) { visitFields(t, v); }, "train config", "field");
  } catch (const json::exception& e) {
    throw InputError(std::string("train config: ") + e.what());
  }
  synth::AugmentOptions::preset_named(c.augment);  // throws for an unknown preset
  std::string why;
  if (!c.isValid(&why)) throw InputError(why);
  return c;
}

namespace {

// Writes `module`'s weights in float16 into `archive` as the sub-archive
// `key`, through `stored`, an empty module of the same shape.
void writeHalfWeights(torch::serialize::OutputArchive& archive, const char* key, torch::nn::Module& module,
                      torch::nn::Module& stored) {
  copyMatchingWeights(module, stored);
  castFloatingTensors(stored, torch::kHalf);
  torch::serialize::OutputArchive sub;
  stored.save(sub);
  archive.write(key, sub);
}

}  // namespace

void saveModel(const std::string& path, InterpreterNet& net, const json& metadata, JointLifter joint_lifter,
               PoseRefiner pose_refiner) {
  // The file holds the weights in float16: half the size (the shipped model
  // must stay under 20 MB); v6 stored so read its split the same to the
  // digits eval prints, but for one depth sign of 776. loadModel widens
  // them back to float32.
  InterpreterNet stored(net->config());
  copyMatchingWeights(*net, *stored);
  castFloatingTensors(*stored, torch::kHalf);
  torch::serialize::OutputArchive archive;
  stored->save(archive);
  json meta = metadata;
  meta["network"] = net->config().toJson();
  if (joint_lifter) {
    JointLifter stored(joint_lifter->hidden(), joint_lifter->layers());
    writeHalfWeights(archive, "joint_lifter", *joint_lifter, *stored);
    meta["joint_lifter"] = {{"hidden", joint_lifter->hidden()}, {"layers", joint_lifter->layers()}};
  }
  if (pose_refiner) {
    PoseRefiner stored(pose_refiner->hidden());
    writeHalfWeights(archive, "pose_refiner", *pose_refiner, *stored);
    meta["pose_refiner"] = {{"hidden", pose_refiner->hidden()}};
  }
  meta["format"] = "mannequin-interpreter/1";
  meta["weights"] = "float16";
  archive.write("metadata", c10::IValue(meta.dump()));
  const std::string tmp = path + ".tmp";
  try {
    archive.save_to(tmp);
  } catch (const c10::Error&) {
    throw InputError("cannot write the model " + path + ": check that the folder exists and is writable");
  }
  fs::rename(tmp, path);
}

namespace {

// Opens a model file into `archive` and answers its metadata; throws
// InputError if it is missing or not a model of this program.
json openModel(const std::string& path, torch::serialize::InputArchive& archive) {
  if (!fs::exists(path)) throw InputError("model " + path + " not found (train one with `mannequin train`)");
  c10::IValue meta_value;
  try {
    archive.load_from(path);
    archive.read("metadata", meta_value);
  } catch (const c10::Error&) {
    throw InputError(path + " is not a mannequin interpreter model");
  }
  const json meta = json::parse(meta_value.toStringRef(), nullptr, false);
  if (meta.is_discarded() || meta.value("format", "") != "mannequin-interpreter/1") {
    throw InputError(path + " is not a mannequin interpreter model");
  }
  // Models before interpreter-v7 hold float32 weights and say nothing.
  const json weights = meta.value("weights", json("float32"));
  const std::string stored_as = weights.is_string() ? weights.get<std::string>() : weights.dump();
  if (stored_as != "float32" && stored_as != "float16") {
    throw InputError(path + ": weights stored as " + stored_as + ", which this program cannot read");
  }
  return meta;
}

// Reads a module's weights as stored (float16 or float32), then widens them to float32.
void loadWeights(torch::nn::Module& module, torch::serialize::InputArchive& archive, const json& meta,
                 const std::string& path) {
  const bool half = meta.value("weights", json("float32")) == "float16";
  if (half) castFloatingTensors(module, torch::kHalf);
  try {
    module.load(archive);
  } catch (const c10::Error& e) {
    throw InputError(path + ": weights do not match the network: " + std::string(e.what_without_backtrace()));
  }
  if (half) castFloatingTensors(module, torch::kFloat);
  module.eval();
}

// Reads the sub-archive `key` (a part the metadata names: "joint lifter")
// into `module`, built to the size the metadata gives.
void loadPart(torch::serialize::InputArchive& archive, const char* key, const std::string& part,
              torch::nn::Module& module, const json& meta, const std::string& path) {
  torch::serialize::InputArchive sub;
  try {
    archive.read(key, sub);
  } catch (const c10::Error&) {
    throw InputError(path + ": its metadata names a " + part + " the file does not hold");
  }
  loadWeights(module, sub, meta, path);
}

// The sizes a model's metadata gives its part `key`, read with `read`; a
// missing or wrong-typed one is an InputError naming the part.
template <typename Config, typename Read>
Config partSize(const json& meta, const char* key, const std::string& part, const std::string& path, Read read) {
  Config size;
  try {
    read(meta[key], size);
  } catch (const json::exception&) {
    throw InputError(path + ": its " + part + "'s size is not readable");
  }
  std::string why;
  if (!size.isValid(&why)) throw InputError(path + ": " + why);
  return size;
}

}  // namespace

InterpreterNet loadModel(const std::string& path, json* metadata, JointLifter* joint_lifter,
                         PoseRefiner* pose_refiner) {
  torch::serialize::InputArchive archive;
  const json meta = openModel(path, archive);
  InterpreterNet net(NetworkConfig::fromJson(meta["network"]));
  loadWeights(*net, archive, meta, path);
  if (metadata) *metadata = meta;
  if (pose_refiner) {
    *pose_refiner = nullptr;
    if (meta.contains("pose_refiner")) {
      const auto size = partSize<PoseRefinerConfig>(meta, "pose_refiner", "pose refiner", path,
                                                    [](const json& j, PoseRefinerConfig& c) {
                                                      c.hidden = j.at("hidden").get<int>();
                                                    });
      *pose_refiner = PoseRefiner(size.hidden);
      loadPart(archive, "pose_refiner", "pose refiner", **pose_refiner, meta, path);
    }
  }
  if (joint_lifter) {
    *joint_lifter = nullptr;
    if (meta.contains("joint_lifter")) {
      const auto size = partSize<JointLifterConfig>(meta, "joint_lifter", "joint lifter", path,
                                                    [](const json& j, JointLifterConfig& c) {
                                                      c.hidden = j.at("hidden").get<int>();
                                                      c.layers = j.at("layers").get<int>();
                                                    });
      *joint_lifter = JointLifter(size.hidden, size.layers);
      loadPart(archive, "joint_lifter", "joint lifter", **joint_lifter, meta, path);
    }
  }
  return net;
}

JointLifter loadJointLifter(const std::string& path) {
  JointLifter lifter{nullptr};
  loadModel(path, nullptr, &lifter);
  return lifter;
}

TrainSummary train(const TrainConfig& config, bool resume, std::ostream& log) {
  std::string why;
  if (!config.isValid(&why)) throw InputError(why);
  keepLargeBuffersForReuse();
  torch::set_num_threads(config.threads);
  torch::manual_seed(config.seed);
  const fs::path run_dir(config.run_dir);
  fs::create_directories(run_dir);
  const fs::path checkpoint = run_dir / "checkpoint.pt", optimizer_file = run_dir / "optimizer.pt",
                 state_file = run_dir / "state.json", log_csv = run_dir / "log.csv",
                 averages_file = run_dir / "ema.pt";
  // A fresh start would overwrite the run's log and, at its first
  // checkpoint, its weights: that takes --resume or another folder.
  // A run of 0 network steps leaves only its joint lifter, which counts too.
  if (!resume && (fs::exists(state_file) || fs::exists(run_dir / "joint-lifter.pt"))) {
    std::ifstream in(state_file);
    const json state = json::parse(in, nullptr, false);
    const std::string at = state.is_object() && state.contains("step") ? " at step " + state["step"].dump() : "";
    throw InputError(run_dir.string() + " already holds a run" + at +
                     ": add --resume to continue it, or give another --run-dir (or remove the folder) to start anew");
  }
  // Phase 1, the joint lifter: minutes, and reused when a run resumes.
  JointLifter joint_lifter{nullptr};
  double lifter_seconds = 0;
  if (config.joint_lifter.enabled()) {
    const fs::path lifter_file = run_dir / "joint-lifter.pt", lifter_state = run_dir / "joint-lifter.json";
    joint_lifter = JointLifter(config.joint_lifter.hidden, config.joint_lifter.layers);
    if (resume && fs::exists(lifter_file) && fs::exists(lifter_state)) {
      torch::load(joint_lifter, lifter_file.string());
      std::ifstream in(lifter_state);
      const json state = json::parse(in, nullptr, false);
      lifter_seconds = state.is_object() ? state.value("seconds", 0.0) : 0.0;
      log << "joint lifter: trained before, read from " << lifter_file.string() << "\n";
    } else {
      const auto lifter_start = std::chrono::steady_clock::now();
      joint_lifter = trainJointLifter(config.joint_lifter, trainingSynthOptions(config, config.seed), config.seed, log);
      lifter_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - lifter_start).count();
      atomicSave(joint_lifter, lifter_file);
      std::ofstream(lifter_state) << json{{"seconds", lifter_seconds}}.dump() << "\n";
    }
    joint_lifter->eval();
    torch::manual_seed(config.seed);  // the network starts as it would without the phase
  }
  InterpreterNet net(config.network);
  torch::optim::Adam optimizer(net->parameters(), torch::optim::AdamOptions(config.learning_rate));
  int step = 0;
  double elapsed_before = 0;
  json init_metadata;  // of init_from, read once, for the saved model's metadata
  if (resume && fs::exists(state_file)) {
    std::ifstream in(state_file);
    const json state = json::parse(in);
    step = state.at("step").get<int>();
    elapsed_before = state.value("seconds", 0.0);
    torch::load(net, checkpoint.string());
    torch::load(optimizer, optimizer_file.string());
    log << "resuming " << config.name << " at step " << step << "\n";
    if (!config.init_from.empty() && fs::exists(config.init_from)) {
      loadModel(config.init_from, &init_metadata, joint_lifter ? nullptr : &joint_lifter);
    }
  } else {
    if (!config.init_from.empty()) {
      // A model started from keeps its joint lifter unless this run trains one.
      InterpreterNet init = loadModel(config.init_from, &init_metadata, joint_lifter ? nullptr : &joint_lifter);
      const int copied = copyMatchingWeights(*init, *net);
      log << "started from " << config.init_from << ": " << copied << " tensors copied\n";
    }
    std::ofstream header(log_csv);
    header << "step,seconds,lr,total";
    for (const LossTerm& t : kLossTerms) header << "," << t.column;
    header << "\n";
    std::ofstream(run_dir / "config.json") << config.toJson().dump(2) << "\n";
  }
  // The averages start from the weights the run starts from (fresh, warm or resumed).
  WeightAverages averages(net, config.ema_decays, config.ema_every);
  if (step > 0 && !averages.empty() && !averages.load(averages_file)) {
    log << "no weight averages for these decays in " << averages_file.string()
        << ": they start again from the resumed weights\n";
  }
  net->train();
  if (step < config.early_raster_steps) {
    log << "rasters of " << config.early_raster_size << " px until step " << config.early_raster_steps << ", then "
        << config.network.raster_size << " px (the ETA reads the rate so far)\n";
  }
  BatchProducer producer(config, step);
  const auto start = std::chrono::steady_clock::now();
  const int first = step;
  double running = 0;
  std::ofstream csv(log_csv, std::ios::app);
  TrainSummary summary;
  for (; step < config.steps; ++step) {
    const double lr = learningRate(config, step);
    for (auto& group : optimizer.param_groups()) static_cast<torch::optim::AdamOptions&>(group.options()).lr(lr);
    if (step == config.early_raster_steps && step > first) {
      log << "step " << step << ": rasters now " << config.network.raster_size << " px" << std::endl;
    }
    const Batch batch = producer.next();
    const NetworkOutput out = net->forward(batch.raster);
    const Losses l = computeLosses(out, batch, config.loss);
    optimizer.zero_grad();
    l.total.backward();
    torch::nn::utils::clip_grad_norm_(net->parameters(), 5.0);
    optimizer.step();
    averages.update(net, step + 1);
    const double total = l.total.item<double>();
    running = step == first ? total : 0.95 * running + 0.05 * total;
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if ((step + 1) % config.log_every == 0 || step + 1 == config.steps) {
      const double rate = (step + 1 - first) * config.batch / std::max(seconds, 1e-9);
      const double eta = (config.steps - step - 1) * config.batch / std::max(rate, 1e-9);
      std::string terms;
      for (const LossTerm& t : kLossTerms) {
        char term[48];
        std::snprintf(term, sizeof term, "%s%s %.4g", terms.empty() ? "" : " ", t.tag, (l.*t.value).item<double>());
        terms += term;
      }
      char line[400];
      std::snprintf(line, sizeof line, "step %d/%d  loss %.4f [%s]  lr %.1e  %.1f samples/s  ETA %s", step + 1,
                    config.steps, running, terms.c_str(), lr, rate, detail::clock(eta).c_str());
      log << line << std::endl;
      csv << step + 1 << "," << elapsed_before + seconds << "," << lr << "," << total;
      for (const LossTerm& t : kLossTerms) csv << "," << (l.*t.value).item<double>();
      csv << std::endl;
    }
    if ((step + 1) % config.checkpoint_every == 0 || step + 1 == config.steps) {
      atomicSave(net, checkpoint);
      atomicSave(optimizer, optimizer_file);
      averages.save(averages_file);
      std::ofstream(state_file) << json{{"step", step + 1}, {"seconds", elapsed_before + seconds}}.dump() << "\n";
      writeTrainingCurve(log_csv.string(), (run_dir / "curve.png").string());
    }
    summary.final_loss = running;
  }
  summary.steps_done = step - first;
  summary.seconds = elapsed_before + std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  net->eval();
  fs::create_directories(fs::path(config.model_out).parent_path().empty() ? fs::path(".") : fs::path(config.model_out).parent_path());
  summary.seconds += lifter_seconds;
  json metadata = {
      {"name", config.name}, {"steps", config.steps}, {"seconds", summary.seconds}, {"train_config", config.toJson()}};
  if (joint_lifter) metadata["joint_lifter_seconds"] = lifter_seconds;
  if (init_metadata.is_object()) {
    metadata["init_from"] = {{"path", config.init_from},
                             {"name", init_metadata.value("name", "")},
                             {"steps", init_metadata.value("steps", 0)},
                             {"seconds", init_metadata.value("seconds", 0.0)}};
  }
  if (averages.empty()) {
    saveModel(config.model_out, net, metadata, joint_lifter);
  } else {
    saveModel((run_dir / "final-raw.pt").string(), net, metadata, joint_lifter);
    for (std::size_t k = 0; k < averages.decays().size(); ++k) {
      InterpreterNet averaged = averages.averaged(net, k);
      json meta = metadata;
      meta["ema_decay"] = averages.decays()[k];
      const std::string path = (run_dir / ("final-ema-" + decayName(averages.decays()[k]) + ".pt")).string();
      saveModel(path, averaged, meta, joint_lifter);
      if (k == 0) fs::copy_file(path, config.model_out, fs::copy_options::overwrite_existing);
      log << "wrote " << path << "\n";
    }
  }
  if (config.pose_refiner.enabled()) {
    // Phase 3, the pose refiner, on the finished model's answers to sketches
    // of the training style from sample indices the network never drew
    // (its own start at 0, its spares at 2^40).
    const auto refiner_start = std::chrono::steady_clock::now();
    json meta;
    JointLifter lifter{nullptr};
    InterpreterNet finished = loadModel(config.model_out, &meta, &lifter);
    PoseRefiner refiner{nullptr};
    {
      Interpreter interpreter(config.model_out, 1);
      synth::SynthOptions data = trainingSynthOptions(config, config.seed);
      data.raster = false;  // the interpreter draws its own
      refiner = trainPoseRefiner(config.pose_refiner, interpreter, data, std::uint64_t(1) << 41, config.threads, log);
    }
    const double refiner_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - refiner_start).count();
    summary.seconds += refiner_seconds;
    meta["pose_refiner_seconds"] = refiner_seconds;
    meta["seconds"] = summary.seconds;
    saveModel(config.model_out, finished, meta, lifter, refiner);
  }
  log << "wrote " << config.model_out << " after " << config.steps << " steps ("
      << detail::clock(summary.seconds) << ")\n";
  return summary;
}

void writeTrainingCurve(const std::string& log_csv, const std::string& png_path) {
  std::ifstream in(log_csv);
  std::string line;
  std::getline(in, line);  // header
  // step, seconds, lr, then the losses (logs from before the heatmap loss
  // have one column fewer: it reads as zero and is not drawn).
  constexpr int kLosses = 1 + kLossTermCount, kColumns = 3 + kLosses;  // step, seconds, lr, total, terms
  std::vector<std::array<double, kColumns>> rows;
  while (std::getline(in, line)) {
    std::array<double, kColumns> r{};
    std::stringstream ss(line);
    std::string cell;
    for (int k = 0; k < kColumns && std::getline(ss, cell, ','); ++k) r[k] = std::atof(cell.c_str());
    rows.push_back(r);
  }
  if (rows.size() < 2) return;
  const int W = 800, H = 420, L = 60, R = 150, T = 20, Bm = 40;
  cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_RGB24, W, H);
  cairo_t* cr = cairo_create(surface);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  const double max_step = rows.back()[0];
  double lo = 1e9, hi = -1e9;
  for (const auto& r : rows) {
    for (int k = 3; k < kColumns; ++k) {
      if (r[k] > 0) lo = std::min(lo, std::log10(r[k])), hi = std::max(hi, std::log10(r[k]));
    }
  }
  lo = std::floor(lo), hi = std::ceil(hi);
  auto X = [&](double s) { return L + (W - L - R) * s / max_step; };
  auto Y = [&](double v) { return T + (H - T - Bm) * (hi - std::log10(std::max(v, 1e-12))) / std::max(hi - lo, 1.0); };
  cairo_set_source_rgb(cr, 0.85, 0.85, 0.85);
  cairo_set_line_width(cr, 1);
  for (double e = lo; e <= hi; e += 1) {
    cairo_move_to(cr, L, Y(std::pow(10, e)));
    cairo_line_to(cr, W - R, Y(std::pow(10, e)));
  }
  cairo_stroke(cr);
  cairo_set_font_size(cr, 11);
  cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
  for (double e = lo; e <= hi; e += 1) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "1e%d", int(e));
    cairo_move_to(cr, 8, Y(std::pow(10, e)) + 4);
    cairo_show_text(cr, buf);
  }
  char steps[32];
  std::snprintf(steps, sizeof steps, "step %d", int(max_step));
  cairo_move_to(cr, W - R - 60, H - 12);
  cairo_show_text(cr, steps);
  auto label = [](int k) { return k == 0 ? "total" : kLossTerms[k - 1].label; };
  auto colour = [](int k) { return k == 0 ? std::array<double, 3>{0, 0, 0} : std::to_array(kLossTerms[k - 1].rgb); };
  for (int k = 0; k < kLosses; ++k) {
    // A loss the model does not have (all zero) is not drawn.
    if (std::none_of(rows.begin(), rows.end(), [k](const auto& r) { return r[3 + k] > 0; })) continue;
    const std::array<double, 3> rgb = colour(k);
    cairo_set_source_rgb(cr, rgb[0], rgb[1], rgb[2]);
    cairo_set_line_width(cr, k == 0 ? 2 : 1.2);
    // Smoothed over a window so the trend is readable.
    const int win = std::max<int>(1, int(rows.size() / 60));
    for (size_t i = 0; i < rows.size(); ++i) {
      double sum = 0;
      int n = 0;
      for (size_t m = (i >= size_t(win) ? i - win : 0); m <= i; ++m) sum += rows[m][3 + k], ++n;
      const double x = X(rows[i][0]), y = Y(sum / n);
      i == 0 ? cairo_move_to(cr, x, y) : cairo_line_to(cr, x, y);
    }
    cairo_stroke(cr);
    cairo_move_to(cr, W - R + 10, T + 16 + 18 * k);
    cairo_show_text(cr, label(k));
  }
  cairo_destroy(cr);
  writePngAndDestroy(surface, png_path);
}

}  // namespace mannequin::interpret
