// The pose refiner: a learned last correction of the interpreter's answer.
//
// The fit lines the mannequin up with the drawn joints, and a drawing's
// joints are off in ways that repeat (a forearm drawn too long, a wrist
// read on the wrong stroke, a knee whose depth the network doubts). A
// small network that reads what the interpreter ended with (the fitted
// and the lifted joints, the detected 2D joints, their confidences and the
// depth signs) and says where each joint truly is learns those habits from
// the interpreter's own answers to training-style sketches it never saw
// in training; the interpreter then solves the pose again to its joints,
// within limits. It is trained after the network, in minutes
// (TrainConfig::pose_refiner), and ships in the model file.
//
// Frames and units: every input and output joint is relative to the pelvis
// in the camera frame (x right, y up, z toward the viewer) and divided by
// its figure's 2D radius (the RMS distance of the 24 joints from the
// pelvis in the image plane), so the refiner does not see the scale.
#pragma once

#include <array>
#include <iosfwd>
#include <string>

#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include "mannequin/body/body.h"
#include "mannequin/interpret/interpreter.h"
#include "mannequin/synth/sample.h"

namespace mannequin::interpret {

// Fitted joints (24 x 3), detected 2D joints (24 x 2), confidences (24),
// toward-viewer probabilities minus 0.5 (24), lifted joints (24 x 3).
constexpr int kRefinerInputs = 3 * body::kJointCount + 2 * body::kJointCount + body::kJointCount +
                               body::kJointCount + 3 * body::kJointCount;

struct PoseRefinerConfig {
  int hidden = 512;  // units in each of its two hidden layers
  // Training: `samples` training-style sketches interpreted once (the
  // answers are the inputs, the sketches' true joints the targets), then
  // `epochs` passes in batches. 0 samples: no refiner.
  int samples = 0;
  int epochs = 30;
  int batch = 256;
  double learning_rate = 1e-3, min_learning_rate = 1e-5;  // cosine decay
  double weight_decay = 0.01;                              // AdamW's
  double dropout = 0.1;
  int log_every = 500;  // steps between progress lines

  bool enabled() const { return samples > 0; }
  bool isValid(std::string* why = nullptr) const;
  nlohmann::json toJson() const;
  // Fields not given keep their defaults; throws InputError naming a bad field.
  static PoseRefinerConfig fromJson(const nlohmann::json& j);
};

// What the refiner reads of an answer (InterpretResult's pose, lifted
// pose, shape, detections, confidences, depth signs and camera), and the
// fitted figure's 2D radius in metres, which maps its output back.
struct RefinerInput {
  std::array<float, kRefinerInputs> features{};
  double radius = 1.0;
};
RefinerInput refinerInput(const InterpretResult& answer);

// A figure's joints (camera frame, metres) as the refiner's target:
// pelvis-relative, in its own 2D radii, joint-major [24 * 3].
std::array<float, 3 * body::kJointCount> refinerTarget(const body::JointPositions& joints);

class PoseRefinerImpl : public torch::nn::Module {
 public:
  PoseRefinerImpl(int hidden, double dropout = 0.0);
  // features [B, kRefinerInputs] -> joints [B, 24, 3] in radii: the fitted
  // joints (the first 72 features) plus the learnt correction.
  torch::Tensor forward(const torch::Tensor& features);
  int hidden() const { return hidden_; }

 private:
  int hidden_;
  torch::nn::Sequential mlp_{nullptr};
};
TORCH_MODULE(PoseRefiner);

// The answer as the sketch's mirror image would have it (x -> -x in the
// camera frame, left and right swapped): its poses mirrored, its
// detections, confidences and depth signs taken from the mirror joints;
// the rest (stroke parts, alternatives, timings) as they are, being what
// the refiner does not read. The refiner saw mirrored figures in
// training, so this is an answer it knows.
InterpretResult mirroredAnswer(const InterpretResult& answer);

// Where the refiner puts each joint of an answer: camera frame, metres,
// pelvis at the origin, scaled by least squares onto the answer's fitted
// joints (so at its skeleton's size). With mirror_average, the mean of its
// reading of the answer and, mirrored back, of mirroredAnswer(answer): a
// second opinion whose errors are not the first one's, as the network's
// mirror average is.
body::JointPositions refinedJoints(PoseRefiner& refiner, const InterpretResult& answer, bool mirror_average = false);

// Interprets config.samples sketches of `data` (sample indices from
// `first_index`, so they can be kept apart from the network's) with the
// interpreter as it is (its own refiner, if any, off), then trains a
// refiner on the answers. Progress lines (sketches, then steps, with
// rates and ETAs) go to `log`. Throws InputError for an invalid config or
// one of 0 samples.
PoseRefiner trainPoseRefiner(const PoseRefinerConfig& config, Interpreter& interpreter,
                             const synth::SynthOptions& data, std::uint64_t first_index, int threads,
                             std::ostream& log);

}  // namespace mannequin::interpret
