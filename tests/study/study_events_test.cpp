// Reading event batches, and what is computed from a session's events:
// the time spent sketching and refining, and the sketch prediction.
#include "mannequin/study/events.h"

#include <gtest/gtest.h>

#include "study_test_util.h"

namespace mannequin::study {
namespace {

using namespace testing;

// The message of the StudyError (bad input) that reading `body` throws.
std::string refusal(const json& body) {
  try {
    eventBatchFromJson(body);
  } catch (const StudyError& e) {
    EXPECT_EQ(e.kind(), StudyError::Kind::kBadInput);
    return e.what();
  }
  ADD_FAILURE() << "accepted " << body.dump().substr(0, 200);
  return "";
}

json batch(json events, json seq = 1) { return {{"seq", seq}, {"events", events}}; }

TEST(StudyEvents, ReadsABatchOfEveryType) {
  const json pose = poseJson(body::Pose());
  const json events = {eventJson(0, "task_start"),
                       eventJson(500, "stroke", {{"stroke", smallSketch()["strokes"][0]}}),
                       eventJson(600, "stroke_erase", {{"index", 0}}),
                       eventJson(700, "sketch_clear"),
                       eventJson(800, "interpret", {{"sketch", smallSketch(2)}, {"result", pose},
                                                    {"query", {{"fit", true}, {"alternatives", 3}}}}),
                       eventJson(900, "alternative", {{"index", 1}, {"pose", pose}}),
                       eventJson(1000, "fk", {{"joint", "left_elbow"}, {"pose", pose}}),
                       eventJson(1100, "ik", {{"joint", "right_wrist"}}),
                       eventJson(1200, "pose_reset"),
                       eventJson(1300, "undo", {{"of", "pose"}}),
                       eventJson(1400, "redo"),
                       eventJson(1500, "view", {{"azimuth", 30}}),
                       {{"t", 1600}, {"type", "task_done"}}};
  const EventBatch b = eventBatchFromJson(batch(events, 7));
  EXPECT_EQ(b.seq, 7);
  ASSERT_EQ(b.events.size(), events.size());
  EXPECT_EQ(b.events[6].data["joint"], "left_elbow");
  EXPECT_TRUE(b.events.back().data.is_object());  // absent data is {}
  EXPECT_EQ(eventToJson(b.events[1]), events[1]);
  EXPECT_EQ(eventTypes().size(), 13u);
}

TEST(StudyEvents, RefusesBadBatchesSayingWhatIsWrong) {
  const json ok = eventJson(10, "view");
  EXPECT_NE(refusal(json::array()).find("object"), std::string::npos);
  EXPECT_NE(refusal({{"events", {ok}}}).find("seq"), std::string::npos);
  for (const json& seq : {json(0), json(-3), json(1.5), json("1"), json(nullptr)}) {
    EXPECT_NE(refusal(batch({ok}, seq)).find("seq"), std::string::npos) << seq;
  }
  EXPECT_NO_THROW(eventBatchFromJson(batch({ok}, 2.0)));
  EXPECT_NE(refusal({{"seq", 1}, {"events", ok}}).find("events"), std::string::npos);
  EXPECT_NE(refusal(batch({eventJson(-1, "view")})).find("events[0].t"), std::string::npos);
  EXPECT_NE(refusal(batch({ok, {{"t", "soon"}, {"type", "view"}}})).find("events[1].t"), std::string::npos);
  EXPECT_NE(refusal(batch({{{"t", 1}}})).find("type"), std::string::npos);
  const std::string unknown = refusal(batch({eventJson(1, "teleport")}));
  EXPECT_NE(unknown.find("\"teleport\""), std::string::npos);
  EXPECT_NE(unknown.find("stroke, stroke_erase"), std::string::npos) << "lists the types";
  EXPECT_NE(refusal(batch({{{"t", 1}, {"type", "view"}, {"data", 5}}})).find("data"), std::string::npos);
  EXPECT_NE(refusal(batch({eventJson(1, "stroke", {{"points", json::array()}})})).find("data.stroke"),
            std::string::npos);
  EXPECT_NE(refusal(batch({eventJson(1, "interpret", {{"result", poseJson(body::Pose())}})})).find("data.sketch"),
            std::string::npos);
  EXPECT_NE(refusal(batch({eventJson(1, "interpret", {{"sketch", smallSketch()}})})).find("data.result"),
            std::string::npos);
  EXPECT_NE(refusal(batch({eventJson(1, "interpret", {{"sketch", smallSketch()}, {"result", {{"joints", 1}}}})}))
                .find("data.result"),
            std::string::npos);
  EXPECT_NE(refusal(batch({eventJson(1, "interpret", {{"sketch", {{"strokes", 3}}}, {"result", poseJson(body::Pose())}})}))
                .find("sketch"),
            std::string::npos);
  EXPECT_NE(refusal(batch({eventJson(1, "fk")})).find("data.joint"), std::string::npos);
  EXPECT_NE(refusal(batch({eventJson(1, "ik", {{"joint", "left_thumb"}})})).find("data.joint"), std::string::npos);
  EXPECT_NE(refusal(batch({eventJson(1, "undo", {{"of", "everything"}})})).find("data.of"), std::string::npos);
  EXPECT_NE(refusal(batch({eventJson(1, "alternative")})).find("data.pose"), std::string::npos);
  EXPECT_NE(refusal(batch({eventJson(1, "fk", {{"joint", "neck"}, {"pose", {{"body_pose", 1}}}})})).find("data.pose"),
            std::string::npos);
  json many = json::array();
  for (int i = 0; i <= kMaxEventsPerBatch; ++i) many.push_back(ok);
  EXPECT_NE(refusal(batch(many)).find("at most"), std::string::npos);
}

TEST(StudyEvents, TimeLeadingUpToAnEventCountsForItsActivity) {
  // A sketch session: 3.5 s drawing (a view change in it counts as
  // drawing), 6.5 s up to the first FK edit, a view change and an undo while
  // refining, 1 s of drawing again, and the last 2 s neutral (refining, the
  // phase then) before Done.
  const std::vector<StoredEvent> events = {
      stored(0, "task_start"),           stored(1000, "stroke"),
      stored(2500, "view"),              stored(3000, "stroke"),
      stored(3500, "interpret"),         stored(10000, "fk"),
      stored(11000, "view"),             stored(12000, "undo", {{"of", "pose"}}),
      stored(14000, "ik"),               stored(15000, "stroke"),
      stored(16000, "ik"),               stored(18000, "task_done"),
      stored(25000, "view")};  // after Done: not counted
  const TimeSpent time = timeSpent(events, Mode::kSketch);
  EXPECT_DOUBLE_EQ(time.sketching_s, 3.5 + 1.0);
  EXPECT_DOUBLE_EQ(time.refining_s, 6.5 + 1 + 1 + 2 + 1 + 2);
  EXPECT_DOUBLE_EQ(time.total_s, 18.0);
}

TEST(StudyEvents, ManualSessionsStartInTheRefiningPhase) {
  const std::vector<StoredEvent> events = {stored(0, "task_start"), stored(4000, "view"), stored(9000, "fk"),
                                           stored(9500, "undo", {{"of", "sketch"}}), stored(12000, "task_done")};
  const TimeSpent time = timeSpent(events, Mode::kManual);
  EXPECT_DOUBLE_EQ(time.refining_s, 9.0);
  EXPECT_DOUBLE_EQ(time.sketching_s, 3.0);  // the undo of a stroke and the neutral time after it
  EXPECT_DOUBLE_EQ(time.total_s, 12.0);
  // No task_done: the clock stops at the last event; a clock stepping back adds nothing.
  const std::vector<StoredEvent> open = {stored(1000, "fk"), stored(800, "ik"), stored(2000, "view")};
  const TimeSpent t2 = timeSpent(open, Mode::kManual);
  EXPECT_DOUBLE_EQ(t2.refining_s, 2.0);
  EXPECT_DOUBLE_EQ(timeSpent({}, Mode::kSketch).total_s, 0.0);
}

TEST(StudyEvents, TheSketchPredictionIsThePoseOnScreenWhenRefinementBegins) {
  const json a = poseJson(body::Pose()), b = poseJson(bent(body::Pose(), body::kLeftElbow, 30)),
             c = poseJson(bent(body::Pose(), body::kLeftElbow, 60)), d = poseJson(bent(body::Pose(), body::kNeck, 20));
  const auto interpret = [](double t, const json& result) {
    return stored(t, "interpret", {{"sketch", smallSketch()}, {"result", result}});
  };
  EXPECT_FALSE(sketchPrediction({stored(0, "task_start"), stored(10, "fk", {{"joint", "neck"}})}));
  // The last interpretation before the first refinement that follows one.
  const auto p = sketchPrediction({stored(0, "fk", {{"joint", "neck"}}), interpret(1, a), interpret(2, b),
                                   stored(3, "view"), stored(4, "ik", {{"joint", "left_wrist"}}), interpret(5, c)});
  ASSERT_TRUE(p);
  EXPECT_EQ(*p, b);
  // A depth alternative picked before refining replaces it.
  const auto q = sketchPrediction({interpret(1, a), stored(2, "alternative", {{"index", 0}, {"pose", d}}),
                                   stored(3, "pose_reset")});
  ASSERT_TRUE(q);
  EXPECT_EQ(*q, d);
  // Never refined: the last interpretation.
  const auto r = sketchPrediction({interpret(1, a), interpret(2, c), stored(3, "task_done")});
  ASSERT_TRUE(r);
  EXPECT_EQ(*r, c);
}

TEST(StudyEvents, UndoAndRedoCountForWhatTheyChanged) {
  Event e;
  e.type = "undo";
  EXPECT_EQ(eventActivity(e), Activity::kNeutral);
  e.data = {{"of", "sketch"}};
  EXPECT_EQ(eventActivity(e), Activity::kSketching);
  e.type = "redo";
  e.data = {{"of", "pose"}};
  EXPECT_EQ(eventActivity(e), Activity::kRefining);
  e.type = "interpret";
  EXPECT_EQ(eventActivity(e), Activity::kSketching);
  e.type = "pose_reset";
  EXPECT_EQ(eventActivity(e), Activity::kRefining);
  e.type = "task_done";
  EXPECT_EQ(eventActivity(e), Activity::kNeutral);
}

}  // namespace
}  // namespace mannequin::study
