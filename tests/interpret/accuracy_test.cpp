// The shipped model (models/interpreter.pt) against its accuracy thresholds
// on the held-out-style synthetic split (interpret/evaluation.h). The
// thresholds sit a margin above what the model measured when it shipped
// (docs/model-card.md), so a regression in the model, the renderer, the
// normalisation or the fitting fails here.
#include <gtest/gtest.h>

#include "mannequin/interpret/evaluation.h"

namespace mannequin::interpret {
namespace {

// Measured at shipping (docs/model-card.md, interpreter-v2) plus a margin
// of about 10%.
constexpr double kMaxPaMpjpeLimbs = 0.157;  // metres (measured 0.143 on 150 sketches)
constexpr double kMaxMpjpe = 0.158;         // metres (0.144)
constexpr double kMaxJoint2dPx = 23.0;      // pixels of a 512-pixel canvas (20.8)
constexpr double kMaxChamfer = 0.072;       // metres (0.065)
// Limbs that truly leave the image plane by > 30% of their length and come
// out pointing the right way (toward or away from the viewer); chance is 0.5.
constexpr double kMinDepthSignAccuracy = 0.75;  // (0.808 of 776)

TEST(ShippedModel, MeetsItsThresholdsOnTheHeldOutStyleSplit) {
  const std::string model = std::string(MANNEQUIN_SOURCE_DIR) + "/models/interpreter.pt";
  const EvalResult e = evaluateModel(model, heldOutStyle(), 150);
  ASSERT_GE(e.count, 140);
  RecordProperty("pa_mpjpe_limbs_mm", int(e.pa_mpjpe_limbs * 1000));
  RecordProperty("depth_sign_accuracy_percent", int(e.depth_sign_accuracy * 100));
  // Some depth is learned: better than perfect 2D joints with zero depth.
  EXPECT_LT(e.pa_mpjpe_limbs, e.flat_pa_mpjpe_limbs);
  EXPECT_LT(e.pa_mpjpe_limbs, kMaxPaMpjpeLimbs);
  EXPECT_LT(e.mpjpe, kMaxMpjpe);
  EXPECT_LT(e.joint2d_px, kMaxJoint2dPx);
  EXPECT_LT(e.chamfer, kMaxChamfer);
  EXPECT_GT(e.depth_sign_segments, 300);
  EXPECT_GT(e.depth_sign_accuracy, kMinDepthSignAccuracy);
}

}  // namespace
}  // namespace mannequin::interpret
