// Training the Sketch Interpreter from synthetic sketches made on the fly.
//
// A background thread synthesises batches (synth::SampleGenerator, sample
// indices step * batch + i, so a run is deterministic from its seed and
// resumes exactly); the main thread runs Adam with warm-up and cosine decay.
// Losses: soft-argmax joints (L1, raster units), part masks (cross
// entropy), rotations (squared error of the rotation matrices), 3D joints
// through batched forward kinematics (L1, metres), shape (squared error),
// depth signs (cross entropy per bone, weighted by how much the bone leaves
// the image plane, |dz| / length, so near-flat bones whose sign does not
// matter do not count), and optionally the heatmaps themselves (divergence
// from a Gaussian at the true joint: soft-argmax alone lets a heatmap split
// between two candidates, a left/right swap, and land between them).
// Checkpoints and a CSV log go to run_dir; the final weights to model_out.
//
// With a joint lifter (TrainConfig::joint_lifter, joint_lifter.h), a first
// phase trains it on the config's poses and cameras, without drawing; its
// weights go to run_dir/joint-lifter.pt, which a resumed run reuses.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mannequin/interpret/joint_lifter.h"
#include "mannequin/interpret/network.h"
#include "mannequin/interpret/pose_refiner.h"
#include "mannequin/synth/sample.h"

namespace mannequin::interpret {

struct LossWeights {
  double joints2d = 10.0, masks = 1.0, rotations = 1.0, joints3d = 5.0, shape = 0.02, depth_signs = 1.0;
  // Off in the configs of models trained before it existed.
  double heatmaps = 0.0;
};

// KL divergence of each joint's heatmap (softmax over its H x H cells) from
// a Gaussian of one cell's sigma centred on the true joint, averaged over
// joints and batch. heatmap_logits [B, 24, H, H]; joints [B, 24, 2] in
// [-1, 1] over the raster (x right, y down), as NetworkOutput::joints.
torch::Tensor heatmapDivergence(const torch::Tensor& heatmap_logits, const torch::Tensor& joints);

struct TrainConfig {
  std::string name = "interpreter";
  std::uint64_t seed = 1;
  // Steps of the network. 0 with init_from keeps that network as it is:
  // a way to give a trained model a joint lifter.
  int steps = 8000;
  int batch = 32;
  double learning_rate = 1e-3, min_learning_rate = 2e-5;
  int warmup_steps = 200;
  std::string augment = "heavy";  // none, syndraw, light, default, heavy
  double severity = 1.0;          // multiplies the preset's severity
  double hidden_lines_probability = 0.3;
  bool two_piece_torso = true;
  // The camera sampler's shares of front and three-quarter views
  // (synth::CameraSamplerOptions); the rest of the azimuths are uniform
  // over the circle, so a smaller sum draws more back and side views (the
  // defaults give about 7% beyond 115 degrees, and the shipped model reads
  // half of those back views as front views: docs/model-card.md).
  double camera_front_share = synth::CameraSamplerOptions{}.front_share;
  double camera_three_quarter_share = synth::CameraSamplerOptions{}.three_quarter_share;
  // Relative spread of the training bodies' shape factors (stature, arm
  // and leg length, widths, head; girth twice as much), in [0, 0.1]; the
  // length and width factors stay within 0.9 to 1.1
  // (synth::PoseSamplerOptions). Drawn limbs also vary in length with the
  // augmentation, but there the 3D body does not follow; here it does, so
  // the shape head (with loss.shape to ask for it) can learn to read
  // proportions from the drawing. The joint lifter's bodies follow it too.
  double shape_sigma = synth::PoseSamplerOptions{}.shape_sigma;
  // The key poses the training poses come from (synth::PoseSamplerOptions):
  // "core" (the first 78; every model up to interpreter-v20) or "all" (core
  // and extended), less held_out_poses, which `eval --key-poses` can then
  // test on as poses the model never saw. key_poses, when not empty, names
  // the poses instead of key_pose_set, so that a config keeps drawing from
  // the library it was trained on after poses are added ("all" grows with
  // the library; the order of the names does not matter).
  std::string key_pose_set = synth::PoseSamplerOptions{}.key_pose_set;
  std::vector<std::string> key_poses;
  std::vector<std::string> held_out_poses;
  // How many times as often a core key pose is drawn as an extended one
  // (synth::PoseSamplerOptions); 1: alike.
  double core_pose_weight = synth::PoseSamplerOptions{}.core_pose_weight;
  // Keep the contacts a key pose has as authored (a hand on the head, legs
  // crossed) in its training samples (synth::PoseSamplerOptions).
  bool allow_key_pose_contacts = synth::PoseSamplerOptions{}.allow_key_pose_contacts;
  int threads = 2;
  int checkpoint_every = 250, log_every = 25;
  std::string run_dir = "runs/interpreter";
  std::string model_out = "models/interpreter.pt";
  // A model to start from (not when resuming): every weight whose name and
  // shape match is copied, the rest start fresh. Empty: all fresh.
  std::string init_from;
  // Exponential moving averages of the weights (Polyak averaging), one per
  // decay, updated every ema_every steps (each update weighs the new
  // weights by 1 - decay^ema_every, so the decay stays per step). With any,
  // model_out holds the first average; run_dir gets final-raw.pt (the
  // weights as trained) and final-ema-<decay>.pt for each. Empty: off.
  // On v9's run (interpreter-v13) no average read measurably better than
  // the last weights (docs/model-card.md, "Next steps").
  std::vector<double> ema_decays;
  int ema_every = 4;
  // Progressive resizing: steps before early_raster_steps train on rasters
  // of early_raster_size pixels (heatmaps and masks a quarter of it), which
  // cost about three quarters of a full-size step at 96 against 128; the
  // rest train at network.raster_size, the size the model is saved for.
  // The trunk is convolutional and the lifter reads adaptively pooled maps,
  // so one network serves both. 0 steps: off. On v9's config
  // (interpreter-v14: 12,000 of 23,000 steps at 96 px) it read 1 to 2 mm
  // worse than v9 (docs/model-card.md, "Next steps").
  int early_raster_size = 96;
  int early_raster_steps = 0;
  NetworkConfig network;
  LossWeights loss;
  JointLifterConfig joint_lifter;  // off unless its epochs are > 0
  // Off unless its samples are > 0: trained last, on the finished model's
  // answers to training-style sketches the network never saw.
  PoseRefinerConfig pose_refiner;

  bool isValid(std::string* why = nullptr) const;
  nlohmann::json toJson() const;
  // Fields not given keep their defaults; throws InputError naming a bad field.
  static TrainConfig fromJson(const nlohmann::json& j);
};

struct TrainSummary {
  int steps_done = 0;
  double seconds = 0, final_loss = 0;
};

// What the training's data thread synthesises: the config's augmentation,
// hidden lines and torso, raster and part masks at the network's sizes.
synth::SynthOptions trainingSynthOptions(const TrainConfig& config, std::uint64_t seed);

// Trains (or resumes from run_dir's checkpoint); progress lines go to `log`.
TrainSummary train(const TrainConfig& config, bool resume, std::ostream& log);

// Model files: the network's weights plus its config and training
// metadata, and the joint lifter and pose refiner if the model has them.
void saveModel(const std::string& path, InterpreterNet& net, const nlohmann::json& metadata,
               JointLifter joint_lifter = nullptr, PoseRefiner pose_refiner = nullptr);
// Throws InputError if the file is missing or not a model of this program.
// With `joint_lifter` (`pose_refiner`), also reads the model's joint lifter
// (pose refiner) into it: an empty holder, nullptr, if the model has none.
InterpreterNet loadModel(const std::string& path, nlohmann::json* metadata = nullptr,
                         JointLifter* joint_lifter = nullptr, PoseRefiner* pose_refiner = nullptr);
// The model's joint lifter, or an empty holder if it has none.
JointLifter loadJointLifter(const std::string& path);

// Draws a training curve (log-scale losses against steps) from run_dir/log.csv.
void writeTrainingCurve(const std::string& log_csv, const std::string& png_path);

}  // namespace mannequin::interpret
