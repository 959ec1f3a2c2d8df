// An acknowledged batch survives kill -9: `mannequin serve --study-db` runs
// as a child process, client threads stream batches to it as fast as it
// acknowledges them, the server is killed with SIGKILL in the middle of the
// stream, and the database must hold every batch that was acknowledged,
// each whole. Then a new server on the same file carries the sessions on,
// and `mannequin study report` / `replay` read it.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "mannequin/study/study_store.h"
#include "study_test_util.h"

#include <httplib.h>

namespace mannequin::study {
namespace {

namespace fs = std::filesystem;
using namespace testing;

const std::string kCli = MANNEQUIN_CLI;
const std::string kModel = std::string(MANNEQUIN_SOURCE_DIR) + "/models/interpreter.pt";

// `mannequin serve` in a child process; the port from its one stdout line.
class ServeProcess {
 public:
  ServeProcess(const std::string& db, const fs::path& dir) {
    int out[2];
    if (::pipe(out) != 0) throw std::runtime_error("pipe");
    const std::string err = (dir / "serve.err").string();
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(out[1], STDOUT_FILENO);
      const int e = ::open(err.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      ::dup2(e, STDERR_FILENO);
      ::close(out[0]);
      ::close(out[1]);
      const std::string web = (dir / "no-web").string();
      ::execl(kCli.c_str(), kCli.c_str(), "serve", "--port", "0", "--study-db", db.c_str(), "--model", kModel.c_str(),
              "--web", web.c_str(), "--threads", "4", static_cast<char*>(nullptr));
      ::_exit(127);
    }
    ::close(out[1]);
    // The first line: "Listening on http://127.0.0.1:PORT/" (the model loads first).
    std::string line;
    char c;
    while (line.size() < 200 && ::read(out[0], &c, 1) == 1 && c != '\n') line += c;
    ::close(out[0]);
    const auto colon = line.rfind(':');
    if (line.rfind("Listening on http://127.0.0.1:", 0) != 0 || colon == std::string::npos) {
      std::ifstream in(err);
      std::stringstream text;
      text << in.rdbuf();
      kill();
      throw std::runtime_error("serve did not start: \"" + line + "\"; stderr: " + text.str());
    }
    port_ = std::stoi(line.substr(colon + 1));
  }
  ~ServeProcess() { kill(); }

  void kill() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
  }
  int port() const { return port_; }

 private:
  pid_t pid_ = -1;
  int port_ = 0;
};

json postJson(httplib::Client& c, const std::string& path, const json& body, int* status = nullptr) {
  const auto r = c.Post(path, body.dump(), "application/json");
  if (status) *status = r ? r->status : -1;
  if (!r) return nullptr;
  return json::parse(r->body, nullptr, false);
}

// Batch `seq` of a session: 20 events that say where they belong, with some bulk.
json batchJson(std::int64_t session, std::int64_t seq) {
  json events = json::array();
  for (int i = 0; i < 20; ++i) {
    events.push_back(eventJson(100.0 * seq + i, "view",
                               {{"session", session}, {"seq", seq}, {"i", i}, {"pad", std::string(400, 'a' + i)}}));
  }
  return {{"seq", seq}, {"events", events}};
}

std::string eventsPath(std::int64_t id) { return "/api/study/sessions/" + std::to_string(id) + "/events"; }

std::string run(const std::string& command, int* exit_code) {
  std::string out;
  FILE* p = ::popen((command + " 2>&1").c_str(), "r");
  char buffer[4096];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof(buffer), p)) > 0;) out.append(buffer, n);
  const int status = ::pclose(p);
  *exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return out;
}

class StudyDurabilityTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("mannequin_study_durability_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    db_ = (dir_ / "study.db").string();
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
  std::string db_;
};

TEST_F(StudyDurabilityTest, KillMinus9LosesNoAcknowledgedBatch) {
  constexpr int kStreams = 3, kAcksBeforeKill = 90;
  std::vector<std::int64_t> sessions;
  std::map<std::int64_t, std::set<std::int64_t>> acked;  // session -> acknowledged seqs
  std::mutex acked_mutex;
  json interpretation;
  json sketch;
  {
    ServeProcess serve(db_, dir_);
    httplib::Client c("127.0.0.1", serve.port());
    c.set_read_timeout(30, 0);
    for (int s = 0; s < kStreams; ++s) {
      const json r = postJson(c, "/api/study/sessions",
                              {{"participant", std::string("P").append(std::to_string(s))}, {"mode", "sketch"}, {"reference", "stork"}});
      ASSERT_TRUE(r.contains("id")) << r.dump();
      sessions.push_back(r["id"]);
    }
    // The first stream starts with an interpretation, for `study replay` below.
    sketch = smallSketch(6);
    int status = 0;
    interpretation = postJson(c, "/api/interpret", sketch, &status);
    ASSERT_EQ(status, 200) << interpretation.dump();

    std::atomic<int> total{0};
    std::atomic<bool> stop{false};
    std::vector<std::thread> streams;
    for (int s = 0; s < kStreams; ++s) {
      streams.emplace_back([&, s] {
        httplib::Client client("127.0.0.1", serve.port());
        client.set_read_timeout(10, 0);
        const std::int64_t id = sessions[s];
        for (std::int64_t seq = 1; !stop; ++seq) {
          json batch = batchJson(id, seq);
          if (s == 0 && seq == 1) {
            batch["events"][0] = eventJson(50, "interpret", {{"sketch", sketch}, {"result", interpretation}});
          }
          int code = 0;
          const json answer = postJson(client, eventsPath(id), batch, &code);
          if (code != 200) return;  // the server is gone
          if (answer.value("acked", std::int64_t{-1}) == seq) {
            std::lock_guard<std::mutex> lock(acked_mutex);
            acked[id].insert(seq);
            ++total;
          }
        }
      });
    }
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (total < kAcksBeforeKill && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    serve.kill();  // SIGKILL, requests in flight
    stop = true;
    for (auto& t : streams) t.join();
    ASSERT_GE(total.load(), kAcksBeforeKill) << "the stream was too slow to reach the kill";
  }

  // Every acknowledged batch is there, whole and as sent; at most the one
  // batch in flight per stream is there unacknowledged.
  std::map<std::int64_t, std::int64_t> last_stored;
  {
    const StudyStore store(db_, false);
    for (std::int64_t id : sessions) {
      std::map<std::int64_t, std::vector<StoredEvent>> by_seq;
      for (StoredEvent& e : store.events(id)) by_seq[e.seq].push_back(e);
      const std::set<std::int64_t>& mine = acked[id];
      ASSERT_FALSE(mine.empty());
      for (std::int64_t seq : mine) {
        ASSERT_TRUE(by_seq.count(seq)) << "session " << id << ": acknowledged batch " << seq << " was lost";
        const json sent = batchJson(id, seq)["events"];
        ASSERT_EQ(by_seq[seq].size(), sent.size()) << "session " << id << " batch " << seq << " is not whole";
        for (std::size_t i = (id == sessions[0] && seq == 1) ? 1 : 0; i < sent.size(); ++i) {
          EXPECT_EQ(eventToJson(by_seq[seq][i]), sent[i]) << "session " << id << " batch " << seq << " event " << i;
        }
      }
      for (const auto& [seq, events] : by_seq) {
        EXPECT_TRUE(mine.count(seq) || seq == *mine.rbegin() + 1)
            << "session " << id << ": batch " << seq << " stored but neither acknowledged nor the one in flight";
        EXPECT_EQ(events.size(), 20u) << "a partial batch";
      }
      EXPECT_EQ(store.session(id)->last_seq, by_seq.rbegin()->first);
      last_stored[id] = by_seq.rbegin()->first;
    }
  }

  // A new server on the same file: the client resends its first
  // unacknowledged batch (stored once, whether it made it or not) and goes on.
  {
    ServeProcess serve(db_, dir_);
    httplib::Client c("127.0.0.1", serve.port());
    c.set_read_timeout(30, 0);
    for (std::int64_t id : sessions) {
      const std::int64_t next = *acked[id].rbegin() + 1;
      int code = 0;
      json answer = postJson(c, eventsPath(id), batchJson(id, next), &code);
      EXPECT_EQ(code, 200) << answer.dump();
      EXPECT_EQ(answer["duplicate"], last_stored[id] == next);
      answer = postJson(c, eventsPath(id), batchJson(id, next + 1), &code);
      EXPECT_EQ(code, 200) << answer.dump();
      json done = {{"seq", next + 2}, {"events", json::array({eventJson(100.0 * (next + 2), "task_done")})}};
      EXPECT_EQ(postJson(c, eventsPath(id), done, &code)["acked"], next + 2);
      const json metrics = postJson(c, "/api/study/sessions/" + std::to_string(id) + "/finish",
                                    {{"pose", poseJson(referenceBodyPose("stork"))}}, &code);
      EXPECT_EQ(code, 200) << metrics.dump();
      EXPECT_LT(metrics["final"]["joint3d"].get<double>(), 1e-9);
    }
  }

  // The command line reads it: Table 1 and a replay that reproduces.
  int code = -1;
  const std::string csv = (dir_ / "table.csv").string();
  const std::string report = run(kCli + " study report --db " + db_ + " --csv " + csv, &code);
  EXPECT_EQ(code, 0) << report;
  EXPECT_NE(report.find("| Sketch + refine | 3 |"), std::string::npos) << report;
  std::ifstream in(csv);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "row,sessions,chamfer_mean_m,chamfer_sd_m,joint3d_mean_m,joint3d_sd_m,time_n,time_mean_s,time_sd_s");
  const std::string replay =
      run(kCli + " study replay --db " + db_ + " --session " + std::to_string(sessions[0]) + " --model " + kModel, &code);
  EXPECT_EQ(code, 0) << replay;
  EXPECT_NE(replay.find("1 of 1 reproduce"), std::string::npos) << replay;
  const std::string missing = run(kCli + " study report --db " + (dir_ / "none.db").string(), &code);
  EXPECT_EQ(code, 1) << missing;
  EXPECT_NE(missing.find("no study database"), std::string::npos) << missing;
}

}  // namespace
}  // namespace mannequin::study
