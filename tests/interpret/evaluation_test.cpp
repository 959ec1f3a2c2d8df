// Paired comparisons of two evaluations (interpret/evaluation.h): the
// arithmetic on hand-made records, the records' round trip through JSON,
// and the split description that decides whether two records pair.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "mannequin/core/error.h"
#include "mannequin/interpret/evaluation.h"

namespace mannequin::interpret {
namespace {

// view indices in EvalResult::by_view order: 0 front, 2 side, 3 back
const std::vector<SketchError> kBaseline = {{0, 0, 0.100, 10}, {1, 0, 0.120, 12}, {2, 2, 0.150, 20}, {4, 3, 0.200, 30}};

TEST(ComparePaired, TakesTheMeanAndStandardErrorOfThePerSketchDifferences) {
  // Sketch 3 is only in the other run and 4 only in the baseline: both left out.
  const std::vector<SketchError> other = {{0, 0, 0.090, 10}, {1, 0, 0.125, 11}, {2, 2, 0.130, 20}, {3, 1, 0.5, 50}};
  const PairedComparison c = comparePaired(kBaseline, other);
  // differences -0.010, +0.005, -0.020: mean -0.025/3, sample SD 0.012583
  EXPECT_EQ(c.pa_mpjpe_limbs.count, 3);
  EXPECT_NEAR(c.pa_mpjpe_limbs.mean, -0.025 / 3, 1e-12);
  EXPECT_NEAR(c.pa_mpjpe_limbs.standard_error, 0.0125831 / std::sqrt(3.0), 1e-6);
  EXPECT_NEAR(c.pa_mpjpe_limbs.better_share, 2.0 / 3, 1e-12);
  EXPECT_NEAR(c.joint2d_px.mean, -1.0 / 3, 1e-12);
  EXPECT_NEAR(c.joint2d_px.better_share, 1.0 / 3, 1e-12);
  ASSERT_EQ(c.by_view.size(), 2u);  // the groups with paired sketches only
  EXPECT_EQ(c.by_view[0].first, "front");
  EXPECT_EQ(c.by_view[0].second.count, 2);
  EXPECT_NEAR(c.by_view[0].second.mean, -0.0025, 1e-12);
  EXPECT_EQ(c.by_view[1].first, "side");
  EXPECT_NEAR(c.by_view[1].second.mean, -0.020, 1e-12);
  EXPECT_EQ(c.by_view[1].second.standard_error, 0);  // one sketch: no spread to measure
}

TEST(ComparePaired, AModelAgainstItselfDiffersByNothing) {
  const PairedComparison c = comparePaired(kBaseline, kBaseline);
  EXPECT_EQ(c.pa_mpjpe_limbs.count, 4);
  EXPECT_EQ(c.pa_mpjpe_limbs.mean, 0);
  EXPECT_EQ(c.pa_mpjpe_limbs.standard_error, 0);
  EXPECT_EQ(c.pa_mpjpe_limbs.better_share, 0);
}

TEST(ComparePaired, RefusesRunsThatShareNoSketch) {
  const std::vector<SketchError> other = {{7, 0, 0.1, 10}, {8, 0, 0.1, 10}};
  EXPECT_THROW(comparePaired(kBaseline, other), InputError);
}

TEST(SketchErrorsFromJson, ReadsBackWhatAnEvaluationWrites) {
  EvalResult e;
  e.by_view = {{"front"}, {"three-quarter"}, {"side"}, {"back"}, {"from above"}};
  e.sketches = kBaseline;
  const std::vector<SketchError> read = sketchErrorsFromJson(nlohmann::json::parse(e.toJson().dump()));
  ASSERT_EQ(read.size(), kBaseline.size());
  for (std::size_t k = 0; k < read.size(); ++k) {
    EXPECT_EQ(read[k].index, kBaseline[k].index);
    EXPECT_EQ(read[k].view, kBaseline[k].view);
    EXPECT_DOUBLE_EQ(read[k].pa_mpjpe_limbs, kBaseline[k].pa_mpjpe_limbs);
    EXPECT_DOUBLE_EQ(read[k].joint2d_px, kBaseline[k].joint2d_px);
  }
}

TEST(SketchErrorsFromJson, SaysWhatIsMissing) {
  try {
    sketchErrorsFromJson(nlohmann::json{{"count", 3}});
    FAIL() << "a record without sketches was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("sketches"), std::string::npos) << e.what();
  }
  const nlohmann::json no_view = {{"sketches", {{{"index", 0}, {"pa_mpjpe_limbs_m", 0.1}, {"joint2d_px", 3}}}}};
  EXPECT_THROW(sketchErrorsFromJson(no_view), InputError);
  const nlohmann::json odd_view = {
      {"sketches", {{{"index", 0}, {"view", "sideways"}, {"pa_mpjpe_limbs_m", 0.1}, {"joint2d_px", 3}}}}};
  EXPECT_THROW(sketchErrorsFromJson(odd_view), InputError);
}

TEST(DescribeSplit, TellsSplitsApartBySeedStyleAndInput) {
  const nlohmann::json held_out = describeSplit(heldOutStyle(900001), EvalInput::kVector);
  EXPECT_EQ(held_out, describeSplit(heldOutStyle(900001), EvalInput::kVector));
  EXPECT_NE(held_out, describeSplit(heldOutStyle(900002), EvalInput::kVector));
  EXPECT_NE(held_out, describeSplit(heldOutStyle(900001), EvalInput::kScan));
  synth::SynthOptions looser = heldOutStyle(900001);
  looser.augment.jitter_sigma *= 2;
  EXPECT_NE(held_out, describeSplit(looser, EvalInput::kVector));
  synth::SynthOptions other_cameras = heldOutStyle(900001);
  other_cameras.cameras.front_share = 0.3;
  EXPECT_NE(held_out, describeSplit(other_cameras, EvalInput::kVector));
  synth::SynthOptions with_contacts = heldOutStyle(900001);
  with_contacts.poses.allow_key_pose_contacts = true;
  EXPECT_NE(held_out, describeSplit(with_contacts, EvalInput::kVector));
  synth::SynthOptions core_weighted = heldOutStyle(900001);
  core_weighted.poses.core_pose_weight = 2;
  EXPECT_NE(held_out, describeSplit(core_weighted, EvalInput::kVector));
  // A record read back from its file still matches (numbers survive the round trip).
  EXPECT_EQ(nlohmann::json::parse(held_out.dump(2)), held_out);
}

}  // namespace
}  // namespace mannequin::interpret
