// The request bodies of every API endpoint, as the server hands them to the
// library (server/requests.h for /api/interpret, /api/trace and /api/export,
// study::StudyApi for /api/study/...), with the query parameters they take.
//
// Input: one selector byte, a query line, then the body:
//
//   <selector> <query>\n<body>
//
// selector % 7: 0 POST /api/interpret?<query>   (fit=..&alternatives=..)
//               1 POST /api/export?format=<query>
//               2 POST /api/study/sessions
//               3 POST /api/study/sessions/<new session>/events
//               4 POST /api/study/sessions/<new session>/finish
//               5 GET  /api/study/plan?participant=<query>
//               6 POST /api/trace   (the body: a PNG, JPEG, SVG or sketch JSON file)
//
// Each either succeeds or answers a 4xx with {"error": "..."}: a 5xx or an
// exception of another kind is a finding.
#include "fuzz_target.h"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "mannequin/core/error.h"
#include "mannequin/sketch/raster.h"
#include "mannequin/study/reference_poses.h"
#include "mannequin/study/study_api.h"
#include "requests.h"

using namespace mannequin;
using nlohmann::json;

namespace {

// A study database of the fuzzer's own in a fresh temporary folder (on
// /dev/shm when there is one: every batch is an fsync).
study::StudyApi& studyApi() {
  static std::unique_ptr<study::StudyApi> api = [] {
    const std::filesystem::path base =
        std::filesystem::exists("/dev/shm") ? std::filesystem::path("/dev/shm") : std::filesystem::temp_directory_path();
    std::string dir = (base / "mannequin-fuzz-XXXXXX").string();
    if (mkdtemp(dir.data()) == nullptr) fuzz::broken("cannot make a temporary folder for the study database");
    static const std::string kept = dir;
    std::atexit([] { std::filesystem::remove_all(kept); });
    return std::make_unique<study::StudyApi>(std::make_shared<study::StudyStore>(dir + "/study.db"));
  }();
  return *api;
}

std::string newSession() {
  const study::ApiReply reply = studyApi().createSession(
      json{{"participant", "P01"}, {"mode", "sketch"}, {"reference", study::referencePoses().front().name}});
  fuzz::expect(reply.status == 200, "a valid new study session was refused");
  return std::to_string(reply.body["id"].get<long long>());
}

void expectAnswer(int status, const json& body) {
  fuzz::expect(status == 200 || (status >= 400 && status < 500), "an endpoint answered neither 200 nor 4xx");
  if (status >= 400) {
    fuzz::expect(body.is_object() && body.contains("error") && body["error"].is_string() &&
                     !body["error"].get<std::string>().empty(),
                 "a 4xx without an error message");
  }
}

// "fit=..&alternatives=.." -> the query /api/interpret reads.
server::InterpretQuery interpretQuery(std::string_view query) {
  server::InterpretQuery q;
  while (!query.empty()) {
    const std::string_view pair = query.substr(0, query.find('&'));
    query.remove_prefix(std::min(query.size(), pair.size() + 1));
    const auto eq = pair.find('=');
    const std::string_view key = pair.substr(0, eq);
    const std::string value(eq == std::string_view::npos ? std::string_view() : pair.substr(eq + 1));
    if (key == "fit") q.fit = value;
    if (key == "alternatives") q.alternatives = value;
  }
  return q;
}

// What /api/interpret does with a body before the network: read, check the
// limits, normalise and draw the raster.
void interpretBody(std::string_view query, std::string_view body) {
  static sketch::Rasterizer rasterizer(sketch::RasterOptions{.size = 64});
  const interpret::InterpretOptions options = server::interpretOptions(interpretQuery(query));
  fuzz::expect(options.max_alternatives >= 0 && options.max_alternatives <= 8, "alternatives out of 0..8");
  const sketch::Sketch sketch = server::sketchFromRequestBody(body, server::ServerLimits{});
  fuzz::expect(!sketch.strokes.empty(), "an interpretable sketch without strokes");
  sketch::RasterImage image;
  try {
    rasterizer.rasterize(sketch, image);  // an all-hidden sketch is refused here
  } catch (const InputError&) {
  }
}

void studyBody(int selector, std::string_view body) {
  json parsed;
  try {
    parsed = server::parseJsonBody(body, "a JSON object");
  } catch (const server::HttpError& e) {
    fuzz::expect(e.status() == 400, "an unparsable study body did not answer 400");
    return;
  }
  study::ApiReply reply;
  if (selector == 2) reply = studyApi().createSession(parsed);
  if (selector == 3) reply = studyApi().appendEvents(newSession(), parsed);
  if (selector == 4) reply = studyApi().finish(newSession(), parsed);
  expectAnswer(reply.status, reply.body);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const int selector = data[0] % 7;
  const std::string_view rest = fuzz::asText(data + 1, size - 1);
  const std::size_t newline = rest.find('\n');
  const std::string_view query = rest.substr(0, newline);
  const std::string_view body = newline == std::string_view::npos ? std::string_view() : rest.substr(newline + 1);
  try {
    switch (selector) {
      case 0:
        interpretBody(query, body);
        break;
      case 1: {
        const server::Reply reply = server::exportReply(query, body);
        fuzz::expect(reply.status == 200 && !reply.body.empty(), "an export answered without a file");
        break;
      }
      case 2:
      case 3:
      case 4:
        studyBody(selector, body);
        break;
      case 5: {
        const study::ApiReply reply = studyApi().plan(query);
        expectAnswer(reply.status, reply.body);
        break;
      }
      default: {
        const server::Reply reply = server::traceReply(body, server::ServerLimits{});
        fuzz::expect(reply.status == 200 && !json::parse(reply.body)["strokes"].empty(),
                     "a trace answered without strokes");
      }
    }
  } catch (const server::HttpError& e) {
    fuzz::expect(e.status() >= 400 && e.status() < 500, "a refusal that is not a 4xx");
    fuzz::expect(std::string_view(e.what()).size() > 0, "a refusal without a message");
  }
  return 0;
}
