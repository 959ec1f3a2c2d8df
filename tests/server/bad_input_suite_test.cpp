// The bad-input suite: `mannequin serve` run as a user runs it (its own
// process, the shipped model, a front end and a study database), sent every
// kind of bad request byte for byte. Each must answer a 4xx with a JSON
// message that says what is wrong, and the server must stay up and answer
// the next good request. At the end it stops cleanly on SIGTERM.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "http_test_util.h"

namespace mannequin::server::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// `mannequin serve --port 0 ...` in a child process; the port is read from
// its "Listening on http://127.0.0.1:PORT/" line.
class ServeProcess {
 public:
  explicit ServeProcess(const std::vector<std::string>& args) {
    int out[2];
    if (::pipe(out) != 0) return;
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(out[1], STDOUT_FILENO);
      ::close(out[0]);
      ::close(out[1]);
      std::vector<char*> argv;
      for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      ::execv(argv[0], argv.data());
      std::_Exit(127);
    }
    ::close(out[1]);
    std::string line;
    // Loading the model takes a few seconds (more under the sanitizers).
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    char c;
    while (std::chrono::steady_clock::now() < deadline && line.find('\n') == std::string::npos) {
      pollfd p{out[0], POLLIN, 0};
      if (::poll(&p, 1, 200) <= 0) continue;
      if (::read(out[0], &c, 1) != 1) break;
      line += c;
    }
    ::close(out[0]);
    std::smatch m;
    if (std::regex_search(line, m, std::regex(R"(^Listening on http://127\.0\.0\.1:([0-9]+)/)"))) {
      port_ = std::stoi(m[1].str());
    }
    first_line_ = line;
  }
  ~ServeProcess() {
    if (pid_ > 0 && alive()) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  int port() const { return port_; }
  const std::string& firstLine() const { return first_line_; }
  bool alive() {
    if (exited_) return false;
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) == pid_) {
      exited_ = true;
      exit_status_ = status;
      return false;
    }
    return true;
  }
  // SIGTERM, then the exit status (-1 if it did not exit within 10 s).
  int terminate() {
    ::kill(pid_, SIGTERM);
    for (int i = 0; i < 100; ++i) {
      if (!alive()) return WIFEXITED(exit_status_) ? WEXITSTATUS(exit_status_) : 128 + WTERMSIG(exit_status_);
      ::usleep(100000);
    }
    return -1;
  }

 private:
  pid_t pid_ = -1;
  int port_ = -1;
  bool exited_ = false;
  int exit_status_ = 0;
  std::string first_line_;
};

struct BadRequest {
  std::string name;
  std::string request;  // the bytes sent
  int status;
  std::string says;  // part of the error message
};

std::string postJson(const std::string& target, const std::string& body) {
  return bodyRequest("POST", target, "application/json", body);
}

json sketchWith(const json& stroke) { return {{"width", 512}, {"height", 512}, {"strokes", json::array({stroke})}}; }

std::string nested(char open, char close, int depth, const std::string& inside = "") {
  std::string s;
  for (int i = 0; i < depth; ++i) s += open == '{' ? "{\"a\":" : std::string(1, open);
  s += inside.empty() ? "0" : inside;
  for (int i = 0; i < depth; ++i) s += close;
  return s;
}

// One stroke of `points` points: one-digit integers (6 bytes each, within
// the body limit at 10^6) or long decimals (about 25 bytes each, over it).
std::string longStroke(int points, bool decimals) {
  std::string s = R"({"width": 512, "height": 512, "strokes": [{"points": [)";
  s.reserve(static_cast<std::size_t>(points) * (decimals ? 25 : 6));
  for (int i = 0; i < points; ++i) {
    if (i) s += ',';
    s += '[';
    s += decimals ? std::to_string(100.0 + (i % 300) * 0.123456789012345) : std::to_string(1 + i % 9);
    s += ',';
    s += decimals ? std::to_string(50.0 + (i % 200) * 0.987654321098765) : std::to_string(1 + i % 7);
    s += ']';
  }
  return s + "]}]}";
}

class BadInputSuite : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("mannequin_bad_input_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    writeTestFrontEnd(root_);
    server_ = new ServeProcess({MANNEQUIN_CLI, "serve", "--port", "0", "--model",
                                std::string(MANNEQUIN_SOURCE_DIR) + "/models/interpreter.pt", "--web",
                                (root_ / "web").string(), "--study-db", (root_ / "study.db").string()});
  }
  static void TearDownTestSuite() {
    delete server_;
    server_ = nullptr;
    fs::remove_all(root_);
  }
  void SetUp() override { ASSERT_GT(server_->port(), 0) << "serve printed: " << server_->firstLine(); }

  static RawResponse send(const std::string& request) { return rawRequest(server_->port(), request); }

  // The server is up and reads a good sketch.
  static void expectStillServing() {
    ASSERT_TRUE(server_->alive()) << "the server process is gone";
    const RawResponse r = send(postJson("/api/interpret", gridSketch(3, 13).dump()));
    ASSERT_EQ(r.status, 200) << r.body.substr(0, 300);
    const json pose = json::parse(r.body, nullptr, false);
    EXPECT_TRUE(pose.is_object() && pose.contains("joints")) << r.body.substr(0, 300);
  }

  static void expectAllRefused(const std::vector<BadRequest>& cases) {
    for (const BadRequest& c : cases) {
      SCOPED_TRACE(c.name);
      expectRefusal(send(c.request), c.status, c.says);
      expectStillServing();
    }
  }

  static std::string studySession() {
    const RawResponse r = send(postJson("/api/study/sessions", R"({"participant": "P01", "mode": "sketch", "reference": ")" +
                                                                   referenceId() + R"("})"));
    const json j = json::parse(r.body, nullptr, false);
    return j.is_object() && j.contains("id") ? std::to_string(j["id"].get<long long>()) : "0";
  }
  static std::string referenceId() {
    const json j = json::parse(send(getRequest("/api/study")).body, nullptr, false);
    return j.is_object() && j.contains("references") ? j["references"][0]["id"].get<std::string>() : "none";
  }

  static fs::path root_;
  static ServeProcess* server_;
};
fs::path BadInputSuite::root_;
ServeProcess* BadInputSuite::server_ = nullptr;

TEST_F(BadInputSuite, BrokenOrMistypedSketchJson) {
  expectAllRefused({
      {"empty body", postJson("/api/interpret", ""), 400, "empty"},
      {"only spaces", postJson("/api/interpret", "   "), 400, "empty"},
      {"truncated JSON", postJson("/api/interpret", R"({"width": 100, "height":)"), 400, "not valid JSON"},
      {"binary bytes", postJson("/api/interpret", std::string("\x00\xff\xfe{", 4)), 400, "not valid JSON"},
      {"not an object", postJson("/api/interpret", "[1, 2, 3]"), 400, "object"},
      {"a string", postJson("/api/interpret", R"("a sketch")"), 400, "object"},
      {"width of the wrong type", postJson("/api/interpret", R"({"width": "wide", "height": 9, "strokes": []})"), 400,
       "width"},
      {"strokes an object", postJson("/api/interpret", R"({"width": 9, "height": 9, "strokes": {"points": []}})"), 400,
       "strokes"},
      {"points a string", postJson("/api/interpret", sketchWith({{"points", "1,2 3,4"}}).dump()), 400, "points"},
      {"a point of the wrong type", postJson("/api/interpret", sketchWith({{"points", {{1, "two"}}}}).dump()), 400,
       "strokes[0].points[0][1]"},
      {"a point of three numbers", postJson("/api/interpret", sketchWith({{"points", {{1, 2, 3}}}}).dump()), 400,
       "points[0]"},
      {"pressure of text", postJson("/api/interpret", sketchWith({{"points", {{1, 2}, {3, 4}}}, {"pressure", "hard"}}).dump()),
       400, "pressure"},
      {"missing strokes", postJson("/api/interpret", R"({"width": 100, "height": 100})"), 400, "strokes"},
      {"no strokes", postJson("/api/interpret", R"({"width": 100, "height": 100, "strokes": []})"), 400, "no strokes"},
      {"a stroke without points", postJson("/api/interpret", sketchWith({{"points", json::array()}}).dump()), 400,
       "empty"},
  });
}

TEST_F(BadInputSuite, NotANumberInfiniteAndOutOfRange) {
  expectAllRefused({
      {"NaN literal", postJson("/api/interpret", R"({"width": 512, "height": 512, "strokes": [{"points": [[NaN, 5]]}]})"),
       400, "not valid JSON"},
      {"Infinity literal",
       postJson("/api/interpret", R"({"width": 512, "height": 512, "strokes": [{"points": [[Infinity, 5]]}]})"), 400,
       "not valid JSON"},
      {"a number too large for a double",
       postJson("/api/interpret", R"({"width": 512, "height": 512, "strokes": [{"points": [[1e999, 5], [6, 7]]}]})"), 400,
       "1e999"},
      {"minus infinity by overflow",
       postJson("/api/interpret", R"({"width": 512, "height": 512, "strokes": [{"points": [[5, -1e999], [6, 7]]}]})"), 400,
       "-1e999"},
      {"a coordinate out of range",
       postJson("/api/interpret", R"({"width": 512, "height": 512, "strokes": [{"points": [[1e300, 5], [6, 7]]}]})"), 400,
       "1e9"},
      {"a canvas of negative width", postJson("/api/interpret", R"({"width": -5, "height": 9, "strokes": [{"points": [[1, 2]]}]})"),
       400, "positive"},
      {"a canvas too large", postJson("/api/interpret", R"({"width": 1e300, "height": 9, "strokes": [{"points": [[1, 2]]}]})"),
       400, "width"},
      {"pressure above 1", postJson("/api/interpret", sketchWith({{"points", {{1, 2}, {3, 4}}}, {"pressure", {0.5, 7}}}).dump()),
       400, "pressure"},
      {"a joint index out of range",
       postJson("/api/interpret", sketchWith({{"points", {{1, 2}, {3, 4}}}, {"joint", 99}}).dump()), 400, "joint"},
      {"a negative stroke width",
       postJson("/api/interpret", sketchWith({{"points", {{1, 2}, {3, 4}}}, {"width", -2}}).dump()), 400, "width"},
      {"alternatives out of range", postJson("/api/interpret?alternatives=99", gridSketch(3, 13).dump()), 400,
       "alternatives"},
      {"alternatives not a number", postJson("/api/interpret?alternatives=three", gridSketch(3, 13).dump()), 400,
       "alternatives"},
      {"fit neither true nor false", postJson("/api/interpret?fit=maybe", gridSketch(3, 13).dump()), 400, "fit"},
  });
}

TEST_F(BadInputSuite, DegenerateAndHugeSketches) {
  expectAllRefused({
      {"one point", postJson("/api/interpret", sketchWith({{"points", {{50, 50}}}}).dump()), 400, "single dot"},
      {"every point in one place",
       postJson("/api/interpret", R"({"width": 512, "height": 512, "strokes": [{"points": [[7, 7], [7, 7]]}, {"points": [[7, 7]]}]})"),
       400, "single dot"},
      {"every point hidden",
       postJson("/api/interpret", sketchWith({{"points", {{1, 2}, {30, 40}}}, {"visible", {false, false}}}).dump()), 400,
       "visible"},
      {"10^6 points within the byte limit", postJson("/api/interpret", longStroke(1000000, false)), 413, "100000"},
      {"10^6 points over the byte limit", postJson("/api/interpret", longStroke(1000000, true)), 413, "bytes"},
      {"10^4 strokes", postJson("/api/interpret", gridSketch(10000, 2).dump()), 413, "2000"},
      {"arrays nested 10^5 deep", postJson("/api/interpret", nested('[', ']', 100000)), 400, "nested"},
      {"objects nested 10^4 deep", postJson("/api/interpret", nested('{', '}', 10000)), 400, "nested"},
      {"nesting inside a stroke",
       postJson("/api/interpret", R"({"width": 9, "height": 9, "strokes": [{"points": )" + nested('[', ']', 1000) + "}]}"),
       400, "nested"},
  });
}

TEST_F(BadInputSuite, WrongContentTypeMethodOrRoute) {
  const std::string sketch = gridSketch(3, 13).dump();
  expectAllRefused({
      {"text/plain", bodyRequest("POST", "/api/interpret", "text/plain", sketch), 415, "Content-Type: application/json"},
      {"no Content-Type", bodyRequest("POST", "/api/interpret", "", sketch), 415, "(none)"},
      {"a form", bodyRequest("POST", "/api/interpret", "application/x-www-form-urlencoded", "width=1"), 415,
       "application/json"},
      {"JSON as text to export", bodyRequest("POST", "/api/export?format=glb", "text/json", "{}"), 415,
       "application/json"},
      {"GET on a POST route", getRequest("/api/interpret"), 405, "use POST"},
      {"PUT on export", bodyRequest("PUT", "/api/export", "application/json", "{}"), 405, "POST"},
      {"DELETE on health", "DELETE /api/health HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n\r\n", 405, "GET"},
      {"PATCH on study sessions", bodyRequest("PATCH", "/api/study/sessions", "application/json", "{}"), 405, "POST"},
      {"an unknown API route", getRequest("/api/poses"), 404, "/api/interpret"},
      {"an unknown API route by POST", postJson("/api/infer", "{}"), 404, "no API route"},
      {"a route with more after it", getRequest("/api/health/extra"), 404, "no API route"},
      {"an unknown page", getRequest("/no-such-page.html"), 404, "not found"},
      {"a malformed request line", "HELLO\r\n\r\n", 400, "malformed"},
      {"a URI of 100 KB", getRequest("/" + std::string(100000, 'a')), 414, "too long"},
      {"a Content-Length past the limit",
       "POST /api/interpret HTTP/1.1\r\nHost: localhost\r\nContent-Type: application/json\r\n"
       "Content-Length: 99999999999\r\nConnection: close\r\n\r\n{}",
       413, "limit"},
  });
}

TEST_F(BadInputSuite, BadExportBodies) {
  const std::string pose = json::parse(send(postJson("/api/interpret", gridSketch(3, 13).dump())).body).dump();
  json far = json::parse(pose);
  far["transl"] = {1e300, 0, 0};
  json short_pose = json::parse(pose);
  short_pose["body_pose"] = {0.0, 0.0};
  json wrong_type = json::parse(pose);
  wrong_type["global_orient"] = "upright";
  expectAllRefused({
      {"an unknown format", postJson("/api/export?format=obj", pose), 400, "glb, bvh"},
      {"no format", postJson("/api/export", pose), 400, "format="},
      {"an empty body", postJson("/api/export?format=glb", ""), 400, "empty"},
      {"a sketch, not a pose", postJson("/api/export?format=bvh", gridSketch(1, 2).dump()), 400, "cannot export"},
      {"body_pose too short", postJson("/api/export?format=glb", short_pose.dump()), 400, "body_pose"},
      {"global_orient of the wrong type", postJson("/api/export?format=glb", wrong_type.dump()), 400, "global_orient"},
      {"a translation out of range", postJson("/api/export?format=glb", far.dump()), 400, "transl"},
      {"a pose nested absurdly", postJson("/api/export?format=json", nested('[', ']', 100000)), 400, "nested"},
  });
}

// /api/trace takes a file of any type; the content decides what it is.
TEST_F(BadInputSuite, BadTraceBodies) {
  const std::string png_signature("\x89PNG\r\n\x1a\n", 8);
  const std::string jpeg_start("\xff\xd8\xff\xe0\x00\x10JFIF\x00", 11);
  std::string png_of_junk = png_signature;
  png_of_junk.append(5000, '\x7f');
  std::string huge_jpeg = jpeg_start;
  huge_jpeg.append(std::size_t(9) << 20, '\0');
  expectAllRefused({
      {"an empty body", bodyRequest("POST", "/api/trace", "image/png", ""), 400, "empty"},
      {"a GIF", bodyRequest("POST", "/api/trace", "image/gif", std::string("GIF89a\x01\x00\x01\x00", 10)), 400,
       "not a sketch"},
      {"plain text", bodyRequest("POST", "/api/trace", "text/plain", "a figure, running"), 400, "not a sketch"},
      {"a PNG signature and nothing else", bodyRequest("POST", "/api/trace", "image/png", png_signature), 400,
       "PNG"},
      {"a PNG of junk", bodyRequest("POST", "/api/trace", "image/png", png_of_junk), 400, "PNG"},
      {"a JPEG cut short", bodyRequest("POST", "/api/trace", "image/jpeg", jpeg_start), 400, "JPEG"},
      {"an SVG without strokes", bodyRequest("POST", "/api/trace", "image/svg+xml", "<svg width='9' height='9'/>"),
       400, "stroke"},
      {"a sketch JSON of 10^4 strokes", postJson("/api/trace", gridSketch(10000, 1).dump()), 413, "2000"},
      {"9 MiB of bytes", bodyRequest("POST", "/api/trace", "image/jpeg", huge_jpeg), 413, "scale the image down"},
  });
}

TEST_F(BadInputSuite, BadStudyBodies) {
  const std::string id = studySession();
  expectAllRefused({
      {"a session without participant", postJson("/api/study/sessions", R"({"mode": "sketch"})"), 400, "participant"},
      {"an unknown mode", postJson("/api/study/sessions", R"({"participant": "P01", "mode": "fly", "reference": "x"})"),
       400, "mode"},
      {"a participant with control characters",
       postJson("/api/study/sessions", R"({"participant": "P\u0001", "mode": "sketch", "reference": "x"})"), 400,
       "participant"},
      {"events for no session", postJson("/api/study/sessions/999999/events", R"({"seq": 1, "events": []})"), 404,
       "no study session"},
      {"events for a session id that is not a number",
       postJson("/api/study/sessions/abc/events", R"({"seq": 1, "events": []})"), 404, "no study session"},
      {"events for a session id that climbs out",
       postJson("/api/study/sessions/..%2f..%2fetc/events", R"({"seq": 1, "events": []})"), 404, "no API route"},
      {"a seq of the wrong type", postJson("/api/study/sessions/" + id + "/events", R"({"seq": "one", "events": []})"),
       400, "seq"},
      {"a seq out of range", postJson("/api/study/sessions/" + id + "/events", R"({"seq": 1e300, "events": []})"), 400,
       "seq"},
      {"an unknown event type",
       postJson("/api/study/sessions/" + id + "/events", R"({"seq": 1, "events": [{"t": 0, "type": "teleport"}]})"), 400,
       "teleport"},
      {"an event time that is not a number",
       postJson("/api/study/sessions/" + id + "/events", R"({"seq": 1, "events": [{"t": "noon", "type": "task_start"}]})"),
       400, "t"},
      {"a batch that is not JSON", postJson("/api/study/sessions/" + id + "/events", "seq=1"), 400, "not valid JSON"},
      {"a finish without a pose", postJson("/api/study/sessions/" + id + "/finish", "{}"), 400, "pose"},
      {"a finish with a broken pose", postJson("/api/study/sessions/" + id + "/finish", R"({"pose": {"format": 3}})"),
       400, "pose"},
      {"a plan for nobody", getRequest("/api/study/plan"), 400, "participant"},
  });
}

TEST_F(BadInputSuite, StaticFilesStayInsideTheWebFolder) {
  const std::string secret = (root_ / "secret.txt").string();
  const std::string web = (root_ / "web").string();
  for (const std::string& target : std::vector<std::string>{
           "/../secret.txt", "/assets/../../secret.txt", "/%2e%2e/secret.txt", "/%2E%2E/secret.txt",
           "/..%2fsecret.txt", "/%2e%2e%2fsecret.txt", "/assets/%2e%2e/%2e%2e/secret.txt", "/..%5csecret.txt",
           "/assets/..\\..\\secret.txt", "/.%2e/secret.txt", "/assets/....//..//secret.txt", "//" + secret, secret,
           "/%2F" + secret.substr(1), "/etc/passwd", "//etc/passwd", "/%2fetc%2fpasswd", "../secret.txt",
           "http://127.0.0.1/../secret.txt", "/" + web + "/../secret.txt", "/assets/%00../../secret.txt"}) {
    SCOPED_TRACE(target);
    const RawResponse r = send(getRequest(target));
    EXPECT_GE(r.status, 400);
    EXPECT_LT(r.status, 500);
    EXPECT_EQ(r.body.find(kSecret), std::string::npos);
    EXPECT_EQ(r.body.find("root:"), std::string::npos);
    const json body = json::parse(r.body, nullptr, false);
    EXPECT_TRUE(body.is_object() && body.contains("error")) << r.body.substr(0, 200);
  }
  expectStillServing();
  // And the front end itself is served.
  const RawResponse index = send(getRequest("/"));
  EXPECT_EQ(index.status, 200);
  EXPECT_NE(index.body.find("<title>mannequin</title>"), std::string::npos);
}

// Last (gtest runs the tests of a file in order): after all of the above
// the server is still the same process, and stops cleanly.
TEST_F(BadInputSuite, ZZStopsCleanlyAfterAllOfIt) {
  expectStillServing();
  EXPECT_EQ(server_->terminate(), 0);
}

}  // namespace
}  // namespace mannequin::server::testing
