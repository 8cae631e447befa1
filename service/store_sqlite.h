// The SQLite store (service/calibration_store.h): one file, one connection behind a mutex, the
// files under it watched (store_health.cc), its log checkpointed beside (wal_checkpointer.h).
// Private to service/: CalibrationStore::Open makes it for a path that is not a PostgreSQL URI.
#ifndef IRONFIT_SERVICE_STORE_SQLITE_H_
#define IRONFIT_SERVICE_STORE_SQLITE_H_

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "service/calibration_store.h"
#include "service/wal_checkpointer.h"

struct sqlite3;
struct sqlite3_stmt;

namespace ironfit {

class SqliteStore final : public CalibrationStore {
 public:
  // CalibrationStore::Open for a file path (calibration_store.h says what it refuses).
  static Status Open(const std::string& path, std::unique_ptr<CalibrationStore>* store);
  ~SqliteStore() override;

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
  Status IntegrityCheck(std::string* result) override;
  StoreHealth Health() override;

 private:
  // A file the store has open, as the path named it at Open.
  struct FileIdentity {
    std::string path;
    uint64_t device = 0;
    uint64_t inode = 0;
  };

  SqliteStore(std::string path, sqlite3* db) : CalibrationStore(std::move(path)), db_(db) {}
  void CommitBatch(const std::vector<PendingInsert*>& batch) override;
  // store_health.cc. RecordFiles: after Open, the identities to compare with. CheckFilesLocked
  // (mutex_ held): Unavailable when a file was deleted or replaced, or the store failed before.
  void RecordFiles();
  Status CheckFilesLocked();

  std::mutex mutex_;   // Guards db_: the connection is opened without SQLite's own mutex.
  sqlite3* const db_;  // Owned; closed by the destructor.
  std::vector<FileIdentity> files_;  // The database, its -wal and -shm; set by Open.
  std::string broken_;               // Guarded by mutex_: why every call now fails, for good.
  std::string broken_state_;         // Guarded by mutex_: Health's state for broken_.
  std::string last_write_error_;     // Guarded by mutex_: the last commit's failure, if any.
  int shm_faults_at_open_ = 0;
  // CommitBatch's four statements, prepared at its first commit and kept (guarded by mutex_):
  // preparing them for every batch cost 1.4 % of the service's CPU (3 % of its requests/s,
  // measured alternately). Finalized before db_ closes.
  struct CommitStatements {
    sqlite3_stmt* begin = nullptr;
    sqlite3_stmt* last_created_at = nullptr;
    sqlite3_stmt* insert = nullptr;
    sqlite3_stmt* commit = nullptr;
  };
  CommitStatements commit_statements_;
  // Set by Open once the schema is current; ended before db_ closes.
  std::unique_ptr<WalCheckpointer> checkpointer_;
};

}  // namespace ironfit

#endif  // IRONFIT_SERVICE_STORE_SQLITE_H_
