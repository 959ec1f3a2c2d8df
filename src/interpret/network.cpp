#include "mannequin/interpret/network.h"

#include "config_fields.h"
#include "heatmap_grid.h"

#include <algorithm>

#include <ATen/autocast_mode.h>

#include "mannequin/core/error.h"

namespace mannequin::interpret {
namespace {

namespace nn = torch::nn;

nn::Sequential convBnRelu(int in, int out, int kernel, int stride) {
  return nn::Sequential(
      nn::Conv2d(nn::Conv2dOptions(in, out, kernel).stride(stride).padding(kernel / 2).bias(false)),
      nn::BatchNorm2d(out), nn::ReLU(true));
}

// A residual block: two 3x3 convolutions with a projected skip when the shape changes.
struct ResidualBlockImpl : nn::Module {
  nn::Conv2d c1{nullptr}, c2{nullptr}, skip{nullptr};
  nn::BatchNorm2d b1{nullptr}, b2{nullptr}, bs{nullptr};
  ResidualBlockImpl(int in, int out, int stride) {
    c1 = register_module("c1", nn::Conv2d(nn::Conv2dOptions(in, out, 3).stride(stride).padding(1).bias(false)));
    b1 = register_module("b1", nn::BatchNorm2d(out));
    c2 = register_module("c2", nn::Conv2d(nn::Conv2dOptions(out, out, 3).padding(1).bias(false)));
    b2 = register_module("b2", nn::BatchNorm2d(out));
    if (in != out || stride != 1) {
      skip = register_module("skip", nn::Conv2d(nn::Conv2dOptions(in, out, 1).stride(stride).bias(false)));
      bs = register_module("bs", nn::BatchNorm2d(out));
    }
  }
  torch::Tensor forward(const torch::Tensor& x) {
    torch::Tensor y = b2(c2(torch::relu(b1(c1(x)))));
    return torch::relu(y + (skip ? bs(skip(x)) : x));
  }
};
TORCH_MODULE(ResidualBlock);

// Within its scope the CPU's matrix products and convolutions run in
// bfloat16 (autocast casts the float32 weights on the fly). Autocast state
// is per thread, so concurrent interpretations do not see each other's.
class Bfloat16Scope {
 public:
  explicit Bfloat16Scope(bool on) : on_(on) {
    if (!on_) return;
    was_enabled_ = at::autocast::is_cpu_enabled();
    was_dtype_ = at::autocast::get_autocast_cpu_dtype();
    at::autocast::set_cpu_enabled(true);
    at::autocast::set_autocast_cpu_dtype(at::kBFloat16);
  }
  ~Bfloat16Scope() {
    if (!on_) return;
    at::autocast::set_cpu_enabled(was_enabled_);
    at::autocast::set_autocast_cpu_dtype(was_dtype_);
    if (!was_enabled_) at::autocast::clear_cache();  // the weights' casts are stale after a step
  }
  Bfloat16Scope(const Bfloat16Scope&) = delete;
  Bfloat16Scope& operator=(const Bfloat16Scope&) = delete;

 private:
  bool on_, was_enabled_ = false;
  at::ScalarType was_dtype_ = at::kBFloat16;
};

}  // namespace

bool bfloat16Available() {
#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
  return __builtin_cpu_supports("avx512bf16");
#else
  return false;
#endif
}

bool NetworkConfig::isValid(std::string* why) const {
  if (raster_size < 64 || raster_size > 256 || raster_size % 16 != 0) {
    if (why) *why = "network: raster_size must be a multiple of 16 in [64, 256]";
    return false;
  }
  if (std::any_of(widths.begin(), widths.end(), [](int w) { return w < 8 || w > 512; }) || lifter_hidden < 32 ||
      lifter_layers < 1 || lifter_layers > 6) {
    if (why) *why = "network: widths must be in [8, 512], lifter_hidden >= 32 and lifter_layers in [1, 6]";
    return false;
  }
  if (heatmap_stride != 2 && heatmap_stride != 4) {
    if (why) *why = "network: heatmap_stride must be 2 or 4 (raster pixels per heatmap cell)";
    return false;
  }
  if (bone_features && !depth_signs) {
    if (why) *why = "network: bone_features needs depth_signs (the features at the joints)";
    return false;
  }
  if (lifter_input != "features" && lifter_input != "proxies") {
    if (why) *why = "network: lifter_input must be \"features\" or \"proxies\"";
    return false;
  }
  if (precision != "float32" && precision != "bfloat16") {
    if (why) *why = "network: precision must be \"float32\" or \"bfloat16\"";
    return false;
  }
  return true;
}

namespace {

// Every field with its JSON key, for both directions of the conversion.
template <typename Config, typename Visit>
void visitNetworkFields(Config& c, Visit&& visit) {
  visit("raster_size", c.raster_size);
  visit("widths", c.widths);
  visit("lifter_hidden", c.lifter_hidden);
  visit("lifter_layers", c.lifter_layers);
  visit("lifter_input", c.lifter_input);
  visit("depth_signs", c.depth_signs);
  visit("bone_features", c.bone_features);
  visit("precision", c.precision);
  visit("heatmap_stride", c.heatmap_stride);
}

}  // namespace

nlohmann::json NetworkConfig::toJson() const {
  nlohmann::json j = nlohmann::json::object();
  visitNetworkFields(*this, [&](const char* key, const auto& value) { j[key] = value; });
  return j;
}

NetworkConfig NetworkConfig::fromJson(const nlohmann::json& j) {
  NetworkConfig c;
  detail::readFields(j, c, [](NetworkConfig& n, auto&& v) { visitNetworkFields(n, v); }, "network config", "field");
  std::string why;
  if (!c.isValid(&why)) throw InputError(why);
  return c;
}

InterpreterNetImpl::InterpreterNetImpl(const NetworkConfig& c)
    : config_(c), bfloat16_trunk_(c.precision == "bfloat16" && bfloat16Available()) {
  const auto [w0, w1, w2, w3] = c.widths;
  // Encoder: S -> S/2 (stem) -> S/4 -> S/8 -> S/16.
  stem_ = register_module("stem", convBnRelu(1, w0, 5, 2));
  down1_ = register_module("down1", nn::Sequential(ResidualBlock(w0, w1, 2), ResidualBlock(w1, w1, 1)));
  down2_ = register_module("down2", nn::Sequential(ResidualBlock(w1, w2, 2), ResidualBlock(w2, w2, 1)));
  down3_ = register_module("down3", nn::Sequential(ResidualBlock(w2, w3, 2), ResidualBlock(w3, w3, 1)));
  // Decoder back to S/4 with skips.
  up2_ = register_module("up2", convBnRelu(w3 + w2, w2, 3, 1));
  nn::Sequential up1 = convBnRelu(w2 + w1, w1, 3, 1);
  const nn::Sequential second = convBnRelu(w1, w1, 3, 1);
  for (const auto& m : *second) up1->push_back(m);
  up1_ = register_module("up1", up1);
  int heatmap_in = w1;
  if (c.heatmap_stride == 2) {  // S/4 -> S/2 with the stem's features as the skip
    // One convolution to 16 channels: at S/2 every channel costs a step
    // dearly (24 channels, or a second convolution, cost 30% and 53% more
    // than the S/4 network, 16 channels 26%; docs/benchmarks.md).
    constexpr int kFineChannels = 16;
    up0_ = register_module("up0", convBnRelu(w1 + w0, kFineChannels, 3, 1));
    heatmap_in = kFineChannels;
  }
  heatmap_head_ = register_module("heatmap_head", nn::Conv2d(nn::Conv2dOptions(heatmap_in, body::kJointCount, 1)));
  mask_head_ = register_module("mask_head", nn::Conv2d(nn::Conv2dOptions(w1, kMaskClasses, 1)));
  feature_squeeze_ = register_module("feature_squeeze", nn::Conv2d(nn::Conv2dOptions(w3, 32, 1)));
  const int pooled = 8;  // proxies and features are pooled to 8 x 8
  int lifter_in = body::kJointCount * 3 + kMaskClasses * pooled * pooled;
  if (c.lifter_input == "features") lifter_in += 32 * pooled * pooled;
  int lifter_out = body::kJointCount * 6 + kShapeSize;
  if (c.depth_signs) {
    lifter_in += body::kJointCount * w1;  // decoder features at each detected joint
    if (c.bone_features) lifter_in += body::kJointCount * w1;  // and at each bone's midpoint
    lifter_out += body::kJointCount;      // a global depth-sign reading per bone
    // Per bone: features at parent, child and midpoint, both ends' image
    // positions, and which bone it is.
    sign_head_ = register_module(
        "sign_head", nn::Sequential(nn::Linear(3 * w1 + 4 + body::kJointCount, 128), nn::ReLU(true),
                                    nn::Linear(128, 64), nn::ReLU(true), nn::Linear(64, 1)));
  }
  // Named 0, 1, ... as a Sequential numbers them, so models with the
  // default two hidden layers keep their weight names.
  nn::Sequential lifter(nn::Linear(lifter_in, c.lifter_hidden), nn::ReLU(true));
  for (int k = 1; k < c.lifter_layers; ++k) {
    lifter->push_back(nn::Linear(c.lifter_hidden, c.lifter_hidden));
    lifter->push_back(nn::ReLU(true));
  }
  lifter->push_back(nn::Linear(c.lifter_hidden, lifter_out));
  lifter_ = register_module("lifter", lifter);
}

namespace {

// Per map, the cells within `window_cells` of cell (row, col): [B, J, H, H]
// booleans; row and col are integer [B, J, 1, 1].
torch::Tensor cellsNear(const torch::Tensor& row, const torch::Tensor& col, int64_t H, int window_cells) {
  const torch::Tensor cells = torch::arange(H, row.options());
  return ((cells.view({1, 1, H, 1}) - row).abs() <= window_cells) &
         ((cells.view({1, 1, 1, H}) - col).abs() <= window_cells);
}

// The probability-weighted mean cell centre of maps [B, J, H, H] that sum
// to 1 -> [B, J, 2] in [-1, 1] (x right, y down).
torch::Tensor cellMean(const torch::Tensor& prob) {
  const torch::Tensor grid = detail::heatmapCellCentres(prob.size(2), prob.options());
  return torch::stack({(prob.sum(2) * grid).sum(2), (prob.sum(3) * grid).sum(2)}, 2);
}

// The soft-argmax of heatmap probabilities [B, J, H, H] -> [B, J, 2]
// (softArgmax in network.h): over the whole map, or, for window_cells > 0,
// over the cells near each map's peak with their probabilities renormalised.
torch::Tensor meanCellCentre(torch::Tensor prob, int window_cells) {
  const int64_t B = prob.size(0), J = prob.size(1), H = prob.size(2);
  if (window_cells > 0) {
    const torch::Tensor peak = prob.view({B, J, H * H}).argmax(2).view({B, J, 1, 1});
    prob = prob * cellsNear(peak.div(H, "floor"), peak.remainder(H), H, window_cells);
    prob = prob / prob.sum({2, 3}, /*keepdim=*/true);  // > 0: the peak cell is in its window
  }
  return cellMean(prob);
}

}  // namespace

NetworkOutput InterpreterNetImpl::forward(const torch::Tensor& raster) {
  namespace F = torch::nn::functional;
  torch::Tensor x3, y1, y0;  // encoder output at S/16, decoder output at S/4 (and S/2), float32
  {
    const Bfloat16Scope trunk_precision(bfloat16_trunk_);
    const torch::Tensor x0 = stem_->forward(raster);  // S/2
    const torch::Tensor x1 = down1_->forward(x0);     // S/4
    const torch::Tensor x2 = down2_->forward(x1);     // S/8
    x3 = down3_->forward(x2);                         // S/16
    auto upsample = [](const torch::Tensor& t) {
      return F::interpolate(t,
                            F::InterpolateFuncOptions().scale_factor(std::vector<double>{2, 2}).mode(torch::kNearest));
    };
    const torch::Tensor y2 = up2_->forward(torch::cat({upsample(x3), x2}, 1));
    y1 = up1_->forward(torch::cat({upsample(y2), x1}, 1));
    if (up0_) y0 = up0_->forward(torch::cat({upsample(y1), x0}, 1));
  }
  // The heads, the soft-argmax and the lifter need float32's resolution.
  x3 = x3.to(torch::kFloat);
  y1 = y1.to(torch::kFloat);

  NetworkOutput out;
  out.heatmap_logits = heatmap_head_->forward(up0_ ? y0.to(torch::kFloat) : y1);
  out.mask_logits = mask_head_->forward(y1);
  const int64_t B = raster.size(0), H = out.heatmap_logits.size(2);
  const torch::Tensor prob = torch::softmax(out.heatmap_logits.view({B, body::kJointCount, H * H}), 2)
                                 .view({B, body::kJointCount, H, H});
  out.joints = meanCellCentre(prob, 0);  // over the whole map: what the lifter learns to read
  // Confidence: probability mass in a 3 x 3 window of S/4 cells around the
  // peak (finer maps summed over their cells per S/4 cell first), so it
  // means the same at either stride. The sizes are the tensors' own: the
  // network reads any raster size (progressive resizing), not only its
  // config's.
  const int64_t M = out.mask_logits.size(2), fine = H / M;
  const torch::Tensor coarse =
      fine == 1 ? prob : F::avg_pool2d(prob, F::AvgPool2dFuncOptions(fine)) * double(fine * fine);
  out.confidence = F::max_pool2d(F::avg_pool2d(coarse, F::AvgPool2dFuncOptions(3).stride(1).padding(1)) * 9,
                                 F::MaxPool2dFuncOptions(M))
                       .view({B, body::kJointCount});

  const torch::Tensor masks = F::adaptive_avg_pool2d(torch::softmax(out.mask_logits, 1),
                                                     F::AdaptiveAvgPool2dFuncOptions({8, 8}));
  std::vector<torch::Tensor> inputs = {out.joints.flatten(1), out.confidence, masks.flatten(1)};
  if (config_.lifter_input == "features") {
    inputs.push_back(F::adaptive_avg_pool2d(torch::relu(feature_squeeze_->forward(x3)),
                                            F::AdaptiveAvgPool2dFuncOptions({8, 8}))
                         .flatten(1));
  }
  torch::Tensor at_joints, parents_xy;
  if (config_.depth_signs) {
    // Where the joints were detected, without gradients into the heatmaps
    // from the 3D losses.
    const torch::Tensor xy = out.joints.detach();
    at_joints = sampleFeatures(y1, xy);  // [B, 24, C]
    inputs.push_back(at_joints.flatten(1));
    std::vector<int64_t> parent_index(body::kJointCount, 0);
    for (int j = 1; j < body::kJointCount; ++j) parent_index[j] = body::jointParent(j);
    const torch::Tensor parents = torch::tensor(parent_index, torch::kLong);
    parents_xy = xy.index_select(1, parents);
    const torch::Tensor at_middles = sampleFeatures(y1, (xy + parents_xy) / 2);
    if (config_.bone_features) inputs.push_back(at_middles.flatten(1));
    const torch::Tensor bone_id = torch::eye(body::kJointCount, raster.options()).unsqueeze(0).expand({B, -1, -1});
    const torch::Tensor bone_in = torch::cat({at_joints.index_select(1, parents), at_joints, at_middles, parents_xy, xy, bone_id}, 2);
    out.depth_sign_logits = sign_head_->forward(bone_in.flatten(0, 1)).view({B, body::kJointCount});
  }
  const torch::Tensor lifted = lifter_->forward(torch::cat(inputs, 1));
  // Start every rotation near the identity: 6D of I is (1, 0, 0, 0, 1, 0).
  const torch::Tensor identity6d = torch::tensor({1.f, 0.f, 0.f, 0.f, 1.f, 0.f}, raster.options());
  out.rotations6d = lifted.slice(1, 0, body::kJointCount * 6).view({B, body::kJointCount, 6}) + identity6d;
  out.shape = lifted.slice(1, body::kJointCount * 6, body::kJointCount * 6 + kShapeSize);
  if (config_.depth_signs) out.depth_sign_logits = out.depth_sign_logits + lifted.slice(1, body::kJointCount * 6 + kShapeSize);
  return out;
}

torch::Tensor softArgmax(const torch::Tensor& heatmap_logits, int window_cells) {
  const int64_t B = heatmap_logits.size(0), J = heatmap_logits.size(1), H = heatmap_logits.size(2);
  return meanCellCentre(torch::softmax(heatmap_logits.view({B, J, H * H}), 2).view({B, J, H, H}), window_cells);
}

WindowedJoints softArgmaxNear(const torch::Tensor& heatmap_logits, const torch::Tensor& centres, int window_cells) {
  const int64_t B = heatmap_logits.size(0), J = heatmap_logits.size(1), H = heatmap_logits.size(2);
  const torch::Tensor prob = torch::softmax(heatmap_logits.reshape({B, J, H * H}), 2).reshape({B, J, H, H});
  const torch::Tensor cell = ((centres + 1) / 2 * H).floor().to(torch::kLong);  // [B, J, 2]: column, row
  const torch::Tensor row = cell.select(2, 1).view({B, J, 1, 1}), col = cell.select(2, 0).view({B, J, 1, 1});
  const torch::Tensor near = prob * cellsNear(row, col, H, window_cells);
  WindowedJoints out;
  out.mass = near.sum({2, 3});
  const torch::Tensor empty = (out.mass <= 0).unsqueeze(2);
  out.joints = torch::where(empty, centres, cellMean(near / out.mass.clamp_min(1e-30).view({B, J, 1, 1})));
  return out;
}

torch::Tensor sampleFeatures(const torch::Tensor& features, const torch::Tensor& points) {
  namespace F = torch::nn::functional;
  // grid_sample wants [B, N, 1, 2] and answers [B, C, N, 1]; align_corners
  // false matches the soft-argmax's pixel-centre grid.
  const torch::Tensor sampled = F::grid_sample(
      features, points.unsqueeze(2),
      F::GridSampleFuncOptions().mode(torch::kBilinear).padding_mode(torch::kBorder).align_corners(false));
  return sampled.squeeze(3).transpose(1, 2);
}

torch::Tensor rotationFrom6d(const torch::Tensor& r6) {
  namespace F = torch::nn::functional;
  const torch::Tensor a1 = r6.narrow(-1, 0, 3), a2 = r6.narrow(-1, 3, 3);
  const torch::Tensor b1 = F::normalize(a1, F::NormalizeFuncOptions().dim(-1).eps(1e-6));
  const torch::Tensor b2 = F::normalize(a2 - (b1 * a2).sum(-1, true) * b1, F::NormalizeFuncOptions().dim(-1).eps(1e-6));
  const torch::Tensor b3 = torch::cross(b1, b2, -1);
  return torch::stack({b1, b2, b3}, -1);  // columns
}

torch::Tensor rotationTo6d(const torch::Tensor& m) {
  return torch::cat({m.select(-1, 0), m.select(-1, 1)}, -1);
}

torch::Tensor forwardKinematics(const torch::Tensor& rotations, const torch::Tensor& offsets) {
  std::vector<torch::Tensor> world_rot(body::kJointCount), pos(body::kJointCount);
  world_rot[0] = rotations.select(1, 0);
  pos[0] = torch::zeros_like(offsets.select(1, 0));
  for (int j = 1; j < body::kJointCount; ++j) {
    const int p = body::jointParent(j);
    world_rot[j] = torch::matmul(world_rot[p], rotations.select(1, j));
    pos[j] = pos[p] + torch::matmul(world_rot[p], offsets.select(1, j).unsqueeze(-1)).squeeze(-1);
  }
  return torch::stack(pos, 1);
}

std::array<float, kShapeSize> shapeToVector(const body::BodyShape& s) {
  return {float((s.stature - 1.75) / 0.1), float((s.arm_length - 1) / 0.05), float((s.leg_length - 1) / 0.05),
          float((s.shoulder_width - 1) / 0.05), float((s.hip_width - 1) / 0.05), float((s.head_size - 1) / 0.05),
          float((s.girth - 1) / 0.1)};
}

body::BodyShape shapeFromVector(const float* v) {
  body::BodyShape s;
  s.stature = std::clamp(1.75 + 0.1 * v[0], 1.40, 2.10);
  s.arm_length = std::clamp(1 + 0.05 * v[1], 0.85, 1.15);
  s.leg_length = std::clamp(1 + 0.05 * v[2], 0.85, 1.15);
  s.shoulder_width = std::clamp(1 + 0.05 * v[3], 0.85, 1.20);
  s.hip_width = std::clamp(1 + 0.05 * v[4], 0.85, 1.20);
  s.head_size = std::clamp(1 + 0.05 * v[5], 0.85, 1.25);
  s.girth = std::clamp(1 + 0.1 * v[6], 0.80, 1.40);
  return s;
}

}  // namespace mannequin::interpret
