// The study's durable record: sessions and their events in one SQLite
// database (Debian's libsqlite3), written by the server's worker threads
// and read by `mannequin study report` / `replay`, also while the server
// runs.
//
// Durability. The database is in WAL mode with synchronous=FULL, and every
// call that changes it is one transaction that has committed when the call
// returns. So once appendBatch() returns (and the API acknowledges the
// batch) the batch is in the write-ahead log on disk: it survives kill -9 of
// the server (a killed process loses nothing the kernel already has, which
// WAL with synchronous=NORMAL would also give) and, because FULL syncs the
// log at every commit, a power cut or an OS crash too. A batch is all or
// nothing: a crash mid-transaction leaves no part of it.
//
// Idempotence. A batch is identified by (session, seq): sending a batch
// that is already stored stores nothing and reports a duplicate, so a
// client that resends after a lost acknowledgement loses and doubles
// nothing. Batches must come in order: seq 1 first, then each one more than
// the last stored (a gap is refused, so a log never has a hole).
//
// Thread safety: every method may be called from several threads at once
// (one connection, one mutex). Several processes may read while one writes
// (WAL); two writing processes wait for each other up to 5 s.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mannequin/study/events.h"
#include "mannequin/study/session.h"

namespace mannequin::study {

class StudyStore {
 public:
  // Opens (create_if_missing: or creates) the database at `path` and sets up
  // its tables. Throws InputError if the file cannot be opened or created,
  // is not a study database, or was written by a newer schema.
  explicit StudyStore(const std::string& path, bool create_if_missing = true);
  ~StudyStore();
  StudyStore(const StudyStore&) = delete;
  StudyStore& operator=(const StudyStore&) = delete;

  // Stores a new session with its reference pose JSON; returns its id (1, 2, ...).
  std::int64_t createSession(const NewSession& session, const nlohmann::json& reference_pose);

  std::optional<Session> session(std::int64_t id) const;
  std::vector<Session> sessions() const;  // by id

  // Stores a batch of events in one transaction. Returns true if it was
  // stored, false if the same batch was stored before (nothing changes).
  // Throws StudyError: kNotFound (no such session), kConflict (the session
  // is finished, or a batch with this seq was stored with other events),
  // kBadInput (seq < 1, or a gap: seq is more than one past the last).
  bool appendBatch(std::int64_t session, const EventBatch& batch);

  // A session's events in the order they were recorded (seq, then index).
  std::vector<StoredEvent> events(std::int64_t session) const;

  // Marks the session finished with its final pose and the metrics that
  // `metrics` computes from the session and its events, all in one
  // transaction (no batch slips in between). Returns the metrics. Throws
  // StudyError kNotFound or kConflict (already finished).
  using MetricsFunction = std::function<nlohmann::json(const Session&, const std::vector<StoredEvent>&)>;
  nlohmann::json finishSession(std::int64_t id, const nlohmann::json& final_pose, const MetricsFunction& metrics);

  const std::string& path() const;
  // The connection's settings, for tests: "wal" and 2 (FULL).
  std::string journalMode() const;
  int synchronousLevel() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mannequin::study
