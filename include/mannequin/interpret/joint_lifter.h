// Depth from 2D joints: a small network that reads a figure's 24 labelled
// image-plane joints and says how far each one is in front of or behind the
// pelvis.
//
// Labelled 2D joints carry most of a pose's depth: the body's proportions
// bound how long each bone is, so a short drawn bone leaves the image plane,
// and which way elbows and knees can bend, and which way the feet point,
// decide toward or away. Learning that takes no sketches at all, only poses
// and cameras (synth::samplePose, synth::sampleCamera: thousands a second,
// no rendering), so in minutes this network sees a million poses, each
// several times with fresh noise, where the interpreter network sees
// 656,000 sketches in its two hours. The interpreter (interpreter.h)
// blends the depth it reads from the fitted mannequin's 2D joints into the
// fit. With exact 2D joints that depth is far better than the network's;
// with the network's 2D reading it adds about a millimetre on the limbs,
// more the better that reading is (docs/model-card.md, "The joint lifter";
// the shipped interpreter-v15 has one).
//
// Frame and units, in and out: image-plane joints x right, y up, relative
// to the pelvis, divided by the figure's 2D radius r (the RMS distance of
// the 24 joints from the pelvis); out, each joint's depth z (toward the
// viewer) relative to the pelvis, in units of r.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <string>

#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include "mannequin/body/body.h"
#include "mannequin/synth/sample.h"

namespace mannequin::interpret {

// A figure's 2D joints in the joint lifter's frame: pelvis-relative, y up,
// in units of `radius` (the joints' RMS distance from the pelvis in the
// input's units).
struct NormalisedJoints {
  body::JointArray<Eigen::Vector2d> xy;
  double radius = 1.0;
};

// Image points (y down, any unit) -> the lifter's frame. A figure whose
// joints all coincide gets radius 1 and zeros.
NormalisedJoints normaliseImageJoints(const body::JointArray<Eigen::Vector2d>& image);

struct JointLifterConfig {
  int hidden = 768;  // units per hidden layer
  int layers = 3;    // hidden layers (1 to 6)
  // Training: `samples` (pose, camera) pairs synthesised once, then `epochs`
  // passes over them in batches, with fresh noise in every batch. 0 epochs:
  // no joint lifter (the interpreter fits the network's own lifted depth).
  int samples = 1000000;
  int epochs = 0;
  int batch = 1024;
  double learning_rate = 1e-3, min_learning_rate = 1e-5;  // cosine decay
  // The interpreter reads the 2D joints off a drawing, so the training input
  // is made as wrong as those readings are: each 2D bone's length times
  // 1 + N(0, bone_length_noise) (the artist's proportions), Gaussian jitter
  // of up to max_jitter radii (its SD drawn uniformly per figure), and with
  // swap_probability per pair, the left and right arm's (or leg's) elbow,
  // wrist and hand (knee, ankle and foot) swapped (a left/right confusion).
  double bone_length_noise = 0.12;
  double max_jitter = 0.15;
  double swap_probability = 0.05;
  int log_every = 100;  // steps between progress lines

  bool enabled() const { return epochs > 0; }
  bool isValid(std::string* why = nullptr) const;
  nlohmann::json toJson() const;
  // Fields not given keep their defaults; throws InputError naming a bad field.
  static JointLifterConfig fromJson(const nlohmann::json& j);
};

class JointLifterImpl : public torch::nn::Module {
 public:
  JointLifterImpl(int hidden, int layers);
  // joints [B, 24, 2] (the lifter's frame) -> depths [B, 24] in radii.
  torch::Tensor forward(const torch::Tensor& joints);
  int hidden() const { return hidden_; }
  int layers() const { return layers_; }

 private:
  int hidden_, layers_;
  torch::nn::Sequential mlp_{nullptr};
};
TORCH_MODULE(JointLifter);

// Trains a joint lifter on the poses and cameras of `data` (its pose and
// camera options; nothing is drawn), deterministic from `seed`. Progress
// lines (step, loss, samples/s, ETA) go to `log`. About 7 minutes for the
// default size and 6 epochs on this machine's two cores. Throws InputError
// for an invalid config or one of 0 epochs.
JointLifter trainJointLifter(const JointLifterConfig& config, const synth::SynthOptions& data, std::uint64_t seed,
                             std::ostream& log);

// Each joint's depth for one figure, in the input's units: the lifter's
// output times joints.radius (pelvis 0). With mirror_average the lifter
// also reads the figure mirrored (x negated, left and right swapped), whose
// depths are the figure's own, and the two readings are averaged, as the
// interpreter's network and pose refiner read a sketch and its mirror image.
body::JointArray<double> liftDepth(JointLifter& lifter, const NormalisedJoints& joints, bool mirror_average = false);

}  // namespace mannequin::interpret
