#include <cmath>
#include <numeric>

#include <gtest/gtest.h>

#include "mannequin/core/error.h"
#include "mannequin/poses/pose_library.h"
#include "mannequin/sketch/svg.h"
#include "mannequin/synth/sample.h"

namespace mannequin::synth {
namespace {

using body::BodyPart;
using sketch::LineType;

struct Scene {
  body::BodyShape shape;
  body::PrimitiveBody primitives = body::buildPrimitiveBody(shape);
  body::Skeleton skeleton = body::Skeleton::fromShape(shape);
  body::Pose pose;
  Scene(const std::string& preset) : pose(poses::placeKeyPose(poses::builtinPose(preset), shape)) {}
};

// Options with every magnitude 0 except one.
AugmentOptions nothingBut(double AugmentOptions::*field, double value) {
  AugmentOptions o;
  for (double AugmentOptions::*f :
       {&AugmentOptions::part_translate_sigma, &AugmentOptions::jitter_sigma, &AugmentOptions::hide_part_probability,
        &AugmentOptions::hide_stroke_probability, &AugmentOptions::hide_joint_probability,
        &AugmentOptions::hide_occluded_probability, &AugmentOptions::limb_length_sigma,
        &AugmentOptions::head_size_sigma, &AugmentOptions::overshoot_probability, &AugmentOptions::wobble_amplitude,
        &AugmentOptions::ellipse_overdraw_probability, &AugmentOptions::ellipse_unclosed_probability,
        &AugmentOptions::break_probability, &AugmentOptions::line_width_sigma, &AugmentOptions::rotation_sigma_deg}) {
    o.*f = 0.0;
  }
  o.*field = value;
  return o;
}

OrthoCamera view(double azimuth) {
  return OrthoCamera::fromAngles(azimuth, 0, 0, 200.0, Eigen::Vector2d(256, 400));
}

double meanOcclusion(const RenderedSketch& r, BodyPart part, LineType type) {
  double sum = 0;
  int n = 0;
  for (size_t i = 0; i < r.sketch.strokes.size(); ++i) {
    const auto& s = r.sketch.strokes[i];
    if (s.part == part && s.line_type == type) sum += r.occlusion[i], ++n;
  }
  EXPECT_GT(n, 0) << body::bodyPartName(part);
  return n ? sum / n : -1;
}

TEST(Renderer, FrontStrokesAreVisibleAndStrokesBehindTheTorsoAreNot) {
  const Scene t("t_pose");
  const RenderedSketch front = renderSketch(PosedBody(t.primitives, t.skeleton, t.pose), view(0));
  // Torso outlines end under the shoulder spheres; their length is in view.
  EXPECT_LT(meanOcclusion(front, BodyPart::kUpperTorso, LineType::kSilhouette), 0.25);
  EXPECT_LT(meanOcclusion(front, BodyPart::kLeftForearm, LineType::kSilhouette), 0.25);
  EXPECT_LT(meanOcclusion(front, BodyPart::kHead, LineType::kHeadCross), 0.05);
  const Scene s("stand");
  const PosedBody posed(s.primitives, s.skeleton, s.pose);
  // Seen from its left, the right arm hangs behind the torso.
  const RenderedSketch side = renderSketch(posed, view(90));
  EXPECT_GT(meanOcclusion(side, BodyPart::kRightUpperArm, LineType::kSilhouette), 0.9);
  EXPECT_LT(meanOcclusion(side, BodyPart::kLeftUpperArm, LineType::kSilhouette), 0.3);
}

TEST(Renderer, DrawsEveryLineTypeAndHeadCross) {
  const Scene s("walk");
  const RenderedSketch r = renderSketch(PosedBody(s.primitives, s.skeleton, s.pose), view(30));
  std::vector<int> count(sketch::kLineTypeCount, 0);
  for (const auto& st : r.sketch.strokes) ++count[static_cast<int>(st.line_type)];
  for (LineType t : {LineType::kSilhouette, LineType::kContour, LineType::kCrease, LineType::kBorder,
                     LineType::kHeadCross, LineType::kJoint}) {
    EXPECT_GT(count[static_cast<int>(t)], 0) << sketch::lineTypeName(t);
  }
  EXPECT_EQ(count[static_cast<int>(LineType::kHeadCross)], 2);
  EXPECT_EQ(count[static_cast<int>(LineType::kJoint)], 12);
  ASSERT_EQ(r.occlusion.size(), r.sketch.strokes.size());
  for (double o : r.occlusion) EXPECT_TRUE(o >= 0 && o <= 1);
}

TEST(Renderer, HiddenLineOptionKeepsOccludedNodes) {
  const Scene s("stand");
  const PosedBody posed(s.primitives, s.skeleton, s.pose);
  RenderOptions hidden;
  hidden.draw_hidden = true;
  const RenderedSketch r = renderSketch(posed, view(90), hidden);
  for (const auto& st : r.sketch.strokes) {
    for (int k = 0; k < st.size(); ++k) EXPECT_TRUE(st.nodeVisible(k));
  }
  EXPECT_GT(meanOcclusion(r, BodyPart::kRightUpperArm, LineType::kSilhouette), 0.9);  // rating kept
}

TEST(Renderer, JointsProjectFromThe3dPoseExactly) {
  SynthOptions o;
  o.augment = AugmentOptions::preset_named("none");
  SampleGenerator g(o);
  for (int i = 0; i < 20; ++i) {
    const SyntheticSample s = g.generate(i);
    const auto fk = body::forwardKinematics(body::Skeleton::fromShape(s.body.shape), s.camera_pose);
    for (int j = 0; j < body::kJointCount; ++j) {
      // The camera-frame pose projects orthographically: u = offset.x + s x, v = offset.y - s y.
      const Eigen::Vector3d& p = fk.position[j];
      const Eigen::Vector2d uv(s.camera.offset.x() + s.camera.scale * p.x(), s.camera.offset.y() - s.camera.scale * p.y());
      EXPECT_LT((uv - s.drawn.rendered.joints_image[j]).norm(), 1e-6) << i << " " << body::jointName(j);
    }
  }
}

TEST(Masks, AgreeWithTheProjectedPrimitives) {
  const Scene s("t_pose");
  const PosedBody posed(s.primitives, s.skeleton, s.pose);
  const OrthoCamera cam = view(0);
  const int size = 128;
  // Masks at 0.25 mask px per image px, offset so the figure fits.
  Eigen::Affine2d to_mask = Eigen::Affine2d::Identity();
  to_mask.translate(Eigen::Vector2d(64 - 0.25 * 256, 64 - 0.25 * 250)).scale(0.25);
  std::vector<uint8_t> masks;
  renderPartMasks(posed, cam, to_mask, size, masks);
  auto label_at = [&](const Eigen::Vector3d& world) {
    const Eigen::Vector2d m = to_mask * cam.project(world);
    return masks[size_t(std::floor(m.y())) * size + size_t(std::floor(m.x()))];
  };
  const auto& primitives = s.primitives.primitives;
  // The head's centre reads as head, the elbow's as the forearm's sphere, the knee as shin.
  EXPECT_EQ(label_at(posed.posed[0].world.translation()), 1 + int(BodyPart::kHead));
  EXPECT_EQ(label_at(posed.transforms.position[body::kLeftElbow]), 1 + int(BodyPart::kLeftForearm));
  EXPECT_EQ(label_at(posed.transforms.position[body::kRightKnee]), 1 + int(BodyPart::kRightShin));
  // Pixels whose ray misses every primitive are background, and hits are labelled.
  int checked = 0;
  for (int y = 0; y < size; y += 3) {
    for (int x = 0; x < size; x += 3) {
      const Eigen::Vector2d uv = to_mask.inverse() * Eigen::Vector2d(x + 0.5, y + 0.5);
      const auto hit = body::intersectRay(posed.posed, cam.unproject(uv, 10.0), -cam.towardViewer());
      const uint8_t label = masks[size_t(y) * size + x];
      if (!hit) {
        EXPECT_EQ(label, 0);
      } else {
        EXPECT_EQ(label, 1 + int(primitives[hit->primitive].part));
      }
      ++checked;
    }
  }
  EXPECT_GT(checked, 1000);
}

// 1,000 samples in optimised builds; fewer in the unoptimised sanitizer
// build, which runs about 50x slower (the ordering is monotone per sample:
// the same seed draws the same numbers and a higher severity hides a superset).
#ifdef NDEBUG
constexpr int kOrderingSamples = 1000;
#else
constexpr int kOrderingSamples = 100;
#endif

TEST(Augment, HeavyHidesMoreThanDefaultAndDefaultMoreThanLight) {
  auto hidden = [](const std::string& preset) {
    SynthOptions o;
    o.augment = AugmentOptions::preset_named(preset);
    o.seed = 42;
    SampleGenerator g(o);
    long total = 0;
    for (int i = 0; i < kOrderingSamples; ++i) total += g.generate(i).drawn.hidden_strokes;
    return total;
  };
  const long light = hidden("light"), normal = hidden("default"), heavy = hidden("heavy");
  EXPECT_GT(heavy, normal);
  EXPECT_GT(normal, light);
  EXPECT_GT(light, hidden("none"));
}

TEST(Augment, SameSeedSameBytesOtherSeedOtherSketch) {
  for (const char* preset : {"none", "syndraw", "default", "heavy"}) {
    SynthOptions o;
    o.augment = AugmentOptions::preset_named(preset);
    o.seed = 7;
    SampleGenerator a(o), b(o);
    for (int i = 0; i < 5; ++i) {
      const SyntheticSample x = a.generate(i), y = b.generate(i);
      EXPECT_EQ(sketch::writeSvg(x.drawn.rendered.sketch), sketch::writeSvg(y.drawn.rendered.sketch));
      EXPECT_EQ(sampleLabels(x).dump(), sampleLabels(y).dump());
    }
    o.seed = 8;
    SampleGenerator c(o);
    EXPECT_NE(sampleLabels(a.generate(0)).dump(), sampleLabels(c.generate(0)).dump());
  }
}

TEST(Augment, SvgRoundTripKeepsStrokesWithinAHundredthOfAPixel) {
  SynthOptions o;
  SampleGenerator g(o);
  const SyntheticSample s = g.generate(3);
  const sketch::Sketch back = sketch::readSvg(sketch::writeSvg(s.drawn.rendered.sketch));
  ASSERT_EQ(back.strokes.size(), s.drawn.rendered.sketch.strokes.size());
  for (size_t i = 0; i < back.strokes.size(); ++i) {
    const auto& a = s.drawn.rendered.sketch.strokes[i];
    const auto& b = back.strokes[i];
    ASSERT_EQ(a.size(), b.size());
    EXPECT_EQ(a.part, b.part);
    EXPECT_EQ(a.line_type, b.line_type);
    for (int k = 0; k < a.size(); ++k) EXPECT_LT((a.points[k] - b.points[k]).norm(), 0.01);
  }
}

TEST(Augment, LimbDistortionMovesTheDrawnJointsWithTheLimbs) {
  const Scene s("t_pose");
  const RenderedSketch clean = renderSketch(PosedBody(s.primitives, s.skeleton, s.pose), view(0));
  AugmentOptions only_limbs = nothingBut(&AugmentOptions::limb_length_sigma, 0.2);
  std::mt19937_64 rng(1);
  const AugmentedSketch a = augmentSketch(clean, only_limbs, rng);
  const auto& j0 = clean.joints_image;
  const auto& j1 = a.rendered.joints_image;
  // Shoulders stay; wrists move along the arm; the upper arm's drawn length changed.
  EXPECT_LT((j1[body::kLeftShoulder] - j0[body::kLeftShoulder]).norm(), 1e-9);
  EXPECT_GT((j1[body::kLeftWrist] - j0[body::kLeftWrist]).norm(), 0.5);
  EXPECT_NEAR((j1[body::kLeftWrist] - j0[body::kLeftWrist]).y(), 0.0, 1e-6);  // along the horizontal arm
}

TEST(PoseSampler, SamplesAreWithinLimitsGroundedAndVaried) {
  std::mt19937_64 rng(3);
  PoseSamplerOptions o;
  int uniform = 0;
  for (int i = 0; i < 100; ++i) {
    const SampledBody b = samplePose(o, rng);
    EXPECT_TRUE(body::withinLimits(b.pose)) << b.source;
    EXPECT_TRUE(b.shape.isValid());
    EXPECT_NEAR(b.shape.stature, 1.75, 0.2);
    const body::Mesh m = body::posedMesh(body::buildPrimitiveBody(b.shape), body::Skeleton::fromShape(b.shape), b.pose,
                                         body::MeshOptions{12, 8});
    // The floor touches the lowest surface point; the tessellated mesh lies on or above it.
    EXPECT_GE(m.vertices.col(1).minCoeff(), -1e-9);
    EXPECT_LT(m.vertices.col(1).minCoeff(), 0.005);
    uniform += b.source.rfind("uniform", 0) == 0;
  }
  EXPECT_GT(uniform, 5);
  EXPECT_LT(uniform, 40);
}

TEST(PoseSampler, DrawsOnlyFromTheChosenKeyPoses) {
  // The default keeps to the core set, so configs written before the extended poses sample as they did.
  PoseSamplerOptions core;
  const auto core_choices = keyPoseChoices(core);
  EXPECT_EQ(core_choices.size(), 78u);
  for (const poses::KeyPose* k : core_choices) EXPECT_EQ(k->set, "core") << k->name;

  PoseSamplerOptions all;
  all.key_pose_set = "all";
  all.held_out_poses = {"walk"};
  const auto all_choices = keyPoseChoices(all);
  EXPECT_EQ(all_choices.size(), poses::builtinPoses().size() - 1);
  for (const poses::KeyPose* k : all_choices) EXPECT_NE(k->name, "walk");

  PoseSamplerOptions only;
  only.key_poses = {"walk", "run"};
  only.held_out_poses = {"run"};
  only.mirror_probability = 0;
  ASSERT_TRUE(only.isValid());
  std::mt19937_64 rng(3);
  for (int i = 0; i < 40; ++i) {
    const std::string source = samplePose(only, rng).source;
    EXPECT_TRUE(source == "walk" || source == "walk+walk" || source == "uniform") << source;
  }

  std::string why;
  PoseSamplerOptions unknown;
  unknown.held_out_poses = {"moonwalk"};
  EXPECT_FALSE(unknown.isValid(&why));
  EXPECT_NE(why.find("moonwalk"), std::string::npos) << why;
  PoseSamplerOptions none = only;
  none.held_out_poses = {"walk", "run"};
  EXPECT_FALSE(none.isValid(&why));
  EXPECT_THROW(samplePose(none, rng), InputError);
}

TEST(PoseSampler, CorePoseWeightDrawsTheCorePosesMoreOften) {
  // walk is core, hopscotch extended: alike, each comes up about half the time; weighted 3 to 1, three quarters.
  PoseSamplerOptions o;
  o.key_poses = {"walk", "hopscotch"};
  o.key_share = 1;
  o.blend_share = 0;
  o.mirror_probability = 0;
  o.max_attempts = 1;
  const int draws = 600;
  auto walk_share = [&](double weight) {
    o.core_pose_weight = weight;
    std::mt19937_64 rng(8);
    int walks = 0;
    for (int i = 0; i < draws; ++i) walks += samplePose(o, rng).source == "walk";
    return double(walks) / draws;
  };
  EXPECT_NEAR(walk_share(1), 0.5, 0.07);
  EXPECT_NEAR(walk_share(3), 0.75, 0.06);

  std::string why;
  o.core_pose_weight = 0;
  EXPECT_FALSE(o.isValid(&why));
  EXPECT_NE(why.find("core_pose_weight"), std::string::npos) << why;
}

TEST(PoseSampler, DetectsInterpenetration) {
  const Scene s("t_pose");
  body::Pose p = s.pose;
  // Left arm swung across the chest through the torso.
  p.rotation[body::kLeftShoulder] = body::fromAnatomical(body::kLeftShoulder, {0.95 * M_PI, 0, 0});
  p.rotation[body::kLeftElbow] = body::fromAnatomical(body::kLeftElbow, {0, 0, 0});
  const auto posed = body::posePrimitives(s.primitives, body::forwardKinematics(s.skeleton, p));
  EXPECT_TRUE(primitivesInterpenetrate(posed));
  EXPECT_FALSE(primitivesInterpenetrate(body::posePrimitives(s.primitives, body::forwardKinematics(s.skeleton, s.pose))));
}

TEST(PoseSampler, KeepsTheContactsAKeyPoseHasOnlyWhenAsked) {
  const poses::KeyPose& hands_on_head = poses::builtinPose("hands_behind_head");
  const BoneContacts contacts = keyPoseContacts(hands_on_head);
  ASSERT_FALSE(contacts.empty());
  EXPECT_TRUE(keyPoseContacts(poses::builtinPose("stand")).empty());

  // Unperturbed, the pose always has its contacts: off, every draw is rejected; on, the first is kept.
  PoseSamplerOptions o;
  o.key_poses = {"hands_behind_head"};
  o.key_share = 1;
  o.blend_share = 0;
  o.perturb_sigma_deg = o.spine_sigma_deg = o.shape_sigma = 0;
  o.max_attempts = 5;
  std::mt19937_64 rng(4);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(samplePose(o, rng).attempts, 5);
  o.allow_key_pose_contacts = true;
  int mirrored = 0;
  for (int i = 0; i < 12; ++i) {
    const SampledBody b = samplePose(o, rng);
    EXPECT_EQ(b.attempts, 1) << b.source;
    const bool is_mirrored = b.source.find("mirrored") != std::string::npos;
    mirrored += is_mirrored;
    const body::Pose drawn = is_mirrored ? body::mirrorPose(hands_on_head.pose) : hands_on_head.pose;
    const body::Pose want = body::clampToLimits(drawn);
    EXPECT_TRUE(b.pose.rotation[body::kLeftElbow].isApprox(want.rotation[body::kLeftElbow], 1e-9)) << b.source;
  }
  EXPECT_GT(mirrored, 0);  // the mirrored contacts are allowed too

  // A contact the key pose does not have still counts: an arm through the chest.
  const Scene s("t_pose");
  body::Pose p = s.pose;
  p.rotation[body::kLeftShoulder] = body::fromAnatomical(body::kLeftShoulder, {0.95 * M_PI, 0, 0});
  const auto posed = body::posePrimitives(s.primitives, body::forwardKinematics(s.skeleton, p));
  EXPECT_TRUE(primitivesInterpenetrate(posed, contacts));
  EXPECT_FALSE(primitivesInterpenetrate(posed, interpenetratingBones(posed)));
}

TEST(Camera, SamplerCoversFrontThreeQuarterAndBackViews) {
  std::mt19937_64 rng(5);
  int front = 0, back = 0;
  for (int i = 0; i < 2000; ++i) {
    const OrthoCamera c = sampleCamera(CameraSamplerOptions{}, rng);
    EXPECT_GE(c.elevation_deg, -20);
    EXPECT_LE(c.elevation_deg, 35);
    front += std::abs(c.azimuth_deg) < 30;
    back += std::abs(c.azimuth_deg) > 120;
  }
  EXPECT_GT(front, 700);
  EXPECT_GT(back, 50);
}

}  // namespace
}  // namespace mannequin::synth
