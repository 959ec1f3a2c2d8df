// Inference: a sketch in, a posed mannequin out, in milliseconds.
//
//   1. normalise and rasterise (the same sketch::Rasterizer as training)
//   2. the network: 2D joints + confidence, part masks, lifted rotations
//      and shape (network.h), on the sketch and its mirror image, averaged
//   3. fitting: a weak-perspective camera from the lifted joints to the
//      predicted 2D joints, then IK with 2D goals on every joint (weighted by
//      confidence), joint limits and a pull towards the lifted pose, so the
//      mannequin lines up with the drawing and keeps the lifted depth; then
//      each joint is read again from its heatmaps near where the fit put
//      it, and the fit solved again (InterpretOptions::refine_iterations);
//      with a joint lifter in the model (joint_lifter.h), the depth it reads
//      from the fitted 2D joints is blended in and the fit solved again
//   4. depth signs: a limb segment the fit leaves out of the image plane on
//      the side the network's depth-sign head finds unlikely is mirrored to
//      the other side (distal joint through the image plane, solved again
//      within limits)
//   5. depth alternatives: the other reading of each clearly foreshortened
//      segment, ranked by the network's probability of it and the 2D fit,
//      and the whole figure facing the other way (a back view for a front
//      view: reflected through the image plane, sides swapped, same lines)
//   6. each input stroke's body part, by voting the part masks along it
//
// The pose is in the sketch's camera frame (x right, y up, z toward the
// viewer), pelvis at the origin; image coordinates are the input's own.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mannequin/body/body.h"
#include "mannequin/kinematics/ik_goal.h"
#include "mannequin/sketch/raster.h"

namespace mannequin::interpret {

struct InterpretOptions {
  bool fit = true;                // run step 3 (else the lifted pose is returned)
  // Step 4; 0 to skip; one of them is always the figure turned around. Five:
  // the best of the answer and its alternatives (one click) reads 0.0987 m
  // with three, 0.0965 m with five, 0.0960 m with eight (eval --alternatives).
  int max_alternatives = 5;
  // A limb alternative whose mannequin leaves the answer's 2D joints by more
  // than this share of the figure's size (the mean over the joints) is not
  // offered; the next limb takes its slot. On 300 training-style sketches
  // none of the 19 limb readings past 5% beat the answer (docs/model-card.md).
  double max_alternative_move = 0.05;
  // Pull towards the lifted pose per rad^2, against 2D residuals measured in
  // metres at the fitted scale (kinematics::imageGoal). Small values make
  // the mannequin follow the detected 2D joints closely; 0.1 was best on the
  // held-out-style split (docs/model-card.md: the 2D detections are noisy).
  double prior_weight = 0.1;
  double min_confidence = 0.05;   // joints below this get no 2D goal
  // Step 2 also reads the sketch's mirror image and averages the two
  // readings (test-time augmentation: a second network pass, batched with
  // the first), so a mirrored drawing reads as the mirrored figure. A joint
  // is averaged only where both readings put it within mirror_agreement_px
  // pixels of the network's raster (S = 128); elsewhere they found
  // different strokes and the more confident reading stands. The joint
  // lifter and the pose refiner likewise read the fitted figure and the
  // answer mirrored, so the whole reading treats left and right alike.
  bool mirror_average = true;
  double mirror_agreement_px = 8.0;
  // The 2D joints the fit aims at: the soft-argmax over the heatmap cells
  // within this many cells of each map's peak (network.h softArgmax; cells
  // of 4 raster pixels, twice as many of a heatmap_stride 2 model's cells);
  // 0 over the whole map, as the lifter reads them. Near the peak, a joint
  // whose heatmap is split between two strokes lands on the stronger one,
  // not between them.
  int peak_window_cells = 2;
  int fit_iterations = 40;
  // After the fit, each joint is read again from its heatmaps (the sketch's
  // and, with mirror_average, the mirror image's, weighted by their mass
  // there) over the cells within refine_window_cells (cells of 4 raster
  // pixels, as above) of where the fitted mannequin puts it, and the fit is
  // solved again; refine_iterations times (0: off). Where a heatmap holds
  // two candidates, the one that agrees with the body's proportions wins:
  // 1.1 px less 2D error and 1.7 mm on the limbs on the held-out-style
  // splits, chosen on the training style (docs/model-card.md). A joint
  // whose heatmaps hold at most refine_min_mass of their probability there
  // keeps its detection.
  int refine_iterations = 3;
  int refine_window_cells = 3;
  double refine_min_mass = 0.05;
  // Models with a joint lifter (joint_lifter.h): the share of its depth in
  // the answer's, in [0, 1], against the fit's own (the network's); 0 keeps
  // the fit's, as models without one do.
  double joint_depth_blend = 0.5;
  // Step 4: a segment is mirrored when it leaves the image plane by more
  // than min_out_of_plane (|dz| / length) and the network gives its current
  // side a probability below 1 - sign_confidence.
  double min_out_of_plane = 0.2;
  double sign_confidence = 0.6;
  // Models with a pose refiner (pose_refiner.h): after the depth signs, the
  // pose is solved again, within limits, to the refiner's correction of its
  // joints; false keeps the fit's answer, as a model without one does.
  bool pose_refiner = true;
};

struct Alternative {
  body::Pose pose;            // camera frame, like InterpretResult::pose
  std::string description;    // e.g. "left forearm toward the viewer"
  double score = 0.0;         // in (0, 1]; higher is more plausible
};

struct InterpretResult {
  body::Pose pose;    // fitted, within limits, camera frame, pelvis at the origin
  body::Pose lifted;  // the network's reading before fitting (within limits)
  body::BodyShape shape;
  // Weak-perspective camera mapping the camera frame to the input's image
  // pixels: u = offset.x + scale * x, v = offset.y - scale * y.
  double scale = 1.0;
  Eigen::Vector2d offset = Eigen::Vector2d::Zero();
  // The network's 2D joints, input pixels (read again near the fit with
  // InterpretOptions::refine_iterations).
  body::JointArray<Eigen::Vector2d> detected;
  body::JointArray<double> confidence{};       // [0, 1]
  // Per joint j: the network's probability that bone parent(j) -> j points
  // toward the viewer (0.5 without a depth-sign head; index 0 unused).
  body::JointArray<double> toward_viewer{};
  std::vector<std::optional<body::BodyPart>> stroke_parts;  // per input stroke
  std::vector<Alternative> alternatives;                    // best first
  double normalize_ms = 0, network_ms = 0, fit_ms = 0, total_ms = 0;

  Eigen::Vector2d project(const Eigen::Vector3d& camera_point) const {
    return {offset.x() + scale * camera_point.x(), offset.y() - scale * camera_point.y()};
  }
};

class Interpreter {
 public:
  // Loads the model once; throws InputError if it cannot.
  explicit Interpreter(const std::string& model_path, int threads = 1);
  ~Interpreter();
  Interpreter(Interpreter&&) noexcept;
  Interpreter& operator=(Interpreter&&) noexcept;

  // Throws InputError for an empty or invalid sketch, or one that is a
  // single dot (no visible extent). Safe to call from
  // several threads at once (the weights are loaded once and shared).
  InterpretResult interpret(const sketch::Sketch& sketch, const InterpretOptions& options = {});
  const nlohmann::json& metadata() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The pose JSON (docs/formats.md, frame "camera") of a result: all 24 joints
// with position and image, global_orient, body_pose, shape, parts per
// stroke, confidence, alternatives and timing_ms.
nlohmann::json resultToJson(const InterpretResult& result);

}  // namespace mannequin::interpret
