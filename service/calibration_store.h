// The storage of `ironfit serve`: every calibration answered to a station, and every POST
// refused with 400 or 422 (an attempt, attempt_store.cc), in one SQLite file or in PostgreSQL
// (postgres_store.h); Prune deletes both by age (--retention_days). The interface names no SQL,
// so that both stores keep the same contract: ids that grow, created_at that never goes back as
// they do, a commit before Ok, and Unavailable, never a wrong answer, when the storage under it
// changed.
//
// A row keeps what is needed to answer again and to recompute: the request's parameters and
// samples (zlib-compressed), the calibration JSON and the firmware header that were answered.
// The file is in WAL mode with synchronous=FULL, so a calibration whose Insert returned Ok
// survives a crash or a power loss. The schema carries its version in PRAGMA user_version and
// is migrated on Open one step at a time, each step in its own transaction, so that a crash
// mid-migration leaves the previous version intact; a file written by a newer ironfit is
// refused rather than misread.
//
// Thread safety: one store may be used from many threads. SQLite: one connection and a mutex
// around every use of it, which costs nothing that matters: SQLite serializes writes anyway,
// and reads are short. PostgreSQL: a small pool of connections (postgres_store.h).
//
// Errors: Open returns BadInput (the database named on the command line cannot be used); once
// open, a failure of the storage (disk full, I/O error, a lock held too long, a corrupt row) is
// Unavailable, worth retrying or reporting as a server fault. Messages name the database file.
//
// The files under the store (store_health.cc): Open records the device and inode of the
// database and of its -wal and -shm files; every call first checks that the paths still name
// those files. A file deleted or replaced behind the store's back (rm, a restore copied over
// it) makes that call and every later one Unavailable, for good: writing on into an unlinked
// inode would answer 201 for calibrations that no restart can find. Health() says the same,
// and also a read-only file, a disk below its free-space floor, or a last write that failed.
#ifndef IRONFIT_SERVICE_CALIBRATION_STORE_H_
#define IRONFIT_SERVICE_CALIBRATION_STORE_H_

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "common/status.h"

namespace ironfit {

// What Health() found: ok, or the first reason the store cannot take a calibration now.
struct StoreHealth {
  bool ok = false;
  // "ok", "deleted", "replaced", "read_only", "disk_full", "write_failed" or "unavailable".
  std::string state;
  std::string message;        // Empty when ok.
  int64_t calibrations = -1;  // Rows stored; -1 when they cannot be counted.
  int64_t free_bytes = -1;    // Free space for the database's directory; -1 when unknown.
};

struct StoredCalibration {
  int64_t id = 0;      // Assigned by Insert.
  std::string device;  // Serial number as given by the station.
  // UTC, ISO 8601 with milliseconds: "2026-12-14T23:17:00.123Z". Insert fills it when empty,
  // inside the write transaction and never earlier than the row before, so that it never goes
  // backwards as ids go forwards.
  std::string created_at;
  std::string verdict;               // "pass" or "fail".
  std::string parameters_json;       // The request's parameters (a JSON object), to recompute.
  std::string calibration_json;      // The calibration JSON answered to the station (text).
  std::string header;                // The C header for firmware; empty when the sensor has none.
  std::string samples_csv;           // The samples as received (the request body), uncompressed.
  int64_t samples_bytes = 0;         // Size of samples_csv; filled by Insert and by reads.
  int64_t samples_stored_bytes = 0;  // Size on disk after compression; filled by Insert and reads.
};

// A POST the service refused with 400 or 422 (attempt_store.cc): why a unit failed.
struct StoredAttempt {
  int64_t id = 0;             // Assigned by InsertAttempt.
  std::string device;         // As for a calibration.
  std::string created_at;     // As for a calibration; InsertAttempt fills it when empty.
  int http_status = 0;        // 400 or 422.
  std::string reason;         // The answer's "error" message.
  std::string query_json;     // The query as sent (a JSON object).
  std::string samples_csv;    // The body, stored only when the server keeps failed samples.
  bool samples_kept = false;  // Whether samples_csv was stored (reads leave it empty).
  int64_t samples_bytes = 0;  // The body's size, kept or not.
};

// The interface of both stores; Open picks one by the name it is given. SqliteStore
// (store_sqlite.h) is the default, for a file path; PostgresStore (postgres_store.h) serves a
// postgresql:// or postgres:// URI, for many `ironfit serve` replicas on one database. Insert's
// group commit is shared (below); each backend commits a batch its own way.
class CalibrationStore {
 public:
  // A path opens (creating if missing) the SQLite database there: WAL journal, synchronous=FULL,
  // busy timeout, foreign keys; creates or migrates the schema to the current version.
  // A missing file is created (and logged) only when no -wal or -shm of that name is left: those
  // alone mean the database was deleted, and an empty one in its place would hide it.
  // BadInput when the file cannot be opened or created, is read-only, is not an SQLite database
  // (left untouched), is another program's database, cannot use WAL (e.g. on a network
  // filesystem), or has a schema version newer than this program knows (left untouched).
  // A postgresql:// or postgres:// URI (any libpq URI) opens a PostgreSQL store instead, with
  // the same schema versions and the same refusals (postgres_store.h).
  static Status Open(const std::string& path, std::unique_ptr<CalibrationStore>* store);
  // Whether Open takes `path` as a PostgreSQL URI.
  static bool IsPostgresUri(const std::string& path);
  virtual ~CalibrationStore() = default;

  CalibrationStore(const CalibrationStore&) = delete;
  CalibrationStore& operator=(const CalibrationStore&) = delete;

  // Stores one calibration; on Ok it is committed and durable, and
  // calibration->id, created_at (if empty), samples_bytes, samples_stored_bytes are filled.
  // BadInput for a verdict other than "pass" or "fail".
  Status Insert(StoredCalibration* calibration);
  // The latest (highest id) calibration of a device; *found = false when it has none.
  // with_samples: also decompress samples_csv (otherwise it is left empty; sizes are filled).
  virtual Status Latest(const std::string& device, bool with_samples, StoredCalibration* out,
                        bool* found) = 0;
  // The `limit` newest calibrations of a device (limit 0 = all), oldest first, without
  // samples_csv (sizes filled).
  virtual Status History(const std::string& device, std::size_t limit,
                         std::vector<StoredCalibration>* out) = 0;
  virtual Status Get(int64_t id, bool with_samples, StoredCalibration* out, bool* found) = 0;
  // Stores a refused request (one transaction; no group commit: refusals are rare). With
  // keep_samples, samples_csv is stored (compressed); otherwise only its size.
  virtual Status InsertAttempt(bool keep_samples, StoredAttempt* attempt) = 0;
  // The `limit` newest attempts of a device (0 = all), oldest first, without samples.
  virtual Status Attempts(const std::string& device, std::size_t limit,
                          std::vector<StoredAttempt>* out) = 0;
  // Deletes the calibrations and attempts created before `before` (a created_at), in one
  // transaction; the ids of what is left are not reused (AUTOINCREMENT, a sequence).
  virtual Status Prune(const std::string& before, int64_t* calibrations_deleted,
                       int64_t* attempts_deleted) = 0;
  // The created_at of `unix_ms` (milliseconds since 1970, UTC), for Prune's cutoff.
  static std::string FormatTime(int64_t unix_ms);
  static int64_t NowMs();
  // How many calibrations are stored (for /metrics and tests).
  virtual Status Count(int64_t* count) = 0;
  // A full check that reads every row: *result is "ok" when the store is sound, otherwise its
  // findings, one a line (SQLite: PRAGMA integrity_check; PostgreSQL: postgres_store.h).
  virtual Status IntegrityCheck(std::string* result) = 0;

  // The store's real state: the files are still those opened, writable, with at least
  // min_free_bytes free, and the last commit did not fail (PostgreSQL: postgres_store.h).
  // Never blocks on the group commit.
  virtual StoreHealth Health() = 0;
  void set_min_free_bytes(int64_t bytes) { min_free_bytes_ = bytes; }

  int schema_version() const { return schema_version_; }  // After Open: the current version.
  // The file's path, or the URI without its password: what the log and messages name.
  const std::string& path() const { return path_; }
  static int CurrentSchemaVersion();

 protected:
  // An Insert waiting for its group commit (see Insert).
  struct PendingInsert {
    StoredCalibration* calibration = nullptr;
    std::string compressed;
    std::string created_at;
    Status status;
    bool done = false;
    std::condition_variable wake;  // Notified when done, or when it is to commit the next batch.
  };

  explicit CalibrationStore(std::string path) : path_(std::move(path)) {}
  // Commits the batch in one transaction and sets each one's status (and on Ok the
  // calibration's id and the created_at it was given). Called by one thread at a time.
  virtual void CommitBatch(const std::vector<PendingInsert*>& batch) = 0;

  const std::string path_;
  int schema_version_ = 0;
  int64_t min_free_bytes_ = 64ll << 20;

 private:
  std::mutex queue_mutex_;  // Guards queue_, committing_ and each PendingInsert::done.
  std::vector<PendingInsert*> queue_;
  bool committing_ = false;
};

}  // namespace ironfit

#endif  // IRONFIT_SERVICE_CALIBRATION_STORE_H_
