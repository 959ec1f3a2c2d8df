// One synthetic training sample, reproducible from (seed, index): a pose
// and a camera sampled, the 3DPHB rendered to labelled strokes, augmented,
// and (optionally) the normalised raster with part masks.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mannequin/sketch/raster.h"
#include "mannequin/synth/augment.h"
#include "mannequin/synth/camera.h"
#include "mannequin/synth/pose_sampler.h"
#include "mannequin/synth/renderer.h"

namespace mannequin::synth {

struct SynthOptions {
  std::uint64_t seed = 1;
  PoseSamplerOptions poses;
  CameraSamplerOptions cameras;
  RenderOptions render;
  double hidden_lines_probability = 0.0;  // share of samples drawn with their hidden lines
  AugmentOptions augment;
  body::PrimitiveOptions primitives;
  double canvas = 512;  // SVG canvas, pixels (square)
  bool raster = false;  // also draw the normalised raster and the part masks
  sketch::RasterOptions raster_options;
  int mask_size = 64;

  bool isValid(std::string* why = nullptr) const;
};

struct SyntheticSample {
  std::uint64_t index = 0;
  SampledBody body;        // pose in the world frame, grounded; shape; source
  OrthoCamera camera;      // the final camera: includes the augmentation's rotation as roll
  body::Pose camera_pose;  // the pose in the camera frame (global orientation and translation)
  AugmentedSketch drawn;   // strokes, occlusion ratings, 2D joints (image px) and their visibility
  // With options.raster:
  sketch::RasterImage raster;             // size x size, 0 paper .. 1 ink
  std::vector<std::uint8_t> masks;        // mask_size x mask_size labels, 0 background, 1 + BodyPart
  sketch::SimilarityTransform to_raster;  // image px -> raster px
};

class SampleGenerator {
 public:
  explicit SampleGenerator(const SynthOptions& options);  // throws InputError if invalid
  SyntheticSample generate(std::uint64_t index);
  const SynthOptions& options() const { return options_; }

 private:
  SynthOptions options_;
  sketch::Rasterizer rasterizer_;
};

// The label JSON of a sample (docs/synth.md): "pose" (mannequin-pose/1,
// camera frame, joints with "image" in SVG pixels), "strokes" in the SVG's
// order with part, line_type, occlusion and points, "camera", "source".
nlohmann::json sampleLabels(const SyntheticSample& sample);

// A grid of samples, strokes coloured by body part, each cell normalised.
void writeSynthContactSheet(const std::string& path, const std::vector<SyntheticSample>& samples,
                            int columns = 8, int cell = 192);

// The colour of a body part in pictures and overlays (RGB in [0, 1]).
Eigen::Vector3d partColour(std::optional<body::BodyPart> part);

}  // namespace mannequin::synth
