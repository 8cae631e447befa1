// The storage of `ironfit serve`: every calibration answered to a station, in one SQLite file.
//
// A row keeps what is needed to answer again and to recompute: the request's parameters and
// samples (zlib-compressed), the calibration JSON and the firmware header that were answered.
// The file is in WAL mode with synchronous=FULL, so a calibration whose Insert returned Ok
// survives a crash or a power loss. The schema carries its version in PRAGMA user_version and
// is migrated on Open one step at a time, each step in its own transaction, so that a crash
// mid-migration leaves the previous version intact; a file written by a newer ironfit is
// refused rather than misread.
//
// Thread safety: one store may be used from many threads. It has one SQLite connection and a
// mutex around every use of it, which costs nothing that matters: SQLite serializes writes
// anyway, and reads are short.
//
// Errors: Open returns BadInput (the database named on the command line cannot be used); once
// open, a failure of the storage (disk full, I/O error, a lock held too long, a corrupt row) is
// Unavailable, worth retrying or reporting as a server fault. Messages name the database file.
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

struct sqlite3;

namespace ironfit {

struct StoredCalibration {
  int64_t id = 0;      // Assigned by Insert.
  std::string device;  // Serial number as given by the station.
  // UTC, ISO 8601 with milliseconds: "2026-12-14T23:17:00.123Z"; Insert fills it when empty.
  std::string created_at;
  std::string verdict;               // "pass" or "fail".
  std::string parameters_json;       // The request's parameters (a JSON object), to recompute.
  std::string calibration_json;      // The calibration JSON answered to the station (text).
  std::string header;                // The C header for firmware; empty when the sensor has none.
  std::string samples_csv;           // The samples as received (the request body), uncompressed.
  int64_t samples_bytes = 0;         // Size of samples_csv; filled by Insert and by reads.
  int64_t samples_stored_bytes = 0;  // Size on disk after compression; filled by Insert and reads.
};

class CalibrationStore {
 public:
  // Opens (creating if missing) the SQLite database at `path`: WAL journal, synchronous=FULL,
  // busy timeout, foreign keys; creates or migrates the schema to the current version.
  // BadInput when the file cannot be opened or created, is read-only, is not an SQLite database
  // (left untouched), is another program's database, cannot use WAL (e.g. on a network
  // filesystem), or has a schema version newer than this program knows (left untouched).
  static Status Open(const std::string& path, std::unique_ptr<CalibrationStore>* store);
  ~CalibrationStore();

  CalibrationStore(const CalibrationStore&) = delete;
  CalibrationStore& operator=(const CalibrationStore&) = delete;

  // Stores one calibration; on Ok it is committed and durable, and
  // calibration->id, created_at (if empty), samples_bytes, samples_stored_bytes are filled.
  // BadInput for a verdict other than "pass" or "fail".
  Status Insert(StoredCalibration* calibration);
  // The latest (highest id) calibration of a device; *found = false when it has none.
  // with_samples: also decompress samples_csv (otherwise it is left empty; sizes are filled).
  Status Latest(const std::string& device, bool with_samples, StoredCalibration* out, bool* found);
  // The `limit` newest calibrations of a device (limit 0 = all), oldest first, without
  // samples_csv (sizes filled).
  Status History(const std::string& device, std::size_t limit, std::vector<StoredCalibration>* out);
  Status Get(int64_t id, bool with_samples, StoredCalibration* out, bool* found);
  // How many calibrations are stored (for /metrics and tests).
  Status Count(int64_t* count);
  // PRAGMA integrity_check (the full one, which reads every page): *result is "ok" when the
  // database is sound, otherwise SQLite's findings, one a line.
  Status IntegrityCheck(std::string* result);

  int schema_version() const { return schema_version_; }  // After Open: the current version.
  const std::string& path() const { return path_; }
  static int CurrentSchemaVersion();

 private:
  // An Insert waiting for its group commit (see Insert).
  struct PendingInsert {
    StoredCalibration* calibration = nullptr;
    std::string compressed;
    std::string created_at;
    Status status;
    bool done = false;
  };

  CalibrationStore(std::string path, sqlite3* db) : path_(std::move(path)), db_(db) {}
  void CommitBatch(const std::vector<PendingInsert*>& batch);

  const std::string path_;
  std::mutex mutex_;   // Guards db_: the connection is opened without SQLite's own mutex.
  sqlite3* const db_;  // Owned; closed by the destructor.
  int schema_version_ = 0;

  std::mutex queue_mutex_;  // Guards queue_, committing_ and each PendingInsert::done.
  std::condition_variable queue_done_;
  std::vector<PendingInsert*> queue_;
  bool committing_ = false;
};

}  // namespace ironfit

#endif  // IRONFIT_SERVICE_CALIBRATION_STORE_H_
