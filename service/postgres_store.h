// The PostgreSQL store (service/calibration_store.h): many `ironfit serve` replicas on one
// database, one history. CalibrationStore::Open makes it for a postgresql:// or postgres://
// URI (any libpq URI; its password never appears in a message or the log).
//
// What is consistent across replicas, and how:
// - Ids: one identity column (a sequence), unique across every replica.
// - Order: a sequence hands out ids as transactions ask, not as they commit, so two replicas
//   could commit ids 8 and 7 in that order, and a reader between the commits would see 8
//   without 7: "latest" would go back when 7 appeared. Every calibration insert therefore takes
//   one transaction-scoped advisory lock (pg_advisory_xact_lock) before its ids are drawn and
//   holds it to the commit. Ids are then committed in their order: whoever sees id N sees every
//   committed id below it, so Latest (highest id of a device) never goes back, a device's
//   history is in id order, and concurrent posts for one device through different replicas are
//   all kept, one after another. created_at is taken under the same lock as
//   max(now, the last row's created_at), so it never goes back as ids go forwards, even between
//   replicas whose clocks differ. The lock serializes commits, not fits; each replica's group
//   commit (calibration_store.h) puts everything waiting into the one transaction, so the
//   commits per second (one WAL flush each) bound the batches, not the calibrations.
// - Durability: the session runs with synchronous_commit = on, and Insert returns Ok only once
//   COMMIT has returned: a 201 is never answered for a row the server could lose.
// - Failures: a lost connection, a server that is down or refuses, a statement past its
//   timeout: Unavailable (503), never a crash. A connection that broke is dropped and a new one
//   opened at the next call, so the store recovers by itself when the server is back. A COMMIT
//   whose answer is lost is Unavailable too: the row may be stored, but it was not confirmed.
// - Schema: the same versions and steps as SQLite's, the version in the table ironfit_schema;
//   each step in its own transaction under another advisory lock, so that replicas starting
//   together migrate once; a newer version is refused (postgres_schema.cc).
//
// Connections: a pool of at most kPoolConnections per process, opened as needed; the group
// commit uses one at a time, the reads and Health the others. One would carry the POSTs as
// well (measured: the same requests/s), but reads would wait behind each commit's WAL flush (a
// history GET under load: 6.6-12 ms at the median with one connection, 2.8-3.4 ms with four).
#ifndef IRONFIT_SERVICE_POSTGRES_STORE_H_
#define IRONFIT_SERVICE_POSTGRES_STORE_H_

#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "service/calibration_store.h"

struct pg_conn;

namespace ironfit {

class PostgresStore final : public CalibrationStore {
 public:
  // Connections kept at most by one process (see the top of this file).
  static constexpr int kPoolConnections = 4;

  // CalibrationStore::Open for a URI. BadInput when the server cannot be reached or refuses
  // us, when the database holds a `calibrations` table that is not ours (no ironfit_schema),
  // or when its schema version is newer than this program knows (left untouched).
  static Status Open(const std::string& uri, std::unique_ptr<CalibrationStore>* store);
  // The URI as messages show it: without the password.
  static std::string WithoutPassword(const std::string& uri);
  ~PostgresStore() override;

  Status Latest(const std::string& device, bool with_samples, StoredCalibration* out,
                bool* found) override;
  Status History(const std::string& device, std::size_t limit,
                 std::vector<StoredCalibration>* out) override;
  Status Get(int64_t id, bool with_samples, StoredCalibration* out, bool* found) override;
  Status InsertAttempt(bool keep_samples, StoredAttempt* attempt) override;
  Status Attempts(const std::string& device, std::size_t limit,
                  std::vector<StoredAttempt>* out) override;
  Status Prune(const std::string& before, int64_t* calibrations_deleted,
               int64_t* attempts_deleted) override;
  Status Count(int64_t* count) override;
  // Reads every calibration in id order: "ok" when no created_at is earlier than the one of
  // the id before it and every row's samples are in a known encoding; otherwise what is not.
  Status IntegrityCheck(std::string* result) override;
  // The server answers (`select` of the count, the schema version, whether it is a read-only
  // standby), the schema is still the version opened, the last commit did not fail. No file or
  // disk checks: the server keeps its own files; free_bytes stays -1.
  StoreHealth Health() override;

 private:
  class Lease;  // A connection taken from the pool for one call (postgres_store.cc).

  PostgresStore(std::string name, std::string uri)
      : CalibrationStore(std::move(name)), uri_(std::move(uri)) {}
  void CommitBatch(const std::vector<PendingInsert*>& batch) override;
  Status Connect(pg_conn** conn);
  Status Acquire(pg_conn** conn);
  void Release(pg_conn* conn);
  static bool Broken(pg_conn* conn);

  const std::string uri_;  // With its password: for libpq only.

  std::mutex pool_mutex_;  // Guards idle_ and open_connections_.
  std::condition_variable pool_free_;
  std::vector<pg_conn*> idle_;
  int open_connections_ = 0;  // Idle and leased.

  std::mutex write_error_mutex_;
  std::string last_write_error_;  // Guarded by write_error_mutex_.
};

// A connection for one call, given back to the pool (or closed, when broken) at the end.
class PostgresStore::Lease {
 public:
  explicit Lease(PostgresStore* store) : store_(store) { status_ = store->Acquire(&conn_); }
  ~Lease() {
    if (conn_ != nullptr) store_->Release(conn_);
  }
  Lease(const Lease&) = delete;
  Lease& operator=(const Lease&) = delete;
  const Status& status() const { return status_; }
  pg_conn* get() const { return conn_; }
  // Runs a call's first statement. When it fails because the connection turns out to be dead
  // (the server restarted, or ended the session, since the connection was last used: what
  // Acquire's check cannot always see yet), it runs once more on a new connection: nothing of
  // the call had reached the server.
  Status First(const std::function<Status(pg_conn*)>& run) {
    Status status = run(conn_);
    if (status.ok() || !store_->Broken(conn_)) return status;
    store_->Release(conn_);
    conn_ = nullptr;
    status_ = store_->Acquire(&conn_);
    return status_.ok() ? run(conn_) : status_;
  }

 private:
  PostgresStore* const store_;
  pg_conn* conn_ = nullptr;
  Status status_;
};

}  // namespace ironfit

#endif  // IRONFIT_SERVICE_POSTGRES_STORE_H_
