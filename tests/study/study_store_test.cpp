// The study store on its own: durability settings, idempotent batches,
// ordering, finished sessions, reopening, concurrent writers, bad files.
#include "mannequin/study/study_store.h"

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <functional>
#include <fstream>
#include <thread>

#include <sqlite3.h>

#include <gtest/gtest.h>

#include "mannequin/study/reference_poses.h"
#include "study_test_util.h"

namespace mannequin::study {
namespace {

namespace fs = std::filesystem;
using namespace testing;
using Kind = StudyError::Kind;

class StudyStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("mannequin-study-store-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    path_ = (dir_ / "study.db").string();
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::int64_t newSession(StudyStore& store, Mode mode = Mode::kSketch, const std::string& participant = "P01") {
    NewSession s;
    s.participant = participant;
    s.mode = mode;
    s.reference = referencePoses().front().name;
    return store.createSession(s, referencePoseJson(referencePoses().front()));
  }

  fs::path dir_;
  std::string path_;
};

Kind kindOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const StudyError& e) {
    return e.kind();
  }
  ADD_FAILURE() << "no StudyError thrown";
  return Kind::kBadInput;
}

TEST_F(StudyStoreTest, UsesWalModeWithFullSynchronousCommits) {
  StudyStore store(path_);
  EXPECT_EQ(store.journalMode(), "wal");
  EXPECT_EQ(store.synchronousLevel(), 2);  // FULL
  store.appendBatch(newSession(store), batchOf(1, 2));
  EXPECT_TRUE(fs::exists(path_ + "-wal")) << "a committed batch should be in the write-ahead log";
}

TEST_F(StudyStoreTest, ABatchSentTwiceIsStoredOnce) {
  StudyStore store(path_);
  const std::int64_t id = newSession(store);
  EXPECT_TRUE(store.appendBatch(id, batchOf(1, 3)));
  EXPECT_FALSE(store.appendBatch(id, batchOf(1, 3)));
  EXPECT_FALSE(store.appendBatch(id, batchOf(1, 3)));
  EXPECT_TRUE(store.appendBatch(id, batchOf(2, 2, 100)));
  EXPECT_FALSE(store.appendBatch(id, batchOf(1, 3)));  // an old one, late
  const auto events = store.events(id);
  ASSERT_EQ(events.size(), 5u);
  EXPECT_EQ(store.session(id)->event_count, 5);
  EXPECT_EQ(store.session(id)->batch_count, 2);
  EXPECT_EQ(store.session(id)->last_seq, 2);
  EXPECT_DOUBLE_EQ(store.session(id)->last_t, 110);
  // In recorded order, with their batch and place.
  EXPECT_EQ(events[3].seq, 2);
  EXPECT_EQ(events[3].index, 0);
  EXPECT_DOUBLE_EQ(events[3].t, 100);
  EXPECT_EQ(events[3].data["batch"], 2);
}

TEST_F(StudyStoreTest, AResentBatchWithOtherEventsIsAConflictAndChangesNothing) {
  StudyStore store(path_);
  const std::int64_t id = newSession(store);
  store.appendBatch(id, batchOf(1, 3));
  EXPECT_EQ(kindOf([&] { store.appendBatch(id, batchOf(1, 4)); }), Kind::kConflict);
  EventBatch changed = batchOf(1, 3);
  changed.events[1].data["i"] = 99;
  EXPECT_EQ(kindOf([&] { store.appendBatch(id, changed); }), Kind::kConflict);
  ASSERT_EQ(store.events(id).size(), 3u);
  EXPECT_EQ(store.events(id)[1].data["i"], 1);
}

TEST_F(StudyStoreTest, BatchesMustComeInOrderWithoutGaps) {
  StudyStore store(path_);
  const std::int64_t id = newSession(store);
  EXPECT_EQ(kindOf([&] { store.appendBatch(id, batchOf(2, 1)); }), Kind::kBadInput);
  EXPECT_EQ(kindOf([&] { store.appendBatch(id, batchOf(0, 1)); }), Kind::kBadInput);
  store.appendBatch(id, batchOf(1, 1));
  EXPECT_EQ(kindOf([&] { store.appendBatch(id, batchOf(3, 1)); }), Kind::kBadInput);
  EXPECT_EQ(store.events(id).size(), 1u);
  EXPECT_TRUE(store.appendBatch(id, batchOf(2, 0)));  // an empty batch still takes its number
  EXPECT_TRUE(store.appendBatch(id, batchOf(3, 1)));
  EXPECT_EQ(store.session(id)->last_seq, 3);
}

TEST_F(StudyStoreTest, UnknownAndFinishedSessionsAreRefused) {
  StudyStore store(path_);
  EXPECT_EQ(kindOf([&] { store.appendBatch(42, batchOf(1, 1)); }), Kind::kNotFound);
  const std::int64_t id = newSession(store);
  store.appendBatch(id, batchOf(1, 2));
  int seen = -1;
  const json metrics = store.finishSession(id, json{{"x", 1}}, [&](const Session& s, const std::vector<StoredEvent>& e) {
    seen = static_cast<int>(e.size());
    EXPECT_EQ(s.id, id);
    return json{{"events", e.size()}};
  });
  EXPECT_EQ(seen, 2);
  EXPECT_EQ(metrics["events"], 2);
  EXPECT_EQ(kindOf([&] { store.appendBatch(id, batchOf(2, 1)); }), Kind::kConflict);
  EXPECT_FALSE(store.appendBatch(id, batchOf(1, 2))) << "a resent batch is still acknowledged after the finish";
  const auto none = [](const Session&, const std::vector<StoredEvent>&) { return json::object(); };
  EXPECT_EQ(kindOf([&] { store.finishSession(id, json::object(), none); }), Kind::kConflict);
  EXPECT_EQ(kindOf([&] { store.finishSession(77, json::object(), none); }), Kind::kNotFound);
  const Session s = *store.session(id);
  ASSERT_TRUE(s.finished && s.final_pose && s.metrics);
  EXPECT_EQ((*s.final_pose)["x"], 1);
  EXPECT_EQ((*s.metrics)["events"], 2);
}

TEST_F(StudyStoreTest, AFailingMetricsFunctionLeavesTheSessionOpen) {
  StudyStore store(path_);
  const std::int64_t id = newSession(store);
  EXPECT_THROW(store.finishSession(id, json::object(),
                                   [](const Session&, const std::vector<StoredEvent>&) -> json {
                                     throw InputError("bad pose");
                                   }),
               InputError);
  EXPECT_FALSE(store.session(id)->finished);
  EXPECT_TRUE(store.appendBatch(id, batchOf(1, 1)));
}

TEST_F(StudyStoreTest, EverythingIsThereAfterReopening) {
  std::int64_t id = 0;
  {
    StudyStore store(path_);
    id = newSession(store, Mode::kManual, "P 07");
    EventBatch b;
    b.seq = 1;
    b.events.push_back({1234.5, "fk", {{"joint", "left_elbow"}, {"note", "ünïcödé \"quoted\""}}});
    b.events.push_back({2000, "task_done", json::object()});
    store.appendBatch(id, b);
  }
  StudyStore store(path_, /*create_if_missing=*/false);
  const Session s = *store.session(id);
  EXPECT_EQ(s.participant, "P 07");
  EXPECT_EQ(s.mode, Mode::kManual);
  EXPECT_EQ(s.reference, referencePoses().front().name);
  EXPECT_EQ(s.reference_pose["format"], "mannequin-pose/1");
  EXPECT_FALSE(s.created.empty());
  const auto events = store.events(id);
  ASSERT_EQ(events.size(), 2u);
  EXPECT_DOUBLE_EQ(events[0].t, 1234.5);
  EXPECT_EQ(events[0].type, "fk");
  EXPECT_EQ(events[0].data["note"], "ünïcödé \"quoted\"");
  EXPECT_EQ(events[1].type, "task_done");
}

TEST_F(StudyStoreTest, ConcurrentWritersLoseNothing) {
  StudyStore store(path_);
  constexpr int kThreads = 6, kBatches = 40, kEvents = 5;
  std::vector<std::int64_t> ids;
  for (int i = 0; i < kThreads; ++i) ids.push_back(newSession(store, Mode::kSketch, std::string("P").append(std::to_string(i))));
  std::vector<std::thread> threads;
  std::atomic<int> failures{0};
  for (int i = 0; i < kThreads; ++i) {
    threads.emplace_back([&, i] {
      for (int b = 1; b <= kBatches; ++b) {
        try {
          store.appendBatch(ids[i], batchOf(b, kEvents, 100.0 * b));
          if (b % 3 == 0) store.appendBatch(ids[i], batchOf(b, kEvents, 100.0 * b));  // a resend
          store.sessions();                                                          // a reader meanwhile
        } catch (const std::exception&) {
          ++failures;
        }
      }
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(failures.load(), 0);
  for (std::int64_t id : ids) {
    EXPECT_EQ(store.events(id).size(), static_cast<std::size_t>(kBatches * kEvents));
    EXPECT_EQ(store.session(id)->last_seq, kBatches);
  }
}

TEST_F(StudyStoreTest, RefusesFilesThatAreNotStudyDatabases) {
  EXPECT_THROW(StudyStore((dir_ / "missing.db").string(), /*create_if_missing=*/false), InputError);
  EXPECT_FALSE(fs::exists(dir_ / "missing.db"));
  const std::string text = (dir_ / "notes.txt").string();
  std::ofstream(text) << "these are not the records you are looking for, not at all, not in the least\n";
  try {
    StudyStore store(text);
    FAIL() << "opened a text file";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not a study database"), std::string::npos) << e.what();
  }
  const std::string other = (dir_ / "other.db").string();
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(other.c_str(), &db), SQLITE_OK);
  sqlite3_exec(db, "CREATE TABLE recipes (name TEXT)", nullptr, nullptr, nullptr);
  sqlite3_close(db);
  try {
    StudyStore store(other);
    FAIL() << "opened someone else's database";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not a study database"), std::string::npos) << e.what();
  }
  EXPECT_THROW(StudyStore((dir_ / "no-such-dir" / "x.db").string()), InputError);
}

}  // namespace
}  // namespace mannequin::study
