#include "mannequin/study/study_store.h"

#include <sqlite3.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <mutex>
#include <stdexcept>

namespace mannequin::study {

namespace {

using nlohmann::json;

// The schema this code writes (PRAGMA user_version).
constexpr int kSchemaVersion = 1;

constexpr const char* kSchema = R"SQL(
CREATE TABLE IF NOT EXISTS sessions (
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  participant TEXT NOT NULL,
  mode TEXT NOT NULL CHECK (mode IN ('manual', 'sketch')),
  reference TEXT NOT NULL,
  practice INTEGER NOT NULL DEFAULT 0,
  reference_pose TEXT NOT NULL,
  created TEXT NOT NULL,
  finished TEXT,
  final_pose TEXT,
  metrics TEXT
);
CREATE TABLE IF NOT EXISTS batches (
  session INTEGER NOT NULL REFERENCES sessions(id),
  seq INTEGER NOT NULL CHECK (seq >= 1),
  count INTEGER NOT NULL,
  digest TEXT NOT NULL,
  received TEXT NOT NULL,
  PRIMARY KEY (session, seq)
);
CREATE TABLE IF NOT EXISTS events (
  session INTEGER NOT NULL,
  seq INTEGER NOT NULL,
  idx INTEGER NOT NULL,
  t REAL NOT NULL,
  type TEXT NOT NULL,
  data TEXT NOT NULL,
  PRIMARY KEY (session, seq, idx),
  FOREIGN KEY (session, seq) REFERENCES batches(session, seq)
);
)SQL";

std::string nowUtc() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t seconds = std::chrono::system_clock::to_time_t(now);
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm tm{};
  gmtime_r(&seconds, &tm);
  char text[80];
  std::snprintf(text, sizeof(text), "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900, tm.tm_mon + 1,
                tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<int>(ms));
  return text;
}

// FNV-1a 64 of the batch's events as compact JSON: tells a resent batch
// from a different one with the same seq.
std::string batchDigest(const EventBatch& batch) {
  json events = json::array();
  for (const Event& e : batch.events) events.push_back(eventToJson(e));
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : events.dump()) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char text[17];
  std::snprintf(text, sizeof(text), "%016llx", static_cast<unsigned long long>(h));
  return text;
}

class Statement {
 public:
  Statement(sqlite3* db, const char* sql) : db_(db) {
    if (sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr) != SQLITE_OK) fail("prepare");
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& bind(int i, std::int64_t v) {
    check(sqlite3_bind_int64(stmt_, i, v));
    return *this;
  }
  Statement& bind(int i, double v) {
    check(sqlite3_bind_double(stmt_, i, v));
    return *this;
  }
  Statement& bind(int i, const std::string& v) {
    check(sqlite3_bind_text(stmt_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT));
    return *this;
  }
  // true while a row is there; false when done.
  bool step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    fail("step");
  }
  void run() {
    while (step()) {
    }
  }
  // Ready to run again with new bindings.
  void reset() {
    sqlite3_reset(stmt_);
    sqlite3_clear_bindings(stmt_);
  }
  std::int64_t integer(int column) const { return sqlite3_column_int64(stmt_, column); }
  double real(int column) const { return sqlite3_column_double(stmt_, column); }
  bool isNull(int column) const { return sqlite3_column_type(stmt_, column) == SQLITE_NULL; }
  std::string text(int column) const {
    const auto* p = reinterpret_cast<const char*>(sqlite3_column_text(stmt_, column));
    return p ? std::string(p, sqlite3_column_bytes(stmt_, column)) : std::string();
  }

 private:
  void check(int rc) {
    if (rc != SQLITE_OK) fail("bind");
  }
  [[noreturn]] void fail(const char* what) {
    throw std::runtime_error(std::string("study database: ") + what + " failed: " + sqlite3_errmsg(db_));
  }
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
};

void exec(sqlite3* db, const char* sql) {
  char* message = nullptr;
  if (sqlite3_exec(db, sql, nullptr, nullptr, &message) != SQLITE_OK) {
    const std::string text = message ? message : sqlite3_errmsg(db);
    sqlite3_free(message);
    throw std::runtime_error(std::string("study database: ") + text);
  }
}

// BEGIN IMMEDIATE ... COMMIT, rolled back if the scope is left by an exception.
class Transaction {
 public:
  explicit Transaction(sqlite3* db) : db_(db) { exec(db_, "BEGIN IMMEDIATE"); }
  ~Transaction() {
    if (!done_) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
  }
  void commit() {
    exec(db_, "COMMIT");
    done_ = true;
  }

 private:
  sqlite3* db_;
  bool done_ = false;
};

constexpr const char* kSessionColumns =
    "SELECT s.id, s.participant, s.mode, s.reference, s.practice, s.reference_pose, s.created, s.finished, "
    "s.final_pose, s.metrics, "
    "(SELECT COUNT(*) FROM events e WHERE e.session = s.id), "
    "(SELECT COUNT(*) FROM batches b WHERE b.session = s.id), "
    "(SELECT COALESCE(MAX(seq), 0) FROM batches b WHERE b.session = s.id), "
    "(SELECT COALESCE(MAX(t), 0) FROM events e WHERE e.session = s.id) "
    "FROM sessions s";

Session readSession(const Statement& q) {
  Session s;
  s.id = q.integer(0);
  s.participant = q.text(1);
  s.mode = q.text(2) == "sketch" ? Mode::kSketch : Mode::kManual;
  s.reference = q.text(3);
  s.practice = q.integer(4) != 0;
  s.reference_pose = json::parse(q.text(5));
  s.created = q.text(6);
  if (!q.isNull(7)) s.finished = q.text(7);
  if (!q.isNull(8)) s.final_pose = json::parse(q.text(8));
  if (!q.isNull(9)) s.metrics = json::parse(q.text(9));
  s.event_count = q.integer(10);
  s.batch_count = q.integer(11);
  s.last_seq = q.integer(12);
  s.last_t = q.real(13);
  return s;
}

std::string sessionName(std::int64_t id) { return "study session " + std::to_string(id); }

}  // namespace

struct StudyStore::Impl {
  std::string path;
  sqlite3* db = nullptr;
  mutable std::mutex mutex;

  std::optional<Session> find(std::int64_t id) const {
    Statement q(db, (std::string(kSessionColumns) + " WHERE s.id = ?").c_str());
    q.bind(1, id);
    if (!q.step()) return std::nullopt;
    return readSession(q);
  }
  std::vector<StoredEvent> eventsOf(std::int64_t id) const {
    Statement q(db, "SELECT seq, idx, t, type, data FROM events WHERE session = ? ORDER BY seq, idx");
    q.bind(1, id);
    std::vector<StoredEvent> out;
    while (q.step()) {
      StoredEvent e;
      e.seq = q.integer(0);
      e.index = static_cast<int>(q.integer(1));
      e.t = q.real(2);
      e.type = q.text(3);
      e.data = json::parse(q.text(4));
      out.push_back(std::move(e));
    }
    return out;
  }
};

StudyStore::StudyStore(const std::string& path, bool create_if_missing) : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  if (!create_if_missing && !std::filesystem::exists(path)) {
    throw InputError("no study database " + path + " (give the file `mannequin serve --study-db` wrote)");
  }
  const int flags = SQLITE_OPEN_READWRITE | (create_if_missing ? SQLITE_OPEN_CREATE : 0) | SQLITE_OPEN_FULLMUTEX;
  if (sqlite3_open_v2(path.c_str(), &impl_->db, flags, nullptr) != SQLITE_OK) {
    const std::string message = impl_->db ? sqlite3_errmsg(impl_->db) : "out of memory";
    sqlite3_close(impl_->db);
    throw InputError("cannot open the study database " + path + ": " + message);
  }
  sqlite3* db = impl_->db;
  try {
    sqlite3_busy_timeout(db, 5000);
    {
      Statement q(db, "PRAGMA journal_mode = WAL");
      if (!q.step() || q.text(0) != "wal") {
        throw InputError("cannot put the study database " + path + " in WAL mode (is it on a network file system?)");
      }
    }
    exec(db, "PRAGMA synchronous = FULL");
    exec(db, "PRAGMA foreign_keys = ON");
    Transaction tx(db);
    int version = 0;
    {
      Statement q(db, "PRAGMA user_version");
      if (q.step()) version = static_cast<int>(q.integer(0));
    }
    if (version > kSchemaVersion) {
      throw InputError("the study database " + path + " was written by a newer version of mannequin (schema " +
                       std::to_string(version) + ")");
    }
    if (version == 0) {
      Statement q(db, "SELECT COUNT(*) FROM sqlite_master WHERE type = 'table' AND name NOT LIKE 'sqlite_%'");
      q.step();
      if (q.integer(0) > 0) {
        throw InputError(path + " is an SQLite database but not a study database; give another file");
      }
    }
    exec(db, kSchema);
    exec(db, ("PRAGMA user_version = " + std::to_string(kSchemaVersion)).c_str());
    tx.commit();
  } catch (const std::exception& e) {
    // A failure on opening is the user's to fix (wrong file, no access): InputError.
    sqlite3_close(impl_->db);
    impl_->db = nullptr;
    const std::string what = e.what();
    if (what.find("file is not a database") != std::string::npos) {
      throw InputError(path + " is not a study database (not SQLite); give another file");
    }
    if (dynamic_cast<const InputError*>(&e)) throw;
    throw InputError("cannot set up the study database " + path + ": " + what);
  }
}

StudyStore::~StudyStore() {
  if (impl_ && impl_->db) sqlite3_close(impl_->db);
}

std::int64_t StudyStore::createSession(const NewSession& session, const json& reference_pose) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  Transaction tx(impl_->db);
  Statement q(impl_->db,
              "INSERT INTO sessions (participant, mode, reference, practice, reference_pose, created) "
              "VALUES (?, ?, ?, ?, ?, ?)");
  q.bind(1, session.participant)
      .bind(2, std::string(modeName(session.mode)))
      .bind(3, session.reference)
      .bind(4, std::int64_t{session.practice ? 1 : 0})
      .bind(5, reference_pose.dump())
      .bind(6, nowUtc());
  q.run();
  const std::int64_t id = sqlite3_last_insert_rowid(impl_->db);
  tx.commit();
  return id;
}

std::optional<Session> StudyStore::session(std::int64_t id) const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->find(id);
}

std::vector<Session> StudyStore::sessions() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  Statement q(impl_->db, (std::string(kSessionColumns) + " ORDER BY s.id").c_str());
  std::vector<Session> out;
  while (q.step()) out.push_back(readSession(q));
  return out;
}

bool StudyStore::appendBatch(std::int64_t session, const EventBatch& batch) {
  using Kind = StudyError::Kind;
  std::lock_guard<std::mutex> lock(impl_->mutex);
  sqlite3* db = impl_->db;
  Transaction tx(db);
  bool finished = false;
  {
    Statement q(db, "SELECT finished IS NOT NULL FROM sessions WHERE id = ?");
    q.bind(1, session);
    if (!q.step()) throw StudyError(Kind::kNotFound, "no " + sessionName(session) + "; create one first");
    finished = q.integer(0) != 0;
  }
  const std::string digest = batchDigest(batch);
  {
    Statement q(db, "SELECT digest, count FROM batches WHERE session = ? AND seq = ?");
    q.bind(1, session).bind(2, batch.seq);
    if (q.step()) {
      if (q.text(0) == digest) return false;  // sent before: stored once
      throw StudyError(Kind::kConflict, "batch " + std::to_string(batch.seq) + " of " + sessionName(session) +
                                            " was already stored with other events (" + std::to_string(q.integer(1)) +
                                            " of them); a resent batch must be the same, a new one needs the next seq");
    }
  }
  std::int64_t last = 0;
  {
    Statement q(db, "SELECT COALESCE(MAX(seq), 0) FROM batches WHERE session = ?");
    q.bind(1, session);
    q.step();
    last = q.integer(0);
  }
  if (finished) {
    throw StudyError(Kind::kConflict, sessionName(session) + " is finished; it takes no more events");
  }
  if (batch.seq != last + 1) {
    throw StudyError(Kind::kBadInput, "batch seq " + std::to_string(batch.seq) + " does not follow the last stored (" +
                                          std::to_string(last) + "); send batch " + std::to_string(last + 1) +
                                          " next (batches are numbered 1, 2, 3, ... and sent in order)");
  }
  {
    Statement q(db, "INSERT INTO batches (session, seq, count, digest, received) VALUES (?, ?, ?, ?, ?)");
    q.bind(1, session)
        .bind(2, batch.seq)
        .bind(3, static_cast<std::int64_t>(batch.events.size()))
        .bind(4, digest)
        .bind(5, nowUtc());
    q.run();
  }
  Statement insert(db, "INSERT INTO events (session, seq, idx, t, type, data) VALUES (?, ?, ?, ?, ?, ?)");
  for (std::size_t i = 0; i < batch.events.size(); ++i) {
    const Event& e = batch.events[i];
    insert.bind(1, session)
        .bind(2, batch.seq)
        .bind(3, static_cast<std::int64_t>(i))
        .bind(4, e.t)
        .bind(5, e.type)
        .bind(6, e.data.dump());
    insert.run();
    insert.reset();
  }
  tx.commit();
  return true;
}

std::vector<StoredEvent> StudyStore::events(std::int64_t session) const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->eventsOf(session);
}

json StudyStore::finishSession(std::int64_t id, const json& final_pose, const MetricsFunction& metrics) {
  using Kind = StudyError::Kind;
  std::lock_guard<std::mutex> lock(impl_->mutex);
  sqlite3* db = impl_->db;
  Transaction tx(db);
  const std::optional<Session> s = impl_->find(id);
  if (!s) throw StudyError(Kind::kNotFound, "no " + sessionName(id));
  if (s->finished) {
    throw StudyError(Kind::kConflict, sessionName(id) + " was finished at " + *s->finished +
                                          "; GET /api/study/sessions/" + std::to_string(id) + " has its metrics");
  }
  const json result = metrics(*s, impl_->eventsOf(id));
  Statement q(db, "UPDATE sessions SET finished = ?, final_pose = ?, metrics = ? WHERE id = ?");
  q.bind(1, nowUtc()).bind(2, final_pose.dump()).bind(3, result.dump()).bind(4, id);
  q.run();
  tx.commit();
  return result;
}

const std::string& StudyStore::path() const { return impl_->path; }

std::string StudyStore::journalMode() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  Statement q(impl_->db, "PRAGMA journal_mode");
  return q.step() ? q.text(0) : std::string();
}

int StudyStore::synchronousLevel() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  Statement q(impl_->db, "PRAGMA synchronous");
  return q.step() ? static_cast<int>(q.integer(0)) : -1;
}

}  // namespace mannequin::study
