// Study mode through the real HTTP API: the server in-process on an
// ephemeral port with a study database and the shipped model, spoken to as
// the browser would; then the report and the replay from what it stored.
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <functional>
#include <map>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../support/canvas_json.h"
#include "mannequin/interpret/evaluation.h"
#include "mannequin/interpret/interpreter.h"
#include "mannequin/server/server.h"
#include "mannequin/sketch/sketch_json.h"
#include "mannequin/study/replay.h"
#include "mannequin/study/report.h"
#include "mannequin/study/task_plan.h"
#include "mannequin/synth/sample.h"
#include "study_test_util.h"

// After Eigen: httplib.h includes <resolv.h>, whose `_res` macro breaks
// Eigen's headers parsed after it.
#include <httplib.h>

namespace mannequin::study {
namespace {

namespace fs = std::filesystem;
using namespace testing;

const std::string kModel = std::string(MANNEQUIN_SOURCE_DIR) + "/models/interpreter.pt";

using mannequin::test_support::canvasJson;

json figureSketch(std::uint64_t index) {
  synth::SampleGenerator generator(interpret::heldOutStyle());
  return canvasJson(generator.generate(index).drawn.rendered.sketch);
}

json interpretLocally(interpret::Interpreter& interpreter, const json& sketch, const json& query) {
  interpret::InterpretOptions options;
  if (query.contains("fit")) options.fit = query["fit"].get<bool>();
  if (query.contains("alternatives")) options.max_alternatives = query["alternatives"].get<int>();
  return interpret::resultToJson(interpreter.interpret(sketch::sketchFromJson(sketch), options));
}

// Requests to one server, checking status and content type.
struct Api {
  int port;

  std::unique_ptr<httplib::Client> client() const {
    auto c = std::make_unique<httplib::Client>("127.0.0.1", port);
    c->set_read_timeout(60, 0);
    return c;
  }
  json post(const std::string& path, const json& body, int status = 200) const {
    const auto r = client()->Post(path, body.dump(), "application/json");
    EXPECT_TRUE(r) << path;
    if (!r) return nullptr;
    EXPECT_EQ(r->status, status) << path << ": " << r->body;
    EXPECT_NE(r->get_header_value("Content-Type").find("application/json"), std::string::npos);
    return json::parse(r->body, nullptr, false);
  }
  json get(const std::string& path, int status = 200) const {
    const auto r = client()->Get(path);
    EXPECT_TRUE(r) << path;
    if (!r) return nullptr;
    EXPECT_EQ(r->status, status) << path << ": " << r->body;
    return json::parse(r->body, nullptr, false);
  }
  std::int64_t newSession(const std::string& participant, const std::string& mode, const std::string& reference) const {
    const json r = post("/api/study/sessions", {{"participant", participant}, {"mode", mode}, {"reference", reference}});
    return r.value("id", std::int64_t{-1});
  }
};

std::string sessionPath(std::int64_t id, const std::string& what = "") {
  return "/api/study/sessions/" + std::to_string(id) + what;
}

class StudyApiTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("mannequin_study_api_test_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
    interpreter_ = std::make_shared<interpret::Interpreter>(kModel, 1);
    server_ = startServer("study.db");
  }
  static void TearDownTestSuite() {
    server_.reset();
    interpreter_.reset();
    fs::remove_all(root_);
  }
  // A server sharing the suite's interpreter, with the study database root/<name>.
  static std::unique_ptr<server::Server> startServer(const std::string& name) {
    server::ServerOptions o;
    o.port = 0;
    o.model_path = kModel;
    o.study_db = (root_ / name).string();
    auto s = std::make_unique<server::Server>(o, interpreter_);
    s->start();
    return s;
  }

  Api api_{server_->port()};
  static fs::path root_;
  static std::shared_ptr<interpret::Interpreter> interpreter_;
  static std::unique_ptr<server::Server> server_;
};
fs::path StudyApiTest::root_;
std::shared_ptr<interpret::Interpreter> StudyApiTest::interpreter_;
std::unique_ptr<server::Server> StudyApiTest::server_;

// An error answer that says what is wrong.
void expectError(const json& body, const std::string& says) {
  ASSERT_TRUE(body.is_object() && body.contains("error")) << body.dump();
  EXPECT_NE(body["error"].get<std::string>().find(says), std::string::npos)
      << "\"" << body["error"].get<std::string>() << "\" should mention \"" << says << "\"";
}

TEST_F(StudyApiTest, AScriptedStudyGivesTheExpectedTableRows) {
  // Its own database, so the table holds this study only.
  const auto own = startServer("scripted.db");
  const Api api{own->port()};
  const auto post = [&](const std::string& path, const json& body, int status = 200) { return api.post(path, body, status); };
  const auto get = [&](const std::string& path) { return api.get(path); };
  const auto newSession = [&](const std::string& p, const std::string& m, const std::string& r) {
    return api.newSession(p, m, r);
  };
  const json status = get("/api/study");
  EXPECT_EQ(status["enabled"], true);
  EXPECT_EQ(status["event_types"].size(), eventTypes().size());

  // Participant P01's plan: one task per mode, each with its reference pose.
  const json plan = get("/api/study/plan?participant=P01");
  ASSERT_EQ(plan["tasks"].size(), 2u) << plan.dump();
  const auto tasks = taskPlan("P01");
  std::string manual_ref, sketch_ref;
  for (std::size_t i = 0; i < 2; ++i) {
    const json& t = plan["tasks"][i];
    EXPECT_EQ(t["task"], i + 1);
    EXPECT_EQ(t["mode"], std::string(modeName(tasks[i].mode)));
    EXPECT_EQ(t["reference"], tasks[i].reference);
    EXPECT_EQ(t["pose"], referencePoseJson(referencePose(tasks[i].reference)));
    EXPECT_TRUE(t["session"].is_null());
    (t["mode"] == "manual" ? manual_ref : sketch_ref) = t["reference"];
  }
  const MetricOptions metrics;  // the server's defaults
  const json manual_reference = referencePoseJson(referencePose(manual_ref));
  const json sketch_reference = referencePoseJson(referencePose(sketch_ref));

  // Manual task: 12 s of FK/IK from the T-pose, ending with the left elbow 25 degrees off.
  const std::int64_t manual = newSession("P01", "manual", manual_ref);
  ASSERT_GT(manual, 0);
  const json t_pose = poseJson(body::Pose());
  EXPECT_EQ(post(sessionPath(manual, "/events"),
                 {{"seq", 1},
                  {"events", {eventJson(0, "task_start"), eventJson(2000, "view", {{"azimuth", 40}}),
                              eventJson(5000, "fk", {{"joint", "left_shoulder"}, {"pose", t_pose}})}}}),
            json({{"acked", 1}, {"duplicate", false}}));
  EXPECT_EQ(post(sessionPath(manual, "/events"),
                 {{"seq", 2},
                  {"events", {eventJson(9000, "ik", {{"joint", "left_wrist"}}), eventJson(9500, "undo", {{"of", "pose"}}),
                              eventJson(12000, "task_done")}}})["acked"],
            2);
  const json manual_final = poseJson(bent(referenceBodyPose(manual_ref), body::kLeftElbow, 25));
  const json manual_metrics = post(sessionPath(manual, "/finish"), {{"pose", manual_final}});
  const PoseScore want_manual = scorePose(manual_final, manual_reference, metrics);
  EXPECT_EQ(manual_metrics["session"], manual);
  EXPECT_NEAR(manual_metrics["final"]["joint3d"].get<double>(), want_manual.joint3d, 1e-12);
  EXPECT_NEAR(manual_metrics["final"]["chamfer"].get<double>(), want_manual.chamfer, 1e-12);
  EXPECT_GT(want_manual.joint3d, 0.005);
  EXPECT_TRUE(manual_metrics["prediction"].is_null());
  EXPECT_DOUBLE_EQ(manual_metrics["time"]["refining_s"].get<double>(), 12.0);
  EXPECT_DOUBLE_EQ(manual_metrics["time"]["sketching_s"].get<double>(), 0.0);

  // Sketch task: two strokes and an interpretation over 4 s (the figure
  // comes from the server's own /api/interpret), then 11 s of refinement.
  const std::int64_t sketched = newSession("P01", "sketch", sketch_ref);
  ASSERT_GT(sketched, 0);
  const json sketch = figureSketch(3);
  const json query = {{"fit", true}, {"alternatives", 3}};
  const json result = post("/api/interpret?fit=true&alternatives=3", sketch);
  ASSERT_EQ(result["format"], "mannequin-pose/1");
  json strokes = json::array();
  for (int s = 0; s < 2; ++s) strokes.push_back(eventJson(1000.0 + 1000 * s, "stroke", {{"stroke", sketch["strokes"][s]}}));
  EXPECT_EQ(post(sessionPath(sketched, "/events"), {{"seq", 1}, {"events", strokes}})["acked"], 1);
  EXPECT_EQ(post(sessionPath(sketched, "/events"),
                 {{"seq", 2},
                  {"events", {eventJson(4000, "interpret", {{"sketch", sketch}, {"query", query}, {"result", result}}),
                              eventJson(8000, "fk", {{"joint", "right_knee"}}), eventJson(15000, "task_done")}}})["acked"],
            2);
  const json sketch_final = poseJson(bent(referenceBodyPose(sketch_ref), body::kRightKnee, 15));
  const json sketch_metrics = post(sessionPath(sketched, "/finish"), {{"pose", sketch_final}});
  const PoseScore want_prediction = scorePose(result, sketch_reference, metrics);
  const PoseScore want_sketch = scorePose(sketch_final, sketch_reference, metrics);
  ASSERT_TRUE(sketch_metrics["prediction"].is_object()) << sketch_metrics.dump();
  EXPECT_NEAR(sketch_metrics["prediction"]["joint3d"].get<double>(), want_prediction.joint3d, 1e-12);
  EXPECT_NEAR(sketch_metrics["final"]["joint3d"].get<double>(), want_sketch.joint3d, 1e-12);
  EXPECT_DOUBLE_EQ(sketch_metrics["time"]["sketching_s"].get<double>(), 4.0);
  EXPECT_DOUBLE_EQ(sketch_metrics["time"]["refining_s"].get<double>(), 11.0);
  EXPECT_EQ(sketch_metrics["interpretations"], 1);

  // The sessions as stored.
  const json m = get(sessionPath(manual));
  EXPECT_EQ(m["events"], 6);
  EXPECT_EQ(m["batches"], 2);
  EXPECT_EQ(m["last_seq"], 2);
  EXPECT_EQ(m["last_t"], 12000);
  EXPECT_EQ(m["participant"], "P01");
  EXPECT_EQ(m["mode"], "manual");
  EXPECT_TRUE(m["finished"].is_string());
  json stored_metrics = manual_metrics;
  stored_metrics.erase("session");
  EXPECT_EQ(m["metrics"], stored_metrics);
  EXPECT_EQ(get(sessionPath(sketched))["events"], 5);
  // The plan now shows both tasks done, so a reloaded page can go on.
  const json after = get("/api/study/plan?participant=P01");
  for (const json& t : after["tasks"]) {
    EXPECT_EQ(t["session"]["finished"], true) << t.dump();
    EXPECT_EQ(t["session"]["id"], t["mode"] == "manual" ? manual : sketched);
  }

  // Table 1 from the database the server wrote.
  const StudyStore store(own->options().study_db, false);
  const StudyReport report = studyReport(store, metrics);
  ASSERT_EQ(report.rows.size(), 4u);
  EXPECT_EQ(report.participants, 1);
  EXPECT_EQ(report.finished, 2);
  std::map<std::string, ReportRow> rows;
  for (const ReportRow& r : report.rows) rows[r.label] = r;
  const PoseScore t_manual = scorePose(t_pose, manual_reference, metrics),
                  t_sketch = scorePose(t_pose, sketch_reference, metrics);
  {
    EXPECT_EQ(rows["Canonical pose"].sessions, 2);
    EXPECT_NEAR(rows["Canonical pose"].joint3d.mean, (t_manual.joint3d + t_sketch.joint3d) / 2, 1e-12);
    EXPECT_NEAR(rows["Canonical pose"].chamfer.mean, (t_manual.chamfer + t_sketch.chamfer) / 2, 1e-12);
    EXPECT_EQ(rows["Manual refine"].sessions, 1);
    EXPECT_NEAR(rows["Manual refine"].joint3d.mean, want_manual.joint3d, 1e-12);
    EXPECT_NEAR(rows["Manual refine"].chamfer.mean, want_manual.chamfer, 1e-12);
    EXPECT_DOUBLE_EQ(rows["Manual refine"].time->mean, 12.0);
    EXPECT_EQ(rows["Sketch prediction"].sessions, 1);
    EXPECT_NEAR(rows["Sketch prediction"].joint3d.mean, want_prediction.joint3d, 1e-12);
    EXPECT_NEAR(rows["Sketch prediction"].chamfer.mean, want_prediction.chamfer, 1e-12);
    EXPECT_DOUBLE_EQ(rows["Sketch prediction"].time->mean, 4.0);
    EXPECT_EQ(rows["Sketch + refine"].sessions, 1);
    EXPECT_NEAR(rows["Sketch + refine"].joint3d.mean, want_sketch.joint3d, 1e-12);
    EXPECT_DOUBLE_EQ(rows["Sketch + refine"].time->mean, 15.0);
  }

  // The recorded interpretation reproduces; a tampered record does not.
  const auto again = [&](const json& s, const json& q) { return interpretLocally(*interpreter_, s, q); };
  const ReplayResult replay = replaySession(store, sketched, again);
  ASSERT_EQ(replay.steps.size(), 1u);
  EXPECT_TRUE(replay.allReproduced()) << replay.steps[0].max_joint_error << " m " << replay.steps[0].error;
  EXPECT_LT(replay.steps[0].max_joint_error, 1e-6);
  json tampered = result;
  tampered["joints"]["left_wrist"]["position"][2] = tampered["joints"]["left_wrist"]["position"][2].get<double>() + 0.05;
  const std::int64_t fake = newSession("P99", "sketch", sketch_ref);
  post(sessionPath(fake, "/events"),
       {{"seq", 1}, {"events", json::array({eventJson(100, "interpret", {{"sketch", sketch}, {"result", tampered}})})}});
  const ReplayResult bad = replaySession(store, fake, again);
  ASSERT_EQ(bad.steps.size(), 1u);
  EXPECT_FALSE(bad.allReproduced());
  EXPECT_NEAR(bad.steps[0].max_joint_error, 0.05, 1e-6);
}

TEST_F(StudyApiTest, ABatchSentTwiceIsStoredOnce) {
  const Api& api = api_;
  const std::int64_t id = api.newSession("P02", "sketch", "stork");
  const json batch = {{"seq", 1},
                      {"events", {eventJson(0, "task_start"), eventJson(700, "stroke", {{"stroke", smallSketch()["strokes"][0]}}),
                                  eventJson(900, "view")}}};
  EXPECT_EQ(api.post(sessionPath(id, "/events"), batch), json({{"acked", 1}, {"duplicate", false}}));
  EXPECT_EQ(api.post(sessionPath(id, "/events"), batch), json({{"acked", 1}, {"duplicate", true}}));
  EXPECT_EQ(api.get(sessionPath(id))["events"], 3);
  // Four tabs resending batch 2 at once: all acknowledged, stored once.
  json second = batch;
  second["seq"] = 2;
  std::vector<std::thread> threads;
  std::atomic<int> acked{0};
  for (int i = 0; i < 4; ++i) {
    threads.emplace_back([&] {
      const auto r = api.client()->Post(sessionPath(id, "/events"), second.dump(), "application/json");
      if (r && r->status == 200 && json::parse(r->body)["acked"] == 2) ++acked;
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(acked.load(), 4);
  const json s = api.get(sessionPath(id));
  EXPECT_EQ(s["events"], 6);
  EXPECT_EQ(s["batches"], 2);
  EXPECT_EQ(s["last_seq"], 2);
}

TEST_F(StudyApiTest, RefusalsAnswer4xxSayingWhatIsWrong) {
  const Api& api = api_;
  const auto events = [](std::int64_t seq, json list) { return json{{"seq", seq}, {"events", std::move(list)}}; };
  const json one = json::array({eventJson(10, "view")});
  // Sessions that do not exist: 404.
  expectError(api.post("/api/study/sessions/999999/events", events(1, one), 404), "999999");
  expectError(api.post("/api/study/sessions/abc/events", events(1, one), 404), "abc");
  expectError(api.post("/api/study/sessions/999999/finish", {{"pose", poseJson(body::Pose())}}, 404), "999999");
  expectError(api.get("/api/study/sessions/999999", 404), "999999");
  expectError(api.get("/api/study/sessions/-1", 404), "-1");
  // Bad sessions: 400.
  expectError(api.post("/api/study/sessions", {{"participant", "P03"}, {"mode", "doodle"}, {"reference", "stork"}}, 400),
              "manual");
  expectError(api.post("/api/study/sessions", {{"participant", "P03"}, {"mode", "sketch"}, {"reference", "walk"}}, 400),
              "archer");
  expectError(api.post("/api/study/sessions", {{"mode", "sketch"}, {"reference", "stork"}}, 400), "participant");
  expectError(api.post("/api/study/sessions", {{"participant", ""}, {"mode", "sketch"}, {"reference", "stork"}}, 400),
              "empty");
  expectError(api.get("/api/study/plan", 400), "participant=");
  // Bad batches: 400.
  const std::int64_t id = api.newSession("P03", "manual", "victory");
  const std::string path = sessionPath(id, "/events");
  expectError(api.post(path, events(0, one), 400), "seq");
  expectError(api.post(path, {{"seq", "first"}, {"events", one}}, 400), "seq");
  expectError(api.post(path, events(2, one), 400), "send batch 1");
  expectError(api.post(path, events(1, json::array({eventJson(10, "dance")})), 400), "\"dance\"");
  expectError(api.post(path, events(1, json::array({eventJson(10, "fk", {{"joint", "tail"}})})), 400), "joint");
  expectError(api.post(path, events(1, json::array({{{"t", "now"}, {"type", "view"}}})), 400), "events[0].t");
  EXPECT_EQ(api.get(sessionPath(id))["events"], 0) << "a refused batch stores nothing";
  // Not JSON, not sent as JSON.
  const auto garbled = api.client()->Post(path, "{\"seq\": 1, \"events\": [", "application/json");
  ASSERT_TRUE(garbled);
  EXPECT_EQ(garbled->status, 400);
  const auto form = api.client()->Post(path, "seq=1", "application/x-www-form-urlencoded");
  ASSERT_TRUE(form);
  EXPECT_EQ(form->status, 415);
  // The same seq with other events: 409.
  api.post(path, events(1, one));
  expectError(api.post(path, events(1, json::array({eventJson(11, "view")})), 409), "other events");
  // Finishing: a usable pose, once.
  expectError(api.post(sessionPath(id, "/finish"), json::object(), 400), "pose");
  expectError(api.post(sessionPath(id, "/finish"), {{"pose", {{"global_orient", {0, 0}}}}}, 400), "pose");
  api.post(sessionPath(id, "/finish"), {{"pose", poseJson(body::Pose())}});
  expectError(api.post(sessionPath(id, "/finish"), {{"pose", poseJson(body::Pose())}}, 409), "finished");
  expectError(api.post(path, events(2, one), 409), "finished");
  EXPECT_EQ(api.post(path, events(1, one))["duplicate"], true) << "a late resend is still acknowledged";
  // The server carries on.
  EXPECT_EQ(api.get("/api/health")["status"], "ok");
}

TEST(StudyApiOff, WithoutAStudyDatabaseEveryStudyRouteSaysHowToTurnItOn) {
  auto interpreter = std::make_shared<interpret::Interpreter>(kModel, 1);
  server::ServerOptions o;
  o.port = 0;
  o.model_path = kModel;
  server::Server server(o, interpreter);
  server.start();
  httplib::Client c("127.0.0.1", server.port());
  const std::string body = json{{"participant", "P01"}, {"mode", "sketch"}, {"reference", "stork"}}.dump();
  const std::vector<std::function<httplib::Result()>> requests = {
      [&] { return c.Get("/api/study"); },
      [&] { return c.Get("/api/study/plan?participant=P01"); },
      [&] { return c.Get("/api/study/sessions/1"); },
      [&] { return c.Post("/api/study/sessions", body, "application/json"); },
      [&] { return c.Post("/api/study/sessions/1/events", "{}", "application/json"); },
      [&] { return c.Post("/api/study/sessions/1/finish", "{}", "application/json"); }};
  for (const auto& request : requests) {
    const httplib::Result r = request();
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 404);
    const json j = json::parse(r->body, nullptr, false);
    ASSERT_TRUE(j.contains("error")) << r->body;
    EXPECT_NE(j["error"].get<std::string>().find("--study-db"), std::string::npos) << r->body;
  }
  EXPECT_EQ(c.Get("/api/health")->status, 200);
  server.stop();
}

}  // namespace
}  // namespace mannequin::study
