// The shipped model (models/interpreter.pt) against its accuracy thresholds
// on the held-out-style synthetic split (interpret/evaluation.h). The
// thresholds sit a margin above what the model measured when it shipped
// (docs/model-card.md), so a regression in the model, the renderer, the
// normalisation or the fitting fails here.
#include <algorithm>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "mannequin/interpret/evaluation.h"
#include "mannequin/interpret/interpreter.h"
#include "mannequin/interpret/training.h"
#include "mannequin/poses/pose_library.h"
#include "mannequin/synth/pose_sampler.h"

namespace mannequin::interpret {
namespace {

// Measured at shipping (docs/model-card.md, interpreter-v39, read with the
// mirror average, the joints read near each heatmap's peak and read again
// near the fit, the joint lifter's depth blended in, the pose refiner's
// correction solved for) plus a margin of 11 to 20%.
constexpr double kMaxPaMpjpeLimbs = 0.119;  // metres (measured 0.1045 on 150 sketches)
constexpr double kMaxMpjpe = 0.117;         // metres (0.1037)
constexpr double kMaxJoint2dPx = 14.3;      // pixels of a 512-pixel canvas (11.94)
constexpr double kMaxChamfer = 0.057;       // metres (0.0513)
// Limbs that truly leave the image plane by > 30% of their length and come
// out pointing the right way (toward or away from the viewer); chance is 0.5.
constexpr double kMinDepthSignAccuracy = 0.80;  // (0.872 of 776)
// The same split drawn into images and traced back, as `infer` reads PNG
// scans (measured 0.1080 on 150 sketches).
constexpr double kMaxScanPaMpjpeLimbs = 0.120;

const std::string kModel = std::string(MANNEQUIN_SOURCE_DIR) + "/models/interpreter.pt";

TEST(ShippedModel, MeetsItsThresholdsOnTheHeldOutStyleSplit) {
  const EvalResult e = evaluateModel(kModel, heldOutStyle(), 150);
  ASSERT_GE(e.count, 140);
  EXPECT_EQ(e.unreadable, 0);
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

  // Where the error is adds up to the whole: the view groups hold every
  // sketch and their weighted means are the split's; the limb joints'
  // errors average to the limbs' PA-MPJPE.
  ASSERT_EQ(e.by_view.size(), 5u);
  int sketches = 0, segments = 0;
  double limbs = 0, px = 0;
  for (const ViewGroupError& g : e.by_view) {
    sketches += g.count;
    segments += g.depth_sign_segments;
    limbs += g.count * g.pa_mpjpe_limbs;
    px += g.count * g.joint2d_px;
  }
  EXPECT_EQ(sketches, e.count);
  EXPECT_EQ(segments, e.depth_sign_segments);
  EXPECT_NEAR(limbs / e.count, e.pa_mpjpe_limbs, 1e-9);
  EXPECT_NEAR(px / e.count, e.joint2d_px, 1e-9);
  // The split's front views (60% of its cameras, some of them high enough
  // to count as from above) are the largest group; four groups have
  // sketches (back views are rare: about 1%).
  int groups = 0;
  for (const ViewGroupError& g : e.by_view) {
    EXPECT_LE(g.count, e.by_view[0].count) << g.view;
    groups += g.count > 0;
  }
  EXPECT_GE(groups, 4);
  ASSERT_EQ(e.limb_joint_errors.size(), 12u);
  double mean = 0;
  for (double v : e.limb_joint_errors) mean += v / 12;
  EXPECT_NEAR(mean, e.pa_mpjpe_limbs, 1e-9);
  // So do the sketches one by one, each in its view group, in split order.
  ASSERT_EQ(e.sketches.size(), std::size_t(e.count));
  double each = 0;
  std::vector<int> in_group(e.by_view.size(), 0);
  for (std::size_t k = 0; k < e.sketches.size(); ++k) {
    each += e.sketches[k].pa_mpjpe_limbs / e.count;
    ++in_group[e.sketches[k].view];
    if (k > 0) {
      EXPECT_GT(e.sketches[k].index, e.sketches[k - 1].index);
    }
  }
  EXPECT_NEAR(each, e.pa_mpjpe_limbs, 1e-9);
  for (std::size_t g = 0; g < e.by_view.size(); ++g) EXPECT_EQ(in_group[g], e.by_view[g].count) << e.by_view[g].view;
  EXPECT_EQ(e.toJson()["sketches"].size(), e.sketches.size());
}

// The key poses the shipped model's training left out (its config's
// held_out_poses) and the extended ones it trained on, by name.
std::vector<std::string> shippedKeyPoses(bool held_out) {
  nlohmann::json metadata;
  loadModel(kModel, &metadata);
  const TrainConfig config = TrainConfig::fromJson(metadata.at("train_config"));
  if (held_out) return config.held_out_poses;
  std::vector<std::string> trained;
  for (const poses::KeyPose* k : synth::keyPoseChoices(trainingSynthOptions(config, 0).poses)) {
    if (k->set == "extended") trained.push_back(k->name);
  }
  return trained;
}

// Poses beyond the 78 core ones: the extended key poses it trained on read
// well below the flat reference and the models that never saw them. The
// set grows with each library (v39: 420 poses, 0.123 m on 100; v36 on 292,
// 0.127; the model card has the rest), so the threshold holds for the set
// the shipped model names.
// The ones it never saw still beat reading the 2D joints perfectly with
// zero depth (v39 0.1207, v36 0.1217, v28 0.1265 against 0.1461 m on 300).
TEST(ShippedModel, ReadsTheExtendedKeyPosesAndOnesItNeverSaw) {
  synth::SynthOptions split = heldOutStyle();
  split.poses.key_poses = shippedKeyPoses(false);
  ASSERT_GE(split.poses.key_poses.size(), 30u);
  const EvalResult trained = evaluateModel(kModel, split, 100);
  RecordProperty("extended_pa_mpjpe_limbs_mm", int(trained.pa_mpjpe_limbs * 1000));
  EXPECT_LT(trained.pa_mpjpe_limbs, 0.140);
  EXPECT_LT(trained.pa_mpjpe_limbs, trained.flat_pa_mpjpe_limbs - 0.015);

  split.poses.key_poses = shippedKeyPoses(true);
  ASSERT_GE(split.poses.key_poses.size(), 5u);
  const EvalResult unseen = evaluateModel(kModel, split, 100);
  RecordProperty("held_out_poses_pa_mpjpe_limbs_mm", int(unseen.pa_mpjpe_limbs * 1000));
  EXPECT_LT(unseen.pa_mpjpe_limbs, unseen.flat_pa_mpjpe_limbs);
}

// The core key poses whose parts touch as authored (a hand on the head,
// legs crossed, hands on the thighs), drawn with their contacts: trained
// with them kept (allow_key_pose_contacts), the shipped model reads them
// nearly as well as the core split and far below the flat reference
// (v39 0.1076, v36 0.1077, v28 0.1115, v24 0.1124 against 0.1478 m on 150;
// v23, which saw them only when its perturbations pulled the parts apart,
// 0.1160).
TEST(ShippedModel, ReadsPosesWhosePartsTouch) {
  synth::SynthOptions split = heldOutStyle();
  split.poses.allow_key_pose_contacts = true;
  for (const poses::KeyPose& k : poses::builtinPoses()) {
    if (k.set == "core" && !synth::keyPoseContacts(k).empty()) split.poses.key_poses.push_back(k.name);
  }
  ASSERT_GE(split.poses.key_poses.size(), 10u);
  const EvalResult e = evaluateModel(kModel, split, 100);
  RecordProperty("contact_poses_pa_mpjpe_limbs_mm", int(e.pa_mpjpe_limbs * 1000));
  EXPECT_LT(e.pa_mpjpe_limbs, 0.125);
  EXPECT_LT(e.pa_mpjpe_limbs, e.flat_pa_mpjpe_limbs - 0.02);
}

// Reading each joint again near where the fit put it (where a heatmap
// holds two candidates, the one the body's proportions agree with) puts the
// joints closer to the drawn ones, and the limbs with them (interpreter-v9
// on all 150: 14.03 to 12.96 px, 0.1138 to 0.1121 m).
TEST(ShippedModel, ReadingTheJointsAgainNearTheFitLandsThemCloserToTheDrawing) {
  InterpretOptions once;
  once.refine_iterations = 0;
  const EvalResult refined = evaluateModel(kModel, heldOutStyle(), 80);
  const EvalResult plain = evaluateModel(kModel, heldOutStyle(), 80, once);
  RecordProperty("refine_gain_px_x100", int((plain.joint2d_px - refined.joint2d_px) * 100));
  EXPECT_LT(refined.joint2d_px, plain.joint2d_px - 0.5);
  EXPECT_LT(refined.pa_mpjpe_limbs, plain.pa_mpjpe_limbs);
}

// The shipped model carries a joint lifter (depth from the fitted 2D joints
// alone), and blending its depth in reads the limbs better than the
// network's depth alone (interpreter-v15 on all 150: 0.1121 to 0.1111 m).
TEST(ShippedModel, ItsJointLifterReadsTheLimbsBetter) {
  ASSERT_TRUE(loadJointLifter(kModel));
  InterpretOptions network_depth;
  network_depth.joint_depth_blend = 0;
  const EvalResult blended = evaluateModel(kModel, heldOutStyle(), 80);
  const EvalResult alone = evaluateModel(kModel, heldOutStyle(), 80, network_depth);
  EXPECT_LT(blended.pa_mpjpe_limbs, alone.pa_mpjpe_limbs);
  EXPECT_NEAR(blended.joint2d_px, alone.joint2d_px, 1e-9) << "the blend changes the depth, not the 2D reading";
}

// The shipped model carries a pose refiner (a learned correction of the
// fitted joints), and the pose solved again to its joints reads the limbs
// better than the fit's answer, from the same 2D reading (interpreter-v20:
// 2.1 mm better over 500 sketches of --seed 900002, SE 0.6).
TEST(ShippedModel, ItsPoseRefinerReadsTheLimbsBetter) {
  PoseRefiner refiner{nullptr};
  loadModel(kModel, nullptr, nullptr, &refiner);
  ASSERT_TRUE(refiner);
  InterpretOptions fit_only;
  fit_only.pose_refiner = false;
  const EvalResult refined = evaluateModel(kModel, heldOutStyle(900002), 150);
  const EvalResult plain = evaluateModel(kModel, heldOutStyle(900002), 150, fit_only);
  EXPECT_LT(refined.pa_mpjpe_limbs, plain.pa_mpjpe_limbs);
  EXPECT_NEAR(refined.joint2d_px, plain.joint2d_px, 1e-9) << "the refiner moves the mannequin, not the 2D reading";
}

// A limb drawn foreshortened may point toward the viewer or away: the
// alternatives offer the other way for such limbs, each drawing the same
// lines as the answer with the named limb turned through the image plane.
// One of the offered poses is often better than the answer (interpreter-v20
// on all 150, five offered: 0.0938 m for the best, against 0.1081 for the answer).
TEST(ShippedModel, OffersForeshortenedLimbsTurnedTheOtherWayInDepth) {
  const std::map<std::string, std::pair<int, int>> segments = {
      {"left upper arm", {body::kLeftShoulder, body::kLeftElbow}},
      {"left forearm", {body::kLeftElbow, body::kLeftWrist}},
      {"right upper arm", {body::kRightShoulder, body::kRightElbow}},
      {"right forearm", {body::kRightElbow, body::kRightWrist}},
      {"left thigh", {body::kLeftHip, body::kLeftKnee}},
      {"left shin", {body::kLeftKnee, body::kLeftAnkle}},
      {"right thigh", {body::kRightHip, body::kRightKnee}},
      {"right shin", {body::kRightKnee, body::kRightAnkle}}};
  Interpreter interpreter(kModel);
  synth::SampleGenerator split(heldOutStyle());
  int limb_alternatives = 0;
  std::vector<double> moved_share;  // each limb alternative's mean 2D move, of the figure's extent
  for (int i = 0; i < 20; ++i) {
    const InterpretResult r = interpreter.interpret(split.generate(std::uint64_t(i)).drawn.rendered.sketch);
    const body::Skeleton skeleton = body::Skeleton::fromShape(r.shape);
    const body::JointPositions answer = body::forwardKinematics(skeleton, r.pose).position;
    double extent = 0;
    for (const Eigen::Vector3d& p : answer) extent = std::max(extent, (r.project(p) - r.project(answer[0])).norm());
    EXPECT_LE(r.alternatives.size(), size_t(InterpretOptions{}.max_alternatives));
    EXPECT_EQ(std::count_if(r.alternatives.begin(), r.alternatives.end(),
                            [](const Alternative& a) { return a.description.find("whole figure") != std::string::npos; }),
              1)
        << "the figure turned around is always offered";
    for (const Alternative& a : r.alternatives) {
      if (a.description.find("whole figure") != std::string::npos) continue;
      const auto named = std::find_if(segments.begin(), segments.end(),
                                      [&](const auto& s) { return a.description.rfind(s.first + " ", 0) == 0; });
      ASSERT_NE(named, segments.end()) << a.description;
      ++limb_alternatives;
      const auto [proximal, distal] = named->second;
      const body::JointPositions turned = body::forwardKinematics(skeleton, a.pose).position;
      const double before = answer[distal].z() - answer[proximal].z();
      const double after = turned[distal].z() - turned[proximal].z();
      EXPECT_LT(before * after, 0) << a.description << ": the limb crosses the image plane";
      EXPECT_EQ(a.description.find("away") != std::string::npos, after < 0) << a.description;
      EXPECT_TRUE(body::withinLimits(a.pose)) << a.description;
      double moved = 0;  // input pixels, mean over the joints
      for (int j = 0; j < body::kJointCount; ++j) {
        moved += (r.project(turned[j]) - r.project(answer[j])).norm() / body::kJointCount;
      }
      moved_share.push_back(moved / extent);
      EXPECT_LE(moved, InterpretOptions{}.max_alternative_move * extent * (1 + 1e-6))
          << a.description << ": the same drawing";
    }
  }
  RecordProperty("limb_alternatives", limb_alternatives);
  EXPECT_GE(limb_alternatives, 15) << "of 20 sketches' alternatives (2 limbs each at most)";
  // Most keep the drawing to a pixel or two (measured: median 0.6% of the
  // figure's size); none past max_alternative_move, as the interpreter drops those.
  ASSERT_FALSE(moved_share.empty());
  std::nth_element(moved_share.begin(), moved_share.begin() + moved_share.size() / 2, moved_share.end());
  EXPECT_LT(moved_share[moved_share.size() / 2], 0.015);
  const EvalResult e = evaluateModel(kModel, heldOutStyle(), 80);
  RecordProperty("best_offered_gain_mm", int((e.pa_mpjpe_limbs - e.best_offered_pa_mpjpe_limbs) * 1000));
  EXPECT_LT(e.best_offered_pa_mpjpe_limbs, e.pa_mpjpe_limbs - 0.005) << "metres: an offered pose is often better";
}

// The budget for the shipped weights.
TEST(ShippedModel, IsUnder20Megabytes) {
  EXPECT_LT(std::filesystem::file_size(kModel), 20'000'000u);
}

// A scan of a drawing reads about as well as its strokes: tracing loses
// little, and no scan is refused.
TEST(ShippedModel, ReadsScansOfTheSplitAsWellAsTheirStrokes) {
  const EvalResult scan = evaluateModel(kModel, heldOutStyle(), 150, {}, EvalInput::kScan);
  RecordProperty("scan_pa_mpjpe_limbs_mm", int(scan.pa_mpjpe_limbs * 1000));
  EXPECT_EQ(scan.unreadable, 0);
  EXPECT_GE(scan.count, 140);
  EXPECT_LT(scan.pa_mpjpe_limbs, kMaxScanPaMpjpeLimbs);
  EXPECT_LT(scan.pa_mpjpe_limbs, scan.flat_pa_mpjpe_limbs);
  EXPECT_LT(scan.joint2d_px, kMaxJoint2dPx);
}

}  // namespace
}  // namespace mannequin::interpret
