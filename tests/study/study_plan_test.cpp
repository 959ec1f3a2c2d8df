// The reference poses kept out of the presets, and the per-participant plan.
#include "mannequin/study/task_plan.h"

#include <map>
#include <set>

#include <gtest/gtest.h>

#include "mannequin/eval/metrics.h"
#include "mannequin/poses/pose_library.h"
#include "mannequin/study/reference_poses.h"
#include "mannequin/study/session_metrics.h"

namespace mannequin::study {
namespace {

TEST(StudyReferences, AreWithinTheLimitsAndUnlikeEveryPreset) {
  const auto& references = referencePoses();
  ASSERT_GE(references.size(), 6u);
  std::set<std::string> presets;
  for (const poses::KeyPose& p : poses::builtinPoses()) presets.insert(p.name);
  const body::BodyShape shape;
  const body::Skeleton skeleton = body::Skeleton::fromShape(shape);
  // MPJPE after rigid alignment, as the study measures it (without the
  // Chamfer part, which this many comparisons do not need).
  const auto joint3d = [&](const body::Pose& a, const body::Pose& b) {
    std::vector<int> all(body::kJointCount);
    for (int j = 0; j < body::kJointCount; ++j) all[j] = j;
    const Eigen::MatrixX3d pa = eval::selectJoints(body::forwardKinematics(skeleton, a).position, all);
    const Eigen::MatrixX3d pb = eval::selectJoints(body::forwardKinematics(skeleton, b).position, all);
    return eval::meanDistance(eval::rigidAlignment(pa, pb).apply(pa), pb);
  };
  EXPECT_NEAR(joint3d(body::mirrorPose(referencePoses()[0].pose), referencePoses()[1].pose),
              scorePose(body::mirrorPose(referencePoses()[0].pose), referencePoses()[1].pose, shape, {300, 1}).joint3d,
              1e-12);
  for (const poses::KeyPose& r : references) {
    EXPECT_FALSE(r.description.empty()) << r.name;
    EXPECT_FALSE(presets.count(r.name)) << r.name << " is also a preset";
    const auto violations = body::limitViolations(r.pose);
    EXPECT_TRUE(violations.empty()) << r.name << ": " << (violations.empty() ? "" : violations.front());
    // No preset, nor its mirror image, is the same pose: at least 5 cm mean joint error apart.
    double nearest = 1e9;
    std::string nearest_name;
    for (const poses::KeyPose& p : poses::builtinPoses()) {
      for (const body::Pose& candidate : {p.pose, body::mirrorPose(p.pose)}) {
        const double d = joint3d(candidate, r.pose);
        if (d < nearest) {
          nearest = d;
          nearest_name = p.name;
        }
      }
    }
    EXPECT_GT(nearest, 0.05) << r.name << " is too close to the preset " << nearest_name;
    // And the T-pose is far from it (Table 1's "Canonical pose" row means something).
    EXPECT_GT(joint3d(body::Pose(), r.pose), 0.08) << r.name;
  }
  EXPECT_THROW(referencePose("walk"), StudyError);
  const nlohmann::json j = referencePoseJson(referencePose("archer"));
  EXPECT_EQ(j["format"], "mannequin-pose/1");
  EXPECT_EQ(j["frame"], "world");
  EXPECT_EQ(j["name"], "archer");
  EXPECT_EQ(j["joints"].size(), 24u);
}

TEST(StudyPlan, IsTheSameForTheSameParticipantAndVariesBetweenThem) {
  const auto a = taskPlan("P01"), b = taskPlan("P01");
  ASSERT_EQ(a.size(), 2u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].mode, b[i].mode);
    EXPECT_EQ(a[i].reference, b[i].reference);
  }
  std::set<std::string> plans;
  std::map<std::string, int> firsts, references;
  constexpr int kParticipants = 400;
  for (int p = 0; p < kParticipants; ++p) {
    const auto tasks = taskPlan(std::string("P").append(std::to_string(p)));
    ASSERT_EQ(tasks.size(), 2u);
    EXPECT_EQ(tasks[0].number, 1);
    EXPECT_EQ(tasks[1].number, 2);
    EXPECT_NE(tasks[0].mode, tasks[1].mode) << "one task in each mode";
    EXPECT_NE(tasks[0].reference, tasks[1].reference) << "each task its own reference";
    ++firsts[std::string(modeName(tasks[0].mode))];
    for (const Task& t : tasks) {
      ++references[t.reference];
      EXPECT_NO_THROW(referencePose(t.reference));
    }
    plans.insert(std::string(modeName(tasks[0].mode)) + tasks[0].reference + tasks[1].reference);
  }
  // Both orders about equally often, every reference in use, many different plans.
  EXPECT_GT(firsts["manual"], kParticipants * 0.4);
  EXPECT_GT(firsts["sketch"], kParticipants * 0.4);
  EXPECT_EQ(references.size(), referencePoses().size());
  for (const auto& [name, count] : references) EXPECT_GT(count, 2 * kParticipants / 8 / 2) << name;
  EXPECT_GT(plans.size(), 50u);
}

TEST(StudyPlan, IsFixedAcrossMachines) {
  // FNV-1a + mt19937_64 are fixed by their definitions: this plan is what
  // every build makes for "P01" (changes only if data/study_poses changes).
  const auto tasks = taskPlan("P01");
  EXPECT_EQ(std::string(modeName(tasks[0].mode)) + " " + tasks[0].reference + ", " +
                std::string(modeName(tasks[1].mode)) + " " + tasks[1].reference,
            "sketch archer, manual stork");
}

TEST(StudyPlan, MoreRoundsAlternateTheModesAndRefuseTooMany) {
  PlanOptions two;
  two.rounds = 2;
  const auto tasks = taskPlan("someone", two);
  ASSERT_EQ(tasks.size(), 4u);
  std::set<std::string> refs;
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    refs.insert(tasks[i].reference);
    EXPECT_EQ(tasks[i].mode, tasks[i % 2].mode);
  }
  EXPECT_EQ(refs.size(), 4u);
  PlanOptions many;
  many.rounds = 5;
  EXPECT_FALSE(many.isValid());
  EXPECT_THROW(taskPlan("someone", many), StudyError);
  EXPECT_THROW(taskPlan(""), StudyError);
  EXPECT_THROW(taskPlan("tab\there"), StudyError);
  EXPECT_THROW(taskPlan(std::string(101, 'x')), StudyError);
}

}  // namespace
}  // namespace mannequin::study
