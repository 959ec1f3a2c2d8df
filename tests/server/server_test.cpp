// The HTTP server as a browser meets it: the real server in-process on an
// ephemeral port with the shipped model, spoken to over HTTP.
#include "mannequin/server/server.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "mannequin/core/error.h"
#include "mannequin/export/pose_json.h"
#include "mannequin/interpret/evaluation.h"
#include "mannequin/interpret/interpreter.h"
#include "mannequin/sketch/raster.h"
#include "mannequin/sketch/sketch_json.h"
#include "mannequin/synth/sample.h"
#include "../support/canvas_json.h"
#include "http_test_util.h"

// After Eigen: httplib.h includes <resolv.h>, whose `_res` macro breaks
// Eigen's headers parsed after it.
#include <httplib.h>

namespace mannequin::server {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::gridSketch;

const std::string kModel = std::string(MANNEQUIN_SOURCE_DIR) + "/models/interpreter.pt";
using testing::kAppScript;
using testing::kSecret;

using mannequin::test_support::canvasJson;

// A synthetic figure in the held-out drawing style, with its true 2D joints.
synth::SyntheticSample figure(std::uint64_t index) {
  synth::SampleGenerator generator(interpret::heldOutStyle());
  return generator.generate(index);
}

// The answer without the parts that differ from run to run.
json withoutTiming(json pose) {
  pose.erase("timing_ms");
  return pose;
}

std::unique_ptr<httplib::Client> clientFor(const Server& server) {
  auto client = std::make_unique<httplib::Client>("127.0.0.1", server.port());
  client->set_read_timeout(60, 0);
  client->set_connection_timeout(5, 0);
  return client;
}

// The status and the whole response (headers and body) of a request sent
// byte for byte as given, on its own connection.
std::pair<int, std::string> rawRequest(int port, const std::string& request) {
  const testing::RawResponse r = testing::rawRequest(port, request);
  return {r.status, r.headers + "\r\n\r\n" + r.body};
}

std::pair<int, std::string> rawGet(int port, const std::string& target) {
  return rawRequest(port, "GET " + target + " HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n\r\n");
}

// A 4xx answer that says what is wrong: JSON {"error": "<message>"}.
void expectJsonError(const httplib::Result& result, int status, const std::string& says) {
  ASSERT_TRUE(result) << "no answer: " << httplib::to_string(result.error());
  EXPECT_EQ(result->status, status) << result->body;
  EXPECT_NE(result->get_header_value("Content-Type").find("application/json"), std::string::npos);
  const json body = json::parse(result->body, nullptr, false);
  ASSERT_TRUE(body.is_object() && body.contains("error") && body["error"].is_string()) << result->body;
  EXPECT_NE(body["error"].get<std::string>().find(says), std::string::npos)
      << "error \"" << body["error"].get<std::string>() << "\" should mention \"" << says << "\"";
}

class ServerTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("mannequin_server_test_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    testing::writeTestFrontEnd(root_);
    std::ofstream(root_ / "web" / "assets" / "kinematics.wasm") << std::string("\0asm\1\0\0\0", 8);
    interpreter_ = std::make_shared<interpret::Interpreter>(kModel, 1);
    server_ = std::make_unique<Server>(options(), interpreter_);
    server_->start();
  }
  static void TearDownTestSuite() {
    server_.reset();
    interpreter_.reset();
    fs::remove_all(root_);
  }

  static ServerOptions options() {
    ServerOptions o;
    o.port = 0;
    o.model_path = kModel;
    o.web_dir = (root_ / "web").string();
    return o;
  }

  // The server still answers a real request.
  static void expectStillServing() {
    const auto health = clientFor(*server_)->Get("/api/health");
    ASSERT_TRUE(health);
    EXPECT_EQ(health->status, 200);
  }

  static fs::path root_;
  static std::shared_ptr<interpret::Interpreter> interpreter_;
  static std::unique_ptr<Server> server_;
};
fs::path ServerTest::root_;
std::shared_ptr<interpret::Interpreter> ServerTest::interpreter_;
std::unique_ptr<Server> ServerTest::server_;

TEST_F(ServerTest, HealthNamesTheModelAndTheLimits) {
  const auto r = clientFor(*server_)->Get("/api/health");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(r->get_header_value("Content-Type"), "application/json");
  const json health = json::parse(r->body);
  EXPECT_EQ(health["status"], "ok");
  EXPECT_EQ(health["model"], interpreter_->metadata()["name"]);
  EXPECT_FALSE(health["model"].get<std::string>().empty());
  // A model that kept another's network says whose (the shipped one keeps v9's).
  if (interpreter_->metadata().contains("init_from")) {
    EXPECT_EQ(health["model_info"]["network_from"]["name"], interpreter_->metadata()["init_from"]["name"]);
  }
  EXPECT_TRUE(health["version"].is_string() && !health["version"].get<std::string>().empty());
  EXPECT_EQ(health["limits"]["max_body_bytes"], 8u << 20);
  EXPECT_EQ(health["limits"]["max_strokes"], 2000);
  EXPECT_EQ(health["limits"]["max_points"], 100000);
}

TEST_F(ServerTest, InterpretAnswersAPoseThatLinesUpWithTheDrawing) {
  const auto client = clientFor(*server_);
  double error_px = 0;
  int joints_compared = 0, strokes = 0, strokes_read_right = 0;
  for (std::uint64_t index = 0; index < 4; ++index) {
    const synth::SyntheticSample sample = figure(index);
    const sketch::Sketch& drawn = sample.drawn.rendered.sketch;
    const auto r = client->Post("/api/interpret", canvasJson(drawn).dump(), "application/json");
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 200) << r->body;
    EXPECT_EQ(r->get_header_value("Content-Type"), "application/json");
    const json pose = json::parse(r->body);
    EXPECT_EQ(pose["format"], "mannequin-pose/1");
    EXPECT_EQ(pose["frame"], "camera");
    ASSERT_EQ(pose["joints"].size(), 24u);
    for (int j = 0; j < body::kJointCount; ++j) {
      const json& joint = pose["joints"][std::string(body::jointName(j))];
      ASSERT_EQ(joint["position"].size(), 3u);
      ASSERT_EQ(joint["image"].size(), 2u);
      for (const json& v : joint["position"]) EXPECT_TRUE(std::isfinite(v.get<double>()));
      const Eigen::Vector2d image(joint["image"][0].get<double>(), joint["image"][1].get<double>());
      error_px += (image - sample.drawn.rendered.joints_image[j]).norm();
      ++joints_compared;
    }
    // One reading per stroke, in the input's order.
    ASSERT_EQ(pose["parts"].size(), drawn.strokes.size());
    for (std::size_t s = 0; s < drawn.strokes.size(); ++s) {
      const std::string part = pose["parts"][s];
      EXPECT_TRUE(part == "unknown" || body::bodyPartFromName(part)) << part;
      if (drawn.strokes[s].part) {
        ++strokes;
        strokes_read_right += part == body::bodyPartName(*drawn.strokes[s].part);
      }
    }
    EXPECT_TRUE(pose["alternatives"].is_array());
  }
  // The shipped model's mean 2D joint error on this style is about 21 px of
  // a 512 px canvas (docs/model-card.md; 14 px on these four); far above
  // that means the answer is not in the input's coordinates or not this
  // sketch's reading.
  EXPECT_LT(error_px / joints_compared, 40.0);
  // About 46% of these strokes are read as their true part (17 parts: 6% by
  // chance); parts out of the input's stroke order would fall near chance.
  EXPECT_GT(double(strokes_read_right) / strokes, 0.3) << strokes_read_right << " of " << strokes;
}

TEST_F(ServerTest, InterpretAnswersWhatTheLibraryAnswers) {
  const sketch::Sketch drawn = figure(7).drawn.rendered.sketch;
  const auto r = clientFor(*server_)->Post("/api/interpret", canvasJson(drawn).dump(), "application/json");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  const json library = interpret::resultToJson(interpreter_->interpret(sketch::sketchFromJson(canvasJson(drawn))));
  EXPECT_EQ(withoutTiming(json::parse(r->body)), withoutTiming(library));
}

// A scan of a drawn figure, as a user opens it in the page: the file sent
// as it is to /api/trace, its strokes on to /api/interpret.
TEST_F(ServerTest, TraceReadsAScanIntoStrokesThatInterpretLikeTheDrawing) {
  const auto client = clientFor(*server_);
  double error_px = 0;
  int joints_compared = 0;
  for (std::uint64_t index = 0; index < 3; ++index) {
    const synth::SyntheticSample sample = figure(index);
    sketch::RasterOptions scan;
    scan.size = 768;
    scan.line_width = 3.0;
    scan.antialias = sketch::Antialias::kExact;
    sketch::SimilarityTransform to_scan;
    const fs::path png = root_ / ("scan" + std::to_string(index) + ".png");
    sketch::writeRasterPng(png, sketch::rasterizeSketch(sample.drawn.rendered.sketch, scan, &to_scan));
    std::ifstream file(png, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());

    const auto traced = client->Post("/api/trace", bytes, "image/png");
    ASSERT_TRUE(traced);
    ASSERT_EQ(traced->status, 200) << traced->body;
    const json strokes = json::parse(traced->body);
    EXPECT_EQ(strokes["width"], 768);  // the scan's own pixels
    EXPECT_EQ(strokes["height"], 768);
    ASSERT_FALSE(strokes["strokes"].empty());

    const auto r = client->Post("/api/interpret", traced->body, "application/json");
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 200) << r->body;
    const json pose = json::parse(r->body);
    for (int j = 0; j < body::kJointCount; ++j) {
      const json& image = pose["joints"][std::string(body::jointName(j))]["image"];
      const Eigen::Vector2d truth = to_scan.apply(sample.drawn.rendered.joints_image[j]);
      error_px += (Eigen::Vector2d(image[0].get<double>(), image[1].get<double>()) - truth).norm();
      ++joints_compared;
    }
  }
  // Scans read about as well as the drawn strokes (model card: 14.2 against
  // 14.0 px on 512 px sketches; the scan is 1.5 times larger).
  EXPECT_LT(error_px / joints_compared, 60.0);
  // A sketch JSON or SVG file comes back as its own strokes.
  const sketch::Sketch drawn = figure(4).drawn.rendered.sketch;
  const auto same = client->Post("/api/trace", canvasJson(drawn).dump(), "application/json");
  ASSERT_TRUE(same);
  ASSERT_EQ(same->status, 200) << same->body;
  EXPECT_EQ(json::parse(same->body)["strokes"].size(), drawn.strokes.size());
}

TEST_F(ServerTest, InterpretOptionsFromTheQuery) {
  const std::string body = canvasJson(figure(3).drawn.rendered.sketch).dump();
  const auto client = clientFor(*server_);
  const auto none = client->Post("/api/interpret?alternatives=0", body, "application/json");
  ASSERT_TRUE(none);
  ASSERT_EQ(none->status, 200) << none->body;
  EXPECT_TRUE(json::parse(none->body)["alternatives"].empty());
  const auto unfitted = client->Post("/api/interpret?fit=false", body, "application/json");
  ASSERT_TRUE(unfitted);
  ASSERT_EQ(unfitted->status, 200) << unfitted->body;
  interpret::InterpretOptions no_fit;
  no_fit.fit = false;
  const json library = interpret::resultToJson(interpreter_->interpret(sketch::readSketchJson(body), no_fit));
  EXPECT_EQ(json::parse(unfitted->body)["body_pose"], library["body_pose"]);
  expectJsonError(client->Post("/api/interpret?alternatives=many", body, "application/json"), 400, "alternatives");
  expectJsonError(client->Post("/api/interpret?fit=perhaps", body, "application/json"), 400, "fit");
}

TEST_F(ServerTest, ExportsTheInterpretedPose) {
  const auto client = clientFor(*server_);
  const auto interpreted =
      client->Post("/api/interpret", canvasJson(figure(1).drawn.rendered.sketch).dump(), "application/json");
  ASSERT_TRUE(interpreted);
  ASSERT_EQ(interpreted->status, 200);
  const std::string pose = interpreted->body;

  const auto glb = client->Post("/api/export?format=glb", pose, "application/json");
  ASSERT_TRUE(glb);
  ASSERT_EQ(glb->status, 200) << glb->body;
  EXPECT_EQ(glb->get_header_value("Content-Type"), "model/gltf-binary");
  EXPECT_EQ(glb->get_header_value("Content-Disposition"), "attachment; filename=\"mannequin.glb\"");
  ASSERT_GT(glb->body.size(), 1000u);
  EXPECT_EQ(glb->body.substr(0, 4), "glTF");
  std::uint32_t version = 0, length = 0;
  std::memcpy(&version, glb->body.data() + 4, 4);
  std::memcpy(&length, glb->body.data() + 8, 4);
  EXPECT_EQ(version, 2u);
  EXPECT_EQ(length, glb->body.size());  // the file arrived whole

  const auto bvh = client->Post("/api/export?format=bvh", pose, "application/json");
  ASSERT_TRUE(bvh);
  ASSERT_EQ(bvh->status, 200) << bvh->body;
  EXPECT_EQ(bvh->get_header_value("Content-Disposition"), "attachment; filename=\"mannequin.bvh\"");
  EXPECT_EQ(bvh->body.rfind("HIERARCHY\nROOT pelvis", 0), 0u) << bvh->body.substr(0, 40);
  EXPECT_NE(bvh->body.find("Frames: 1"), std::string::npos);

  const auto again = client->Post("/api/export?format=json", pose, "application/json");
  ASSERT_TRUE(again);
  ASSERT_EQ(again->status, 200) << again->body;
  EXPECT_EQ(again->get_header_value("Content-Disposition"), "attachment; filename=\"mannequin.json\"");
  const exporter::PoseDocument in = exporter::poseFromJson(json::parse(pose));
  const exporter::PoseDocument out = exporter::poseFromJson(json::parse(again->body));
  EXPECT_EQ(out.frame, "camera");
  for (int j = 0; j < body::kJointCount; ++j) {
    EXPECT_LT(in.pose.rotation[j].angularDistance(out.pose.rotation[j]), 1e-9) << body::jointName(j);
    ASSERT_TRUE(out.image[j].has_value());
    EXPECT_LT((*in.image[j] - *out.image[j]).norm(), 1e-9);
  }
  EXPECT_LT((in.pose.translation - out.pose.translation).norm(), 1e-12);
  EXPECT_EQ(json::parse(again->body)["parts"], json::parse(pose)["parts"]);
}

TEST_F(ServerTest, BadInputAnswers4xxWithAMessageAndTheServerCarriesOn) {
  struct Case {
    std::string name, method, path, content_type, body;
    int status;
    std::string says;  // part of the message
  };
  const std::string good_pose = exporter::poseToJson(exporter::PoseDocument{}).dump();
  json short_pose = json::parse(good_pose);
  short_pose["body_pose"] = {0.0, 0.0};
  const std::vector<Case> cases = {
      {"truncated JSON", "POST", "/api/interpret", "application/json", R"({"width": 100, "height":)", 400,
       "not valid JSON"},
      {"empty body", "POST", "/api/interpret", "application/json", "", 400, "empty"},
      {"not an object", "POST", "/api/interpret", "application/json", "[1, 2, 3]", 400, "object"},
      {"NaN literal", "POST", "/api/interpret", "application/json",
       R"({"width": NaN, "height": 100, "strokes": []})", 400, "not valid JSON"},
      {"number too large for a double", "POST", "/api/interpret", "application/json",
       R"({"width": 100, "height": 100, "strokes": [{"points": [[1e999, 5], [6, 7]]}]})", 400, "1e999"},
      {"coordinate out of range", "POST", "/api/interpret", "application/json",
       R"({"width": 100, "height": 100, "strokes": [{"points": [[1e300, 5], [6, 7]]}]})", 400, "within +-1e9"},
      {"pressure of the wrong length", "POST", "/api/interpret", "application/json",
       R"({"width": 100, "height": 100, "strokes": [{"points": [[1, 5], [6, 7]], "pressure": [0.5]}]})", 400,
       "pressure"},
      {"pressure out of range", "POST", "/api/interpret", "application/json",
       R"({"width": 100, "height": 100, "strokes": [{"points": [[1, 5], [6, 7]], "pressure": [0.5, 7]}]})", 400,
       "[0, 1]"},
      {"canvas of no size", "POST", "/api/interpret", "application/json",
       R"({"width": 0, "height": 100, "strokes": [{"points": [[1, 5]]}]})", 400, "positive"},
      {"width of the wrong type", "POST", "/api/interpret", "application/json",
       R"({"width": "wide", "height": 100, "strokes": [{"points": [[1, 2]]}]})", 400, "width"},
      {"point of the wrong type", "POST", "/api/interpret", "application/json",
       R"({"width": 100, "height": 100, "strokes": [{"points": [[1, "two"]]}]})", 400, "strokes[0].points[0][1]"},
      {"no strokes", "POST", "/api/interpret", "application/json", R"({"width": 100, "height": 100, "strokes": []})",
       400, "no strokes"},
      {"missing strokes", "POST", "/api/interpret", "application/json", R"({"width": 100, "height": 100})", 400,
       "strokes"},
      {"stroke without points", "POST", "/api/interpret", "application/json",
       R"({"width": 100, "height": 100, "strokes": [{"points": []}]})", 400, "empty"},
      {"absurd nesting", "POST", "/api/interpret", "application/json", std::string(100000, '['), 400, "nested"},
      {"text body", "POST", "/api/interpret", "text/plain", R"({"width": 1})", 415, "Content-Type: application/json"},
      {"form body", "POST", "/api/interpret", "application/x-www-form-urlencoded", "width=1", 415,
       "application/json"},
      {"too many strokes", "POST", "/api/interpret", "application/json", gridSketch(2001, 1).dump(), 413, "2000"},
      {"too many points", "POST", "/api/interpret", "application/json", gridSketch(2, 50001).dump(), 413, "100000"},
      {"unknown export format", "POST", "/api/export?format=obj", "application/json", good_pose, 400, "glb, bvh"},
      {"export without format", "POST", "/api/export", "application/json", good_pose, 400, "format="},
      {"export of a broken pose", "POST", "/api/export?format=glb", "application/json", short_pose.dump(), 400,
       "body_pose"},
      {"export of a sketch", "POST", "/api/export?format=bvh", "application/json", gridSketch(1, 2).dump(), 400,
       "global_orient"},
      {"trace of an empty body", "POST", "/api/trace", "image/png", "", 400, "empty"},
      {"trace of a file that is no drawing", "POST", "/api/trace", "application/octet-stream", "GIF89a....", 400,
       "PNG"},
      {"trace of a damaged PNG", "POST", "/api/trace", "image/png",
       std::string("\x89PNG\r\n\x1a\n", 8) + std::string(64, 'x'), 400, "PNG"},
      {"trace of a damaged JPEG", "POST", "/api/trace", "image/jpeg", std::string("\xff\xd8\xff\xe0", 4) + "junk", 400,
       "JPEG"},
      {"trace of too many strokes", "POST", "/api/trace", "application/json", gridSketch(2001, 1).dump(), 413,
       "2000 strokes"},
      {"GET on a POST route", "GET", "/api/interpret", "", "", 405, "use POST"},
      {"DELETE on health", "DELETE", "/api/health", "", "", 405, "GET"},
      {"PUT on export", "PUT", "/api/export", "application/json", good_pose, 405, "POST"},
      {"unknown API route", "GET", "/api/poses", "", "", 404, "/api/interpret"},
      {"unknown API route by POST", "POST", "/api/infer", "application/json", "{}", 404, "no API route"},
      {"missing file", "GET", "/no-such-page.html", "", "", 404, "not found"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const auto client = clientFor(*server_);
    httplib::Result r = c.method == "GET"      ? client->Get(c.path)
                        : c.method == "DELETE" ? client->Delete(c.path)
                        : c.method == "PUT"    ? client->Put(c.path, c.body, c.content_type)
                                               : client->Post(c.path, c.body, c.content_type);
    expectJsonError(r, c.status, c.says);
    if (c.status == 405) {
      EXPECT_FALSE(r->get_header_value("Allow").empty());
    }
    expectStillServing();
  }
  // A multipart upload is not a sketch either.
  httplib::MultipartFormDataItems items = {{"sketch", gridSketch(1, 2).dump(), "sketch.json", "application/json"}};
  expectJsonError(clientFor(*server_)->Post("/api/interpret", items), 415, "application/json");
  // And after all that, a real sketch is still interpreted.
  const auto r = clientFor(*server_)->Post("/api/interpret", canvasJson(figure(2).drawn.rendered.sketch).dump(),
                                           "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
}

TEST_F(ServerTest, AnswersAreNotCompressed) {
  // httplib would brotli-compress them at quality 11 for a browser: about
  // 100 ms per interpretation answer and seconds for a large script.
  const std::string body = canvasJson(figure(6).drawn.rendered.sketch).dump();
  for (const std::string& request :
       {"POST /api/interpret HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\nAccept-Encoding: gzip, deflate, br\r\n"
        "Content-Type: application/json\r\nContent-Length: " +
            std::to_string(body.size()) + "\r\n\r\n" + body,
        std::string("GET /assets/app.js HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n"
                    "Accept-Encoding: gzip, deflate, br\r\n\r\n")}) {
    const auto [status, response] = rawRequest(server_->port(), request);
    EXPECT_EQ(status, 200) << response.substr(0, 200);
    const std::string headers = response.substr(0, response.find("\r\n\r\n"));
    EXPECT_EQ(headers.find("Content-Encoding"), std::string::npos) << headers;
  }
}

TEST_F(ServerTest, OptionsAndAllowSayWhichMethodsARouteTakes) {
  const auto client = clientFor(*server_);
  const auto options = client->Options("/api/interpret");
  ASSERT_TRUE(options);
  EXPECT_EQ(options->status, 204);
  EXPECT_EQ(options->get_header_value("Allow"), "POST, OPTIONS");
  const auto get = client->Get("/api/export");
  ASSERT_TRUE(get);
  EXPECT_EQ(get->status, 405);
  EXPECT_EQ(get->get_header_value("Allow"), "POST, OPTIONS");
  const auto head = client->Head("/api/health");
  ASSERT_TRUE(head);
  EXPECT_EQ(head->status, 200);
}

TEST_F(ServerTest, LimitsHoldForEveryWayOfSendingABody) {
  ServerOptions o = options();
  o.limits.max_body_bytes = 4000;
  o.limits.max_strokes = 3;
  o.limits.max_points = 40;
  Server small(o, interpreter_);
  small.start();
  const auto client = clientFor(small);
  const auto within = client->Post("/api/interpret", gridSketch(3, 13).dump(), "application/json");
  ASSERT_TRUE(within);
  EXPECT_EQ(within->status, 200) << within->body;  // 3 strokes, 39 points: just within
  expectJsonError(client->Post("/api/interpret", gridSketch(4, 2).dump(), "application/json"), 413, "at most 3");
  expectJsonError(client->Post("/api/interpret", gridSketch(2, 21).dump(), "application/json"), 413, "at most 40");
  // Over the byte limit, with a Content-Length...
  const std::string padded = gridSketch(1, 2).dump() + std::string(5000, ' ');
  expectJsonError(clientFor(small)->Post("/api/interpret", padded, "application/json"), 413, "4000 bytes");
  // ...and chunked, where no length is announced.
  const auto chunked = clientFor(small)->Post(
      "/api/interpret",
      [&](std::size_t offset, httplib::DataSink& sink) {
        if (offset >= padded.size()) {
          sink.done();
          return true;
        }
        const std::size_t n = std::min<std::size_t>(1000, padded.size() - offset);
        sink.write(padded.data() + offset, n);
        return true;
      },
      "application/json");
  expectJsonError(chunked, 413, "4000 bytes");
  const auto after = clientFor(small)->Post("/api/interpret", gridSketch(2, 5).dump(), "application/json");
  ASSERT_TRUE(after);
  EXPECT_EQ(after->status, 200);
}

TEST_F(ServerTest, ServesTheFrontEndAndNothingOutsideIt) {
  const int port = server_->port();
  const auto [index_status, index] = rawGet(port, "/");
  EXPECT_EQ(index_status, 200);
  EXPECT_NE(index.find("<title>mannequin</title>"), std::string::npos);
  const auto app = clientFor(*server_)->Get("/assets/app.js");
  ASSERT_TRUE(app);
  EXPECT_EQ(app->status, 200);
  EXPECT_EQ(app->body, kAppScript);
  EXPECT_EQ(app->get_header_value("Content-Type"), "text/javascript");
  const auto icon = clientFor(*server_)->Get("/favicon.ico");
  ASSERT_TRUE(icon);
  EXPECT_EQ(icon->status, 204);  // no icon, and no 404 in the browser's console
  const auto wasm = clientFor(*server_)->Get("/assets/kinematics.wasm");
  ASSERT_TRUE(wasm);
  EXPECT_EQ(wasm->get_header_value("Content-Type"), "application/wasm");  // streaming compilation needs it

  const std::string secret_path = (root_ / "secret.txt").string();
  for (const std::string& target : std::vector<std::string>{
           "/../secret.txt", "/assets/../../secret.txt", "/%2e%2e/secret.txt", "/%2E%2E/secret.txt",
        "/..%2fsecret.txt", "/%2e%2e%2fsecret.txt", "/assets/%2e%2e/%2e%2e/secret.txt", "/..%5csecret.txt",
        "/assets/..\\..\\secret.txt", "//" + secret_path, secret_path,
        "/%2F" + secret_path.substr(1), "/.%2e/secret.txt", "/assets/....//..//secret.txt"}) {
    SCOPED_TRACE(target);
    const auto [status, response] = rawGet(port, target);
    EXPECT_NE(status, 200);
    EXPECT_GE(status, 400);
    EXPECT_EQ(response.find(kSecret), std::string::npos);
  }
  expectStillServing();
}

TEST_F(ServerTest, WithoutAFrontEndTheApiWorksAndSaysHowToBuildIt) {
  for (const fs::path& dir : {root_ / "empty", root_ / "missing"}) {
    SCOPED_TRACE(dir.string());
    if (dir.filename() == "empty") fs::create_directories(dir);
    ServerOptions o = options();
    o.web_dir = dir.string();
    Server bare(o, interpreter_);
    bare.start();
    const auto page = clientFor(bare)->Get("/");
    ASSERT_TRUE(page);
    EXPECT_EQ(page->status, 200);
    EXPECT_NE(page->get_header_value("Content-Type").find("text/html"), std::string::npos);
    EXPECT_NE(page->body.find("not built"), std::string::npos);
    EXPECT_NE(page->body.find("make build"), std::string::npos);
    const auto health = clientFor(bare)->Get("/api/health");
    ASSERT_TRUE(health);
    EXPECT_EQ(health->status, 200);
  }
}

// Every answer must be the one a lone request gets: the interpreter is shared.
void expectConcurrentRequestsAgree(Server& server) {
  const std::string body = canvasJson(figure(5).drawn.rendered.sketch).dump();
  const auto alone = clientFor(server)->Post("/api/interpret", body, "application/json");
  ASSERT_TRUE(alone);
  ASSERT_EQ(alone->status, 200);
  const json expected = withoutTiming(json::parse(alone->body));
  constexpr int kRequests = 6;
  std::vector<int> statuses(kRequests, -1);
  std::vector<json> answers(kRequests);
  std::vector<std::thread> threads;
  for (int i = 0; i < kRequests; ++i) {
    threads.emplace_back([&, i] {
      const auto r = clientFor(server)->Post("/api/interpret", body, "application/json");
      if (!r) return;
      statuses[i] = r->status;
      answers[i] = json::parse(r->body, nullptr, false);
    });
  }
  for (std::thread& t : threads) t.join();
  for (int i = 0; i < kRequests; ++i) {
    EXPECT_EQ(statuses[i], 200) << "request " << i;
    EXPECT_EQ(withoutTiming(answers[i]), expected) << "request " << i;
  }
}

TEST_F(ServerTest, ConcurrentRequestsAllSucceed) { expectConcurrentRequestsAgree(*server_); }

TEST_F(ServerTest, ConcurrentRequestsWaitForASingleInterpretationSlot) {
  ServerOptions o = options();
  o.max_concurrent_interpretations = 1;
  Server one_at_a_time(o, interpreter_);
  one_at_a_time.start();
  expectConcurrentRequestsAgree(one_at_a_time);
}

TEST_F(ServerTest, ConcurrentInterpretationsShareOneInterpreter) {
  ServerOptions o = options();
  o.max_concurrent_interpretations = 3;  // the interpreter runs them at once
  Server parallel(o, interpreter_);
  parallel.start();
  expectConcurrentRequestsAgree(parallel);
}

// Traces of scans take the interpretation slots too; mixed with
// interpretations on one slot, none waits forever and each gets its own answer.
TEST_F(ServerTest, TracesAndInterpretationsTakeTurnsInOneSlot) {
  ServerOptions o = options();
  o.max_concurrent_interpretations = 1;
  Server one_at_a_time(o, interpreter_);
  one_at_a_time.start();
  sketch::RasterOptions scan;
  scan.size = 512;
  scan.line_width = 3.0;
  const fs::path png = root_ / "turns.png";
  sketch::writeRasterPng(png, sketch::rasterizeSketch(figure(6).drawn.rendered.sketch, scan, nullptr));
  std::ifstream file(png, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  const auto alone = clientFor(one_at_a_time)->Post("/api/trace", bytes, "image/png");
  ASSERT_TRUE(alone);
  ASSERT_EQ(alone->status, 200) << alone->body;
  const std::string body = canvasJson(figure(5).drawn.rendered.sketch).dump();
  constexpr int kRequests = 6;
  std::vector<int> statuses(kRequests, -1);
  std::vector<std::string> answers(kRequests);
  std::vector<std::thread> threads;
  for (int i = 0; i < kRequests; ++i) {
    threads.emplace_back([&, i] {
      const bool trace = i % 2 == 0;
      const auto r = trace ? clientFor(one_at_a_time)->Post("/api/trace", bytes, "image/png")
                           : clientFor(one_at_a_time)->Post("/api/interpret", body, "application/json");
      if (!r) return;
      statuses[i] = r->status;
      answers[i] = r->body;
    });
  }
  for (std::thread& t : threads) t.join();
  for (int i = 0; i < kRequests; ++i) {
    EXPECT_EQ(statuses[i], 200) << "request " << i;
    if (i % 2 == 0) {
      EXPECT_EQ(answers[i], alone->body) << "trace " << i;
    }
  }
}

TEST_F(ServerTest, StopLetsTheRequestInProgressFinish) {
  Server server(options(), interpreter_);
  server.start();
  const std::string body = canvasJson(figure(4).drawn.rendered.sketch).dump();
  std::mutex mutex;
  std::condition_variable changed;
  bool half_sent = false, stopping = false;
  httplib::Result result{nullptr, httplib::Error::Unknown};
  std::thread upload([&] {
    result = clientFor(server)->Post(
        "/api/interpret",
        [&](std::size_t offset, httplib::DataSink& sink) {
          if (offset >= body.size()) {
            sink.done();
            return true;
          }
          if (offset >= body.size() / 2) {
            // The request is on the server's hands: now let the test stop it.
            std::unique_lock<std::mutex> lock(mutex);
            half_sent = true;
            changed.notify_all();
            changed.wait(lock, [&] { return stopping; });
            lock.unlock();
            std::this_thread::sleep_for(std::chrono::milliseconds(200));
          }
          const std::size_t n = std::min<std::size_t>(body.size() / 2 + 1, body.size() - offset);
          sink.write(body.data() + offset, n);
          return true;
        },
        "application/json");
  });
  {
    std::unique_lock<std::mutex> lock(mutex);
    changed.wait(lock, [&] { return half_sent; });
  }
  // Time for a worker to take the connection and start reading the body (a
  // connection not yet taken by a worker is closed by stop()).
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  {
    std::lock_guard<std::mutex> lock(mutex);
    stopping = true;
    changed.notify_all();
  }
  server.stop();
  upload.join();
  ASSERT_TRUE(result) << httplib::to_string(result.error());
  EXPECT_EQ(result->status, 200) << result->body;
  EXPECT_EQ(json::parse(result->body)["joints"].size(), 24u);
  EXPECT_FALSE(server.running());
  EXPECT_FALSE(clientFor(server)->Get("/api/health"));  // no longer listening
}

TEST_F(ServerTest, StopReturnsPromptlyWithAnIdleConnectionOpen) {
  ServerOptions o = options();
  Server server(o, interpreter_);
  server.start();
  httplib::Client idle("127.0.0.1", server.port());
  idle.set_keep_alive(true);
  const auto r = idle.Get("/api/health");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200);
  const auto start = std::chrono::steady_clock::now();
  server.stop();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_LT(seconds, o.keep_alive_timeout_s + 1.0);
  server.stop();  // a second stop is harmless
}

TEST_F(ServerTest, APortInUseIsAClearError) {
  ServerOptions o = options();
  o.port = server_->port();
  Server second(o, interpreter_);
  try {
    second.start();
    FAIL() << "a second server started on port " << o.port;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("already in use"), std::string::npos) << e.what();
  }
  expectStillServing();
}

TEST(ServerOptions, InvalidOptionsSayWhich) {
  std::string why;
  ServerOptions o;
  EXPECT_TRUE(o.isValid(&why)) << why;
  EXPECT_GE(o.worker_threads, 2);
  o.port = 70000;
  EXPECT_FALSE(o.isValid(&why));
  EXPECT_NE(why.find("port"), std::string::npos);
  o = ServerOptions{};
  o.worker_threads = 0;
  EXPECT_FALSE(o.isValid(&why));
  EXPECT_NE(why.find("worker_threads"), std::string::npos);
  o = ServerOptions{};
  o.limits.max_strokes = 0;
  EXPECT_FALSE(o.isValid(&why));
  EXPECT_NE(why.find("max_strokes"), std::string::npos);
}

TEST(ServerModel, AMissingModelIsAClearError) {
  ServerOptions o;
  o.port = 0;
  o.model_path = "/no/such/model.pt";
  try {
    Server server(o);
    FAIL() << "a server started without a model";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not found"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace mannequin::server
