// The shipped model (models/interpreter.pt) against its accuracy thresholds
// on the held-out-style synthetic split (interpret/evaluation.h). The
// thresholds sit a margin above what the model measured when it shipped
// (docs/model-card.md), so a regression in the model, the renderer, the
// normalisation or the fitting fails here.
#include <gtest/gtest.h>

#include "mannequin/interpret/evaluation.h"

namespace mannequin::interpret {
namespace {

// Measured at shipping (docs/model-card.md) plus a margin of about 10%.
constexpr double kMaxPaMpjpeLimbs = 0.200;  // metres
constexpr double kMaxMpjpe = 0.250;         // metres
constexpr double kMaxJoint2dPx = 40.0;      // pixels of a 512-pixel canvas
constexpr double kMaxChamfer = 0.10;        // metres

TEST(ShippedModel, MeetsItsThresholdsOnTheHeldOutStyleSplit) {
  const std::string model = std::string(MANNEQUIN_SOURCE_DIR) + "/models/interpreter.pt";
  const EvalResult e = evaluateModel(model, heldOutStyle(), 150);
  ASSERT_GE(e.count, 140);
  RecordProperty("pa_mpjpe_limbs_mm", int(e.pa_mpjpe_limbs * 1000));
  // Depth is learned: better than perfect 2D joints with zero depth.
  EXPECT_LT(e.pa_mpjpe_limbs, 0.9 * e.flat_pa_mpjpe_limbs);
  EXPECT_LT(e.pa_mpjpe_limbs, kMaxPaMpjpeLimbs);
  EXPECT_LT(e.mpjpe, kMaxMpjpe);
  EXPECT_LT(e.joint2d_px, kMaxJoint2dPx);
  EXPECT_LT(e.chamfer, kMaxChamfer);
}

}  // namespace
}  // namespace mannequin::interpret
