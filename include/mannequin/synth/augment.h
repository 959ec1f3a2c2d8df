// Augmentation of clean synthetic sketches toward what people draw
// (paper, section 3.2, and beyond it).
//
// Part-aware (the paper's A = {translate, jitter, hide_random,
// hide_occluded}): each body part is translated by t ~ N(mu, sigma^2);
// nodes are jittered; random parts, strokes and joint circles are hidden;
// a stroke is hidden with probability hide_occluded * o_s^gamma, rising
// with its occlusion rating. Artist style (ours): limb-length and head-size
// distortion (the drawn joints move with the limbs, the 3D label does not),
// overshooting stroke ends, low-frequency wobble, over-drawn and unclosed
// ellipses, broken strokes, line-width change and a small global rotation.
// `syndraw` is the part-unaware baseline (uniform stroke deletion, generic
// line perturbation); `none` leaves the sketch clean.
//
// Lengths are fractions of the figure's height in the image, so the result
// does not depend on the drawing's scale. Every draw comes from the rng
// passed in: the same seed gives the same sketch.
#pragma once

#include <random>
#include <string>

#include <nlohmann/json.hpp>

#include "mannequin/synth/renderer.h"

namespace mannequin::synth {

struct AugmentOptions {
  std::string preset = "default";
  double severity = 1.0;   // multiplies every magnitude and probability below
  bool part_aware = true;  // false: the SynDraw-style baseline below is used instead
  // Paper (part-aware).
  double part_translate_mean = 0.0;     // fraction of figure height, along a random direction
  double part_translate_sigma = 0.012;  // fraction of figure height
  double jitter_sigma = 0.0035;         // per node, fraction of figure height
  double hide_part_probability = 0.05;
  double hide_stroke_probability = 0.08;
  double hide_joint_probability = 0.30;      // joint circles
  double hide_occluded_probability = 0.75;   // times o_s^gamma
  double occluded_gamma = 1.0;
  // Artist style.
  double limb_length_sigma = 0.10;  // relative change of each limb segment's drawn length
  double head_size_sigma = 0.12;
  double overshoot_probability = 0.30;
  double overshoot_length = 0.025;  // fraction of figure height
  double wobble_amplitude = 0.004;  // fraction of figure height
  double ellipse_overdraw_probability = 0.25;
  double ellipse_unclosed_probability = 0.20;
  double break_probability = 0.08;
  double line_width_sigma = 0.25;   // log-normal factor on stroke widths
  double rotation_sigma_deg = 4.0;
  // SynDraw baseline (part_aware = false).
  double syndraw_delete_probability = 0.20;
  double syndraw_offset_sigma = 0.012;  // per stroke, fraction of figure height
  double syndraw_jitter_sigma = 0.005;

  // "none", "syndraw", "light", "default", "heavy"; light and heavy are the
  // default at severity 0.9 and 1.1 (paper, Table 2). Throws InputError otherwise.
  static AugmentOptions preset_named(const std::string& name);
  bool isValid(std::string* why = nullptr) const;
  nlohmann::json toJson() const;
};

struct AugmentedSketch {
  RenderedSketch rendered;     // strokes and 2D joints after augmentation
  double rotation_deg = 0.0;   // global rotation applied (image plane, counter-clockwise on screen)
  Eigen::Vector2d rotation_centre = Eigen::Vector2d::Zero();  // image px
  int hidden_strokes = 0;      // strokes removed by hiding
};

AugmentedSketch augmentSketch(const RenderedSketch& clean, const AugmentOptions& options,
                              std::mt19937_64& rng);

}  // namespace mannequin::synth
