// Table 1 from a study database filled directly (the HTTP path is in
// study_api_test): which sessions go in which row, mean and sd, the CSV.
#include "mannequin/study/report.h"

#include <unistd.h>

#include <filesystem>
#include <sstream>

#include <gtest/gtest.h>

#include "study_test_util.h"

namespace mannequin::study {
namespace {

namespace fs = std::filesystem;
using namespace testing;

const MetricOptions kFast{500, 1};

std::vector<std::string> split(const std::string& text, char by) {
  std::vector<std::string> out;
  std::string item;
  std::istringstream in(text);
  while (std::getline(in, item, by)) out.push_back(item);
  if (!text.empty() && text.back() == by) out.push_back("");
  return out;
}

TEST(StudyReport, SummaryIsMeanAndSampleSd) {
  const Summary s = summarize({1, 2, 3, 4});
  EXPECT_EQ(s.n, 4);
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  ASSERT_TRUE(s.sd);
  EXPECT_NEAR(*s.sd, 1.2909944487, 1e-9);
  EXPECT_FALSE(summarize({7}).sd);
  EXPECT_EQ(summarize({}).n, 0);
}

class StudyReportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = (fs::temp_directory_path() / ("mannequin-study-report-" + std::to_string(::getpid()) + ".db")).string();
    for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(path_ + suffix);
    store_ = std::make_unique<StudyStore>(path_);
  }
  void TearDown() override {
    store_.reset();
    for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(path_ + suffix);
  }

  // A finished session: its events in one batch, its final pose.
  std::int64_t session(Mode mode, const std::string& participant, const std::string& reference,
                       const json& events, const json* final_pose, bool practice = false) {
    NewSession n{participant, mode, reference, practice};
    const std::int64_t id = store_->createSession(n, referencePoseJson(referencePose(reference)));
    // A braced list of one event makes that event, not an array of it.
    const json list = events.is_array() ? events : json::array({events});
    store_->appendBatch(id, eventBatchFromJson({{"seq", 1}, {"events", list}}));
    if (final_pose) {
      store_->finishSession(id, *final_pose, [&](const Session& s, const std::vector<StoredEvent>& e) {
        return sessionMetrics(s, e, *final_pose, kFast).toJson();
      });
    }
    return id;
  }

  std::string path_;
  std::unique_ptr<StudyStore> store_;
};

TEST_F(StudyReportTest, RowsComeFromTheRightSessions) {
  const body::Pose archer = referenceBodyPose("archer"), stork = referenceBodyPose("stork");
  // Manual: P1 exact after 100 s, P2 an arm off after 300 s.
  const json exact = poseJson(archer), arm_off = poseJson(bent(stork, body::kLeftShoulder, 40));
  session(Mode::kManual, "P1", "archer", {eventJson(0, "task_start"), eventJson(60000, "fk", {{"joint", "neck"}}),
                                          eventJson(100000, "task_done")},
          &exact);
  session(Mode::kManual, "P2", "stork", {eventJson(0, "task_start"), eventJson(300000, "task_done")}, &arm_off);
  // Sketch: P1 predicted stork with the arm off after 40 s of sketching, then refined it exactly in 20 s;
  // P2 sketched archer for 30 s and took the prediction as it was.
  const json predicted = poseJson(bent(stork, body::kLeftShoulder, 40), {}, "camera");
  const json exact_stork = poseJson(stork);
  const json predicted_archer = poseJson(bent(archer, body::kRightElbow, 30), {}, "camera");
  session(Mode::kSketch, "P1", "stork",
          {eventJson(0, "task_start"), eventJson(39000, "stroke", {{"stroke", smallSketch()["strokes"][0]}}),
           eventJson(40000, "interpret", {{"sketch", smallSketch()}, {"result", predicted}}),
           eventJson(55000, "ik", {{"joint", "left_wrist"}}), eventJson(60000, "task_done")},
          &exact_stork);
  session(Mode::kSketch, "P2", "archer",
          {eventJson(0, "task_start"), eventJson(30000, "interpret", {{"sketch", smallSketch()}, {"result", predicted_archer}}),
           eventJson(30000, "task_done")},
          &predicted_archer);
  // Left out: a practice session, an unfinished one.
  session(Mode::kSketch, "P3", "victory", {eventJson(0, "task_start")}, &exact, /*practice=*/true);
  session(Mode::kManual, "P3", "victory", {eventJson(0, "task_start")}, nullptr);

  const StudyReport r = studyReport(*store_, kFast);
  EXPECT_EQ(r.participants, 2);
  EXPECT_EQ(r.finished, 4);
  EXPECT_EQ(r.unfinished, 1);
  EXPECT_EQ(r.practice, 1);
  ASSERT_EQ(r.rows.size(), 4u);
  const ReportRow &canonical = r.rows[0], &manual = r.rows[1], &prediction = r.rows[2], &sketch = r.rows[3];
  EXPECT_EQ(canonical.label, "Canonical pose");
  EXPECT_EQ(manual.label, "Manual refine");
  EXPECT_EQ(prediction.label, "Sketch prediction");
  EXPECT_EQ(sketch.label, "Sketch + refine");

  const auto score = [&](const json& pose, const std::string& reference) {
    return scorePose(pose, referencePoseJson(referencePose(reference)), kFast);
  };
  const PoseScore arm = score(arm_off, "stork"), elbow = score(predicted_archer, "archer");
  const PoseScore t_archer = score(poseJson(body::Pose()), "archer"), t_stork = score(poseJson(body::Pose()), "stork");
  EXPECT_EQ(canonical.sessions, 4);
  EXPECT_NEAR(canonical.joint3d.mean, (t_archer.joint3d + t_stork.joint3d) / 2, 1e-12);
  EXPECT_FALSE(canonical.time);

  EXPECT_EQ(manual.sessions, 2);
  EXPECT_NEAR(manual.joint3d.mean, arm.joint3d / 2, 1e-12);
  EXPECT_NEAR(manual.chamfer.mean, arm.chamfer / 2, 1e-12);
  EXPECT_NEAR(*manual.joint3d.sd, arm.joint3d / std::sqrt(2.0), 1e-12);
  EXPECT_DOUBLE_EQ(manual.time->mean, 200.0);

  EXPECT_EQ(prediction.sessions, 2);
  EXPECT_NEAR(prediction.joint3d.mean, (arm.joint3d + elbow.joint3d) / 2, 1e-12);
  EXPECT_DOUBLE_EQ(prediction.time->mean, 35.0);  // sketching only: 40 s and 30 s

  EXPECT_EQ(sketch.sessions, 2);
  EXPECT_NEAR(sketch.joint3d.mean, elbow.joint3d / 2, 1e-12);
  EXPECT_DOUBLE_EQ(sketch.time->mean, 45.0);  // 60 s and 30 s

  const std::string table = reportTable(r);
  EXPECT_NE(table.find("| Sketch + refine | 2 |"), std::string::npos) << table;
  EXPECT_NE(table.find("200.0 ± 141.4"), std::string::npos) << table;
  EXPECT_NE(table.find("1 unfinished"), std::string::npos) << table;
}

TEST_F(StudyReportTest, CsvHasAHeaderAndOneLinePerRowWithEmptyFieldsForMissingValues) {
  const json exact = poseJson(referenceBodyPose("conductor"));
  session(Mode::kManual, "P1", "conductor", {eventJson(0, "task_start"), eventJson(90500, "task_done")}, &exact);
  const std::string csv = reportCsv(studyReport(*store_, kFast));
  const auto lines = split(csv, '\n');
  ASSERT_EQ(lines.size(), 6u) << csv;  // header, 4 rows, the empty piece after the last newline
  EXPECT_EQ(lines[0], "row,sessions,chamfer_mean_m,chamfer_sd_m,joint3d_mean_m,joint3d_sd_m,time_n,time_mean_s,time_sd_s");
  EXPECT_EQ(lines[5], "");
  for (int i = 1; i <= 4; ++i) EXPECT_EQ(split(lines[i], ',').size(), 9u) << lines[i];
  const auto canonical = split(lines[1], ','), manual = split(lines[2], ','), prediction = split(lines[3], ',');
  EXPECT_EQ(canonical[0], "Canonical pose");
  EXPECT_EQ(canonical[1], "1");
  EXPECT_GT(std::stod(canonical[4]), 0.08);
  EXPECT_EQ(canonical[3], "");  // no sd of one session
  EXPECT_EQ(canonical[6], "");  // no time for the canonical pose
  EXPECT_EQ(canonical[7], "");
  EXPECT_EQ(manual[0], "Manual refine");
  EXPECT_EQ(manual[2], "0.000000");
  EXPECT_EQ(manual[4], "0.000000");
  EXPECT_EQ(manual[6], "1");
  EXPECT_EQ(manual[7], "90.500000");
  EXPECT_EQ(manual[8], "");
  EXPECT_EQ(prediction[0], "Sketch prediction");
  EXPECT_EQ(prediction[1], "0");
  EXPECT_EQ(prediction[2], "");
  EXPECT_EQ(prediction[6], "0");
  EXPECT_EQ(split(lines[4], ',')[0], "Sketch + refine");
}

}  // namespace
}  // namespace mannequin::study
