// The Sketch Interpreter network (paper, section 3.3), compact enough to
// train from scratch on two CPU cores.
//
//   raster [B, 1, S, S]  (S = 128; 0 paper .. 1 ink; sketch::Rasterizer)
//     -> residual encoder to S/16, decoder with skips back to S/4 = M
//        (with heatmap_stride 2, one more stage to S/2 for the heatmaps)
//     -> heatmaps [B, 24, H, H] (H = S / heatmap_stride)  -> soft-argmax
//        joints [B, 24, 2] in [-1, 1] (x right, y down, over the raster)
//        and confidence [B, 24]
//     -> part masks [B, 17, M, M] (0 background, 1 + BodyPart)
//     -> lifter (MLP on the joints, their confidence, the pooled part masks
//        and the pooled encoder features)
//        -> rotations [B, 24, 6]: the 6D representation (first two columns
//           of each rotation matrix) of the global orientation in the camera
//           frame and the 23 parent-relative joint rotations
//        -> shape [B, 7]: body::BodyShape fields, normalised (shapeToVector)
//     -> depth signs (if config.depth_signs) [B, 24]: logit that bone
//        parent(j) -> j points toward the viewer, from decoder features
//        sampled at both ends and the middle of the drawn bone (end caps,
//        overlaps) plus the lifter's global reading; index 0 unused
#pragma once

#include <array>
#include <string>

#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include "mannequin/body/body.h"

namespace mannequin::interpret {

inline constexpr int kMaskClasses = 1 + body::kBodyPartCount;  // background + parts
inline constexpr int kShapeSize = 7;

struct NetworkConfig {
  int raster_size = 128;  // input S; part masks are S / 4
  // Raster pixels per heatmap cell: 4 (S / 4, every model up to v15), or 2
  // (S / 2: a decoder stage more, 16 channels on the stem's features, for
  // finer 2D joints; the 2D reading limits both the 2D and the depth error).
  int heatmap_stride = 4;
  std::array<int, 4> widths = {32, 64, 112, 160};  // encoder widths at S/4, S/8, S/16 (and the stem's)
  int lifter_hidden = 512;
  int lifter_layers = 2;  // hidden layers of lifter_hidden units (1 to 6)
  // "features": the lifter also reads the encoder's pooled features (end to
  // end); "proxies": only joints, confidence and part masks (STRAPS-like).
  std::string lifter_input = "features";
  // Local features at the detected joints for the lifter, and the depth-sign
  // head (architecture 2b: the signs decide most of the 3D error). Off in
  // models trained before it existed.
  bool depth_signs = false;
  // With depth_signs: the lifter also reads the decoder's features at each
  // bone's midpoint, where the sketch shows which stroke is drawn over which
  // and how the cylinder narrows. interpreter-v10 tried it and read worse
  // than v9 without it (docs/model-card.md, "Next steps"); off by default.
  bool bone_features = false;
  // The convolutional trunk's arithmetic: "float32", or "bfloat16" (CPU
  // autocast; weights, heads, soft-argmax and lifter stay float32), about
  // twice as fast to train and three times as fast to run on CPUs with
  // AVX512-BF16. Without it the trunk runs in float32 (bfloat16Available).
  std::string precision = "float32";

  int heatmapSize() const { return raster_size / heatmap_stride; }
  int maskSize() const { return raster_size / 4; }
  bool isValid(std::string* why = nullptr) const;
  nlohmann::json toJson() const;
  static NetworkConfig fromJson(const nlohmann::json& j);
};

struct NetworkOutput {
  torch::Tensor heatmap_logits;  // [B, 24, H, H], H = config.heatmapSize()
  torch::Tensor joints;          // [B, 24, 2], soft-argmax, [-1, 1] over the raster
  torch::Tensor confidence;      // [B, 24], probability mass within 6 raster px of the peak
  torch::Tensor mask_logits;     // [B, 17, M, M], M = config.maskSize()
  torch::Tensor rotations6d;     // [B, 24, 6]
  torch::Tensor shape;           // [B, 7]
  torch::Tensor depth_sign_logits;  // [B, 24], or undefined without config.depth_signs
};

class InterpreterNetImpl : public torch::nn::Module {
 public:
  explicit InterpreterNetImpl(const NetworkConfig& config);
  NetworkOutput forward(const torch::Tensor& raster);
  const NetworkConfig& config() const { return config_; }

 private:
  NetworkConfig config_;
  bool bfloat16_trunk_;  // precision "bfloat16" and the CPU has it
  torch::nn::Sequential stem_{nullptr}, down1_{nullptr}, down2_{nullptr}, down3_{nullptr};
  torch::nn::Sequential up2_{nullptr}, up1_{nullptr}, up0_{nullptr};  // up0_: heatmap_stride 2 only
  torch::nn::Conv2d heatmap_head_{nullptr}, mask_head_{nullptr}, feature_squeeze_{nullptr};
  torch::nn::Sequential lifter_{nullptr};
  torch::nn::Sequential sign_head_{nullptr};  // per bone, shared weights
};
TORCH_MODULE(InterpreterNet);

// True if this CPU does bfloat16 arithmetic natively (AVX512-BF16), the
// condition for NetworkConfig::precision "bfloat16" to take effect.
bool bfloat16Available();

// Soft-argmax of joint heatmaps: logits [B, J, H, H] -> joints [B, J, 2] in
// [-1, 1] over the raster (x right, y down), the probability-weighted mean
// of the cell centres. window_cells 0 takes the whole map, as the network
// does in training; w > 0 only the (2w + 1)^2 cells around each map's peak,
// so a heatmap split between two strokes (a left/right doubt) gives a joint
// on the stronger one, not between them.
torch::Tensor softArgmax(const torch::Tensor& heatmap_logits, int window_cells = 0);

// The soft-argmax over the (2w + 1)^2 cells around given points instead of
// each map's peak (w = window_cells): logits [B, J, H, H], centres [B, J, 2]
// in [-1, 1] (x right, y down) -> joints [B, J, 2] in the same frame, and
// mass [B, J], the probability those cells hold (a map with none there
// answers its centre). The interpreter reads each joint again near the fit.
struct WindowedJoints {
  torch::Tensor joints, mass;
};
WindowedJoints softArgmaxNear(const torch::Tensor& heatmap_logits, const torch::Tensor& centres, int window_cells);

// Decoder features sampled at points: features [B, C, H, W], points
// [B, N, 2] in [-1, 1] (x right, y down) -> [B, N, C] (bilinear).
torch::Tensor sampleFeatures(const torch::Tensor& features, const torch::Tensor& points);

// 6D -> rotation matrices: [..., 6] -> [..., 3, 3] (Gram-Schmidt; columns).
torch::Tensor rotationFrom6d(const torch::Tensor& r6);
// Rotation matrices -> 6D: [..., 3, 3] -> [..., 6].
torch::Tensor rotationTo6d(const torch::Tensor& m);

// Batched forward kinematics: local rotations [B, 24, 3, 3] (index 0 the
// global orientation) and rest offsets [B, 24, 3] (body::Skeleton::offset)
// -> joint positions [B, 24, 3] relative to the pelvis, in the frame of
// the global orientation.
torch::Tensor forwardKinematics(const torch::Tensor& rotations, const torch::Tensor& offsets);

// BodyShape <-> the network's normalised 7-vector.
std::array<float, kShapeSize> shapeToVector(const body::BodyShape& shape);
body::BodyShape shapeFromVector(const float* v);

}  // namespace mannequin::interpret
