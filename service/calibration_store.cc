#include <glog/logging.h>
#include <sqlite3.h>
#include <sys/stat.h>
#include <zlib.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <exception>
#include <limits>

#include "service/postgres_store.h"
#include "service/store_sql.h"
#include "service/store_sqlite.h"
#include "service/store_vfs.h"

#ifndef IRONFIT_VERSION
#define IRONFIT_VERSION "unknown"
#endif

namespace ironfit {
namespace {

using namespace store_sql;  // NOLINT: the store's own plumbing (store_sql.h).

// Long enough to ride out another process's checkpoint or a burst of writers, short enough that
// a station gets an answer (Unavailable) rather than a hung request when the file stays locked.
constexpr int kBusyTimeoutMs = 5000;

// --- Rows.

// The columns ReadRow expects, in its order; the blob only when it is wanted, since it is by far
// the largest part of a row and length() does not read it.
std::string SelectSql(bool with_samples, const char* rest) {
  return std::string(
             "SELECT id, device, created_at, verdict, parameters, calibration, header, "
             "samples_bytes, length(samples), samples_encoding") +
         (with_samples ? ", samples" : "") + " FROM calibrations " + rest;
}

Status ReadRow(sqlite3_stmt* stmt, const std::string& path, bool with_samples,
               StoredCalibration* row) {
  row->id = sqlite3_column_int64(stmt, 0);
  row->device = ColumnText(stmt, 1);
  row->created_at = ColumnText(stmt, 2);
  row->verdict = ColumnText(stmt, 3);
  row->parameters_json = ColumnText(stmt, 4);
  row->calibration_json = ColumnText(stmt, 5);
  row->header = ColumnText(stmt, 6);
  row->samples_bytes = sqlite3_column_int64(stmt, 7);
  row->samples_stored_bytes = sqlite3_column_int64(stmt, 8);
  row->samples_csv.clear();
  if (!with_samples) return Status::Ok();
  const std::string encoding = ColumnText(stmt, 9);
  if (encoding != "zlib") {
    return Status::Unavailable(path + ": calibration " + std::to_string(row->id) +
                               ": samples in an unknown encoding \"" + encoding +
                               "\" (written by a newer ironfit?)");
  }
  const void* blob = sqlite3_column_blob(stmt, 10);
  const int64_t size = sqlite3_column_bytes(stmt, 10);
  return Inflate(path, row->id, blob, size, row->samples_bytes, &row->samples_csv);
}

// Steps a bound SELECT built by SelectSql to its end.
Status ReadRows(sqlite3* db, const std::string& path, sqlite3_stmt* stmt, bool with_samples,
                std::vector<StoredCalibration>* rows) {
  rows->clear();
  for (;;) {
    const int rc = sqlite3_step(stmt);
    if (rc == SQLITE_DONE) return Status::Ok();
    if (rc != SQLITE_ROW) return Failure(db, path, "read calibrations", rc);
    rows->emplace_back();
    Status status = ReadRow(stmt, path, with_samples, &rows->back());
    if (!status.ok()) return status;
  }
}

// The one row a Get or a Latest asks for.
Status ReadOne(sqlite3* db, const std::string& path, sqlite3_stmt* stmt, bool with_samples,
               StoredCalibration* out, bool* found) {
  std::vector<StoredCalibration> rows;
  Status status = ReadRows(db, path, stmt, with_samples, &rows);
  if (!status.ok()) return status;
  *found = !rows.empty();
  if (*found) *out = std::move(rows.front());
  return Status::Ok();
}

}  // namespace

int CalibrationStore::CurrentSchemaVersion() { return kCurrentSchemaVersion; }

bool CalibrationStore::IsPostgresUri(const std::string& path) {
  return path.rfind("postgresql://", 0) == 0 || path.rfind("postgres://", 0) == 0;
}

Status CalibrationStore::Open(const std::string& path, std::unique_ptr<CalibrationStore>* store) {
  CHECK(store != nullptr);
  if (IsPostgresUri(path)) return PostgresStore::Open(path, store);
  return SqliteStore::Open(path, store);
}

Status SqliteStore::Open(const std::string& path, std::unique_ptr<CalibrationStore>* store) {
  CHECK(store != nullptr);
  store->reset();
  if (path.empty()) return Status::BadInput("no path given for the calibration database");
  struct stat file_stat;
  const bool existed = ::stat(path.c_str(), &file_stat) == 0;
  if (!existed) {
    for (const char* suffix : {"-wal", "-shm"}) {
      if (::stat((path + suffix).c_str(), &file_stat) == 0) {
        return Status::BadInput(path + ": the database is missing but its " + suffix +
                                " file is there: it was deleted or moved; restore it, or remove " +
                                path + "-wal and " + path + "-shm to start an empty one");
      }
    }
  }
  sqlite3* db = nullptr;
  const int open_rc = sqlite3_open_v2(
      path.c_str(), &db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX,
      GuardedVfsName());
  // The store owns the handle from here, even a failed one, which must be closed too.
  std::unique_ptr<SqliteStore> opened(new SqliteStore(path, db));
  if (db == nullptr) {
    return Status::BadInput(path +
                            ": cannot open or create the database: " + sqlite3_errstr(open_rc));
  }
  if (open_rc != SQLITE_OK) {
    return Status::BadInput(path +
                            ": cannot open or create the database: " + Describe(db, open_rc));
  }
  sqlite3_extended_result_codes(db, 1);
  sqlite3_busy_timeout(db, kBusyTimeoutMs);

  // The first read, before anything that writes: a file that is not SQLite fails here, untouched,
  // and so does one from a newer ironfit (switching it to WAL would already change its header).
  int rc = SQLITE_OK;
  int version = 0;
  Status status = ReadUserVersion(db, path, &rc, &version);
  if ((rc & 0xff) == SQLITE_NOTADB) {
    return Status::BadInput(path + ": not an SQLite database (" + sqlite3_errmsg(db) +
                            "); it is left as it is");
  }
  if (!status.ok()) return Status::BadInput(status.message());
  if (version > kCurrentSchemaVersion) {
    return Status::BadInput(path + ": schema version " + std::to_string(version) +
                            " is newer than this ironfit knows (" +
                            std::to_string(kCurrentSchemaVersion) +
                            "): a newer ironfit wrote it; use that version or a new file");
  }
  if (sqlite3_db_readonly(db, "main") == 1) {
    return Status::BadInput(path + ": the database is read-only (no write permission)");
  }
  if (version == 0) {
    // Version 0 is an empty file or someone else's database: only the first is ours to fill.
    Statement stmt;
    status = StepToRow(db, path, "read the schema", "SELECT count(*) FROM sqlite_master", &stmt);
    if (!status.ok()) return Status::BadInput(status.message());
    if (sqlite3_column_int64(stmt.get(), 0) != 0) {
      return Status::BadInput(path + ": an SQLite database without an ironfit schema version " +
                              "(another program's?); it is left as it is");
    }
  }

  std::string mode;
  {
    Statement stmt;
    status =
        StepToRow(db, path, "switch to write-ahead logging", "PRAGMA journal_mode = WAL", &stmt);
    if (!status.ok()) return Status::BadInput(status.message());
    mode = ColumnText(stmt.get(), 0);
  }
  if (mode != "wal") {
    return Status::BadInput(path + ": cannot use write-ahead logging (the journal mode stays \"" +
                            mode + "\"); put the database on a local filesystem");
  }
  // FULL, not WAL's usual NORMAL: NORMAL can lose the last commits on a power loss, and a
  // station has already been told its calibration is stored.
  status = Exec(db, path, "set synchronous=FULL", "PRAGMA synchronous = FULL");
  if (status.ok()) status = Exec(db, path, "enable foreign keys", "PRAGMA foreign_keys = ON");
  if (status.ok()) status = Migrate(db, path, &version);
  if (!status.ok()) return Status::BadInput(status.message());
  opened->schema_version_ = version;
  opened->RecordFiles();
  opened->checkpointer_ = WalCheckpointer::Start(path, GuardedVfsName(), db);
  if (!existed) LOG(WARNING) << path << ": no database there; created a new, empty one";
  *store = std::move(opened);
  return Status::Ok();
}

SqliteStore::~SqliteStore() {
  checkpointer_.reset();  // First: the writer's close checkpoints the rest as the last connection.
  for (sqlite3_stmt* kept : {commit_statements_.begin, commit_statements_.last_created_at,
                             commit_statements_.insert, commit_statements_.commit}) {
    sqlite3_finalize(kept);
  }
  // Every other statement is finalized by its owner, so close cannot be refused for open ones.
  const int rc = sqlite3_close(db_);
  if (rc != SQLITE_OK) LOG(WARNING) << path_ << ": closing the database: " << sqlite3_errstr(rc);
}

Status CalibrationStore::Insert(StoredCalibration* calibration) {
  CHECK(calibration != nullptr);
  if (calibration->verdict != "pass" && calibration->verdict != "fail") {
    return Status::BadInput(path_ + ": cannot store a calibration with verdict \"" +
                            calibration->verdict + "\" (only \"pass\" or \"fail\")");
  }
  PendingInsert pending;
  pending.calibration = calibration;
  const std::string& samples = calibration->samples_csv;
  const Status compressed = Deflate(path_, samples, &pending.compressed);
  if (!compressed.ok()) return compressed;
  pending.created_at = calibration->created_at;  // Filled in the transaction when empty.

  // Group commit: the fsync of a commit costs milliseconds, the insert microseconds. Whoever
  // finds no commit running takes every insert waiting and commits them in one transaction;
  // the others wait for it. Each caller still returns only once its row is durable.
  std::unique_lock<std::mutex> queue_lock(queue_mutex_);
  queue_.push_back(&pending);
  while (!pending.done) {
    if (committing_) {
      pending.wake.wait(queue_lock);
      continue;
    }
    committing_ = true;
    std::vector<PendingInsert*> batch;
    batch.swap(queue_);
    queue_lock.unlock();
    // Whatever happens in the commit, committing_ must be cleared and every waiter woken, or
    // every later Insert would wait for good.
    try {
      CommitBatch(batch);
    } catch (const std::exception& e) {
      for (PendingInsert* failed : batch) {
        failed->status = Status::Unavailable(path_ + ": storing failed: " + e.what());
      }
    } catch (...) {
      for (PendingInsert* failed : batch) {
        failed->status = Status::Unavailable(path_ + ": storing failed");
      }
    }
    queue_lock.lock();
    committing_ = false;
    // Each waiter is woken by its own condition, under the lock (once it sees done it returns,
    // and its condition is gone): those of this batch, and the first of the next, which commits
    // it. Waking every waiter instead cost each commit a context switch per request still queued.
    for (PendingInsert* inserted : batch) {
      inserted->done = true;
      if (inserted != &pending) inserted->wake.notify_one();
    }
    if (!queue_.empty()) queue_.front()->wake.notify_one();
  }
  if (!pending.status.ok()) return pending.status;
  calibration->created_at = pending.created_at;
  calibration->samples_bytes = static_cast<int64_t>(samples.size());
  calibration->samples_stored_bytes = static_cast<int64_t>(pending.compressed.size());
  return Status::Ok();
}

namespace {

// A statement kept for the connection's life: prepared at its first use.
Status PrepareKept(sqlite3* db, const std::string& path, const char* sql, sqlite3_stmt** stmt) {
  if (*stmt != nullptr) return Status::Ok();
  const int rc = sqlite3_prepare_v3(db, sql, -1, SQLITE_PREPARE_PERSISTENT, stmt, nullptr);
  if (rc == SQLITE_OK) return Status::Ok();
  sqlite3_finalize(*stmt);
  *stmt = nullptr;
  return Failure(db, path, "prepare a query", rc);
}

// Steps a kept statement that returns no row (BEGIN, COMMIT) and resets it for the next time.
Status StepKept(sqlite3* db, const std::string& path, const std::string& what, sqlite3_stmt* stmt) {
  const int rc = sqlite3_step(stmt);
  const Status status = rc == SQLITE_DONE ? Status::Ok() : Failure(db, path, what, rc);
  sqlite3_reset(stmt);
  return status;
}

}  // namespace

void SqliteStore::CommitBatch(const std::vector<PendingInsert*>& batch) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto fail_all = [&](const Status& status) {
    for (PendingInsert* pending : batch) pending->status = status;
  };
  Status status = CheckFilesLocked();
  if (!status.ok()) return fail_all(status);
  CommitStatements& kept = commit_statements_;
  status = PrepareKept(db_, path_, "BEGIN IMMEDIATE", &kept.begin);
  if (status.ok()) status = StepKept(db_, path_, "start storing calibrations", kept.begin);
  if (!status.ok()) return fail_all(status);
  // The time is taken under the write lock, and never before the last row's: a row that waited
  // for its batch must not look older than one committed before it.
  std::string last_created_at;
  status = PrepareKept(db_, path_,
                       "SELECT coalesce(max(created_at), '') FROM calibrations "
                       "WHERE id = (SELECT max(id) FROM calibrations)",
                       &kept.last_created_at);
  if (status.ok()) {
    const int rc = sqlite3_step(kept.last_created_at);
    if (rc == SQLITE_ROW) {
      last_created_at = ColumnText(kept.last_created_at, 0);
    } else {
      status = Failure(db_, path_, "read the last calibration's time", rc);
    }
    sqlite3_reset(kept.last_created_at);  // Its read ends here, not at the next batch.
  }
  for (PendingInsert* pending : batch) {
    if (!status.ok()) break;
    if (pending->created_at.empty())
      pending->created_at = std::max(FormatUtcMs(NowUnixMs()), last_created_at);
    last_created_at = std::max(last_created_at, pending->created_at);
  }
  if (status.ok()) {
    status = PrepareKept(db_, path_,
                         "INSERT INTO calibrations(device, created_at, verdict, parameters, "
                         "calibration, header, samples, samples_bytes, samples_encoding) "
                         "VALUES(?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, 'zlib')",
                         &kept.insert);
  }
  for (PendingInsert* pending : batch) {
    if (!status.ok()) break;
    const StoredCalibration& calibration = *pending->calibration;
    sqlite3_stmt* s = kept.insert;
    int rc = BindText(s, 1, calibration.device);
    if (rc == SQLITE_OK) rc = BindText(s, 2, pending->created_at);
    if (rc == SQLITE_OK) rc = BindText(s, 3, calibration.verdict);
    if (rc == SQLITE_OK) rc = BindText(s, 4, calibration.parameters_json);
    if (rc == SQLITE_OK) rc = BindText(s, 5, calibration.calibration_json);
    if (rc == SQLITE_OK) rc = BindText(s, 6, calibration.header);
    if (rc == SQLITE_OK) {
      rc = sqlite3_bind_blob64(s, 7, pending->compressed.data(), pending->compressed.size(),
                               SQLITE_STATIC);
    }
    if (rc == SQLITE_OK) {
      rc = sqlite3_bind_int64(s, 8, static_cast<sqlite3_int64>(calibration.samples_csv.size()));
    }
    if (rc == SQLITE_OK) rc = sqlite3_step(s);
    if (rc != SQLITE_DONE) status = Failure(db_, path_, "store the calibration", rc);
    // Reset, and the bindings cleared: they point into this batch's strings.
    sqlite3_reset(s);
    sqlite3_clear_bindings(s);
    if (!status.ok()) break;
    pending->calibration->id = sqlite3_last_insert_rowid(db_);
  }
  // With synchronous=FULL the commit returns once the log is on disk: then every row of the
  // batch is durable. A failure anywhere rolls the whole batch back; each caller is told.
  if (status.ok()) status = PrepareKept(db_, path_, "COMMIT", &kept.commit);
  if (status.ok()) status = StepKept(db_, path_, "commit the calibrations", kept.commit);
  if (!status.ok()) {
    RollbackIfOpen(db_);
    for (PendingInsert* pending : batch) pending->calibration->id = 0;
    last_write_error_ = status.message();
    return fail_all(status);
  }
  last_write_error_.clear();
  status = CheckFilesLocked();  // A SIGBUS in the commit: stored or not, it is not confirmed.
  if (!status.ok()) return fail_all(status);
  VLOG(1) << "committed " << batch.size() << " calibration(s) in one transaction";
}

Status SqliteStore::Latest(const std::string& device, bool with_samples, StoredCalibration* out,
                           bool* found) {
  CHECK(out != nullptr && found != nullptr);
  *found = false;
  std::lock_guard<std::mutex> lock(mutex_);
  {
    const Status files = CheckFilesLocked();
    if (!files.ok()) return files;
  }
  Statement stmt;
  Status status = Prepare(
      db_, path_, SelectSql(with_samples, "WHERE device = ?1 ORDER BY id DESC LIMIT 1"), &stmt);
  if (!status.ok()) return status;
  const int rc = BindText(stmt.get(), 1, device);
  if (rc != SQLITE_OK) return Failure(db_, path_, "look the device up", rc);
  return ReadOne(db_, path_, stmt.get(), with_samples, out, found);
}

Status SqliteStore::History(const std::string& device, std::size_t limit,
                            std::vector<StoredCalibration>* out) {
  CHECK(out != nullptr);
  out->clear();
  const int64_t sql_limit = SqlLimit(limit);
  std::lock_guard<std::mutex> lock(mutex_);
  {
    const Status files = CheckFilesLocked();
    if (!files.ok()) return files;
  }
  Statement stmt;
  // Newest first so that LIMIT keeps the newest; reversed below.
  Status status =
      Prepare(db_, path_, SelectSql(false, "WHERE device = ?1 ORDER BY id DESC LIMIT ?2"), &stmt);
  if (!status.ok()) return status;
  int rc = BindText(stmt.get(), 1, device);
  if (rc == SQLITE_OK) rc = sqlite3_bind_int64(stmt.get(), 2, sql_limit);
  if (rc != SQLITE_OK) return Failure(db_, path_, "look the device up", rc);
  status = ReadRows(db_, path_, stmt.get(), false, out);
  if (!status.ok()) {
    out->clear();
    return status;
  }
  std::reverse(out->begin(), out->end());
  return Status::Ok();
}

Status SqliteStore::Get(int64_t id, bool with_samples, StoredCalibration* out, bool* found) {
  CHECK(out != nullptr && found != nullptr);
  *found = false;
  std::lock_guard<std::mutex> lock(mutex_);
  {
    const Status files = CheckFilesLocked();
    if (!files.ok()) return files;
  }
  Statement stmt;
  Status status = Prepare(db_, path_, SelectSql(with_samples, "WHERE id = ?1"), &stmt);
  if (!status.ok()) return status;
  const int rc = sqlite3_bind_int64(stmt.get(), 1, id);
  if (rc != SQLITE_OK) return Failure(db_, path_, "look the calibration up", rc);
  return ReadOne(db_, path_, stmt.get(), with_samples, out, found);
}

Status SqliteStore::Count(int64_t* count) {
  CHECK(count != nullptr);
  std::lock_guard<std::mutex> lock(mutex_);
  {
    const Status files = CheckFilesLocked();
    if (!files.ok()) return files;
  }
  Statement stmt;
  Status status =
      StepToRow(db_, path_, "count the calibrations", "SELECT count(*) FROM calibrations", &stmt);
  if (!status.ok()) return status;
  *count = sqlite3_column_int64(stmt.get(), 0);
  return Status::Ok();
}

Status SqliteStore::IntegrityCheck(std::string* result) {
  CHECK(result != nullptr);
  result->clear();
  std::lock_guard<std::mutex> lock(mutex_);
  {
    const Status files = CheckFilesLocked();
    if (!files.ok()) return files;
  }
  Statement stmt;
  Status status = Prepare(db_, path_, "PRAGMA integrity_check", &stmt);
  if (!status.ok()) return status;
  for (;;) {
    const int rc = sqlite3_step(stmt.get());
    if (rc == SQLITE_DONE) return Status::Ok();
    if (rc != SQLITE_ROW) return Failure(db_, path_, "check the database's integrity", rc);
    if (!result->empty()) result->push_back('\n');
    result->append(ColumnText(stmt.get(), 0));
  }
}

}  // namespace ironfit
