// Evaluation of a model on a synthetic test split drawn in a held-out
// style: another seed and other artist-style parameters than training
// (looser lines, other proportions, more hidden lines drawn, 40% of views
// non-frontal), so the numbers say something about sketches the model has
// not seen. Metrics as in the paper's Table 2, after rigid alignment:
// Chamfer distance, MPJPE, 2D joint error, MPVPE; plus PA-MPJPE.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "mannequin/interpret/interpreter.h"
#include "mannequin/synth/sample.h"

namespace mannequin::interpret {

// The held-out style (docs/model-card.md); `seed` picks the split.
synth::SynthOptions heldOutStyle(std::uint64_t seed = 900001);

// One group of the split's sketches by where the camera stood relative to
// the figure (viewGroupOf in evaluation.cpp): its share of the error.
struct ViewGroupError {
  std::string view;           // "front", "three-quarter", "side", "back", "from above"
  int count = 0;              // sketches in the group
  double pa_mpjpe_limbs = 0;  // metres, mean over the group
  double joint2d_px = 0;      // pixels of a 512-pixel canvas
  double depth_sign_accuracy = 0;
  int depth_sign_segments = 0;
};

// One sketch of the split, for paired comparisons of two models on the
// same sketches and for finding the worst cases.
struct SketchError {
  int index = 0;              // sample index in the split (SampleGenerator::generate)
  int view = 0;               // index into EvalResult::by_view
  double pa_mpjpe_limbs = 0;  // metres
  double joint2d_px = 0;      // pixels of a 512-pixel canvas
};

struct EvalResult {
  int count = 0;
  int unreadable = 0;  // sketches refused with an InputError (not in the means)
  double chamfer = 0, mpjpe = 0, joint2d_px = 0, mpvpe = 0, pa_mpjpe = 0, pa_mpjpe_limbs = 0;  // metres / pixels
  double lifted_pa_mpjpe_limbs = 0;  // the network's reading before fitting
  double flat_pa_mpjpe_limbs = 0;    // reference: perfect 2D joints, zero depth
  // The best of the answer and its alternatives, per sketch: what a person
  // gets who picks the right one of the offered readings (one click).
  double best_offered_pa_mpjpe_limbs = 0;
  double alternative_picked_share = 0;  // sketches where an alternative beats the answer
  // Where the error is: the fitted joints with the true depth put in (what
  // is left is the 2D reading's), and the true image-plane x, y with the
  // fitted depth (what is left is the depth's). Camera frame, pelvis-relative.
  double true_depth_pa_mpjpe_limbs = 0, true_2d_pa_mpjpe_limbs = 0;
  // Of the upper arms, forearms, thighs and shins that truly leave the image
  // plane by more than 30% of their length, the share whose fitted pose
  // points the same way (toward or away from the viewer); 0.5 is chance.
  double depth_sign_accuracy = 0;
  int depth_sign_segments = 0;
  double median_ms = 0;              // interpretation time per sketch
  // Where the limbs' error is: by view (every group, empty ones too, in the
  // order above; the counts add up to `count`), and per limb joint (metres,
  // eval::limbJoints() order, after the same alignment as pa_mpjpe_limbs;
  // their mean is pa_mpjpe_limbs).
  std::vector<ViewGroupError> by_view;
  std::vector<double> limb_joint_errors;
  std::vector<SketchError> sketches;  // the readable ones, in split order
  nlohmann::json toJson() const;
};

// How the test sketches reach the interpreter.
enum class EvalInput {
  kVector,  // the strokes themselves, as from an SVG or sketch JSON
  // Each sketch drawn into a 768-pixel grey image with a 3-pixel pen (a
  // clean scan), then traced back into strokes (sketch::traceInk), as
  // `mannequin infer` reads a PNG.
  kScan,
};

// Two models compared on the same sketches (two `eval --json` records of one
// split): per sketch, the other run's error minus the baseline's, over the
// sketch indices both read. Pairing removes most of the sketches' own
// spread, so a difference of a millimetre shows on 500 sketches where the
// two means alone could not tell it.
struct PairedDifference {
  int count = 0;              // sketches both runs read
  double mean = 0;            // other minus baseline; negative: the other run is better
  double standard_error = 0;  // of the mean (0 with fewer than two sketches)
  double better_share = 0;    // share of the sketches where the other run's error is lower
};

struct PairedComparison {
  PairedDifference pa_mpjpe_limbs;  // metres
  PairedDifference joint2d_px;      // pixels of a 512-pixel canvas
  // PA-MPJPE of the limbs per view group (ViewGroupError::view), the groups
  // holding sketches both read, in by_view order.
  std::vector<std::pair<std::string, PairedDifference>> by_view;
  nlohmann::json toJson() const;
};

// What makes two evaluations' sketch i the same sketch: the split's seed and
// the options that shape its samples, and how they reach the interpreter.
// `eval --json` records it, and pairs two records only when theirs match.
nlohmann::json describeSplit(const synth::SynthOptions& split, EvalInput input);

// Throws InputError when the runs share no sketch index.
PairedComparison comparePaired(const std::vector<SketchError>& baseline, const std::vector<SketchError>& other);

// The per-sketch records ("sketches") of an EvalResult::toJson; throws
// InputError naming what is missing when `eval_json` is not such a record.
std::vector<SketchError> sketchErrorsFromJson(const nlohmann::json& eval_json);

// Interprets `count` sketches of the split; 2D errors are in pixels of a
// 512-pixel canvas.
EvalResult evaluateModel(const std::string& model_path, const synth::SynthOptions& split, int count,
                         const InterpretOptions& options = {}, EvalInput input = EvalInput::kVector);

// A picture for people: per row, a test sketch, the predicted mannequin as
// seen from the sketch's camera and from its side, and the truth the same
// two ways.
void writeEvalSheet(const std::string& png_path, const std::string& model_path,
                    const synth::SynthOptions& split, int count);

}  // namespace mannequin::interpret
