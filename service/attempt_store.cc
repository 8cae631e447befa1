// The store's attempts (refused POSTs) and its retention (service/calibration_store.h).
#include <glog/logging.h>

#include <algorithm>
#include <limits>

#include "service/store_sql.h"
#include "service/store_sqlite.h"

namespace ironfit {

using namespace store_sql;  // NOLINT: the store's own plumbing (store_sql.h).

std::string CalibrationStore::FormatTime(int64_t unix_ms) { return FormatUtcMs(unix_ms); }
int64_t CalibrationStore::NowMs() { return NowUnixMs(); }

Status SqliteStore::InsertAttempt(bool keep_samples, StoredAttempt* attempt) {
  CHECK(attempt != nullptr);
  std::string compressed;
  if (keep_samples) {
    const Status status = Deflate(path_, attempt->samples_csv, &compressed);
    if (!status.ok()) return status;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  Status status = CheckFilesLocked();
  if (!status.ok()) return status;
  if (attempt->created_at.empty()) attempt->created_at = FormatUtcMs(NowUnixMs());
  Statement stmt;
  status = Prepare(db_, path_,
                   "INSERT INTO attempts(device, created_at, http_status, reason, query, "
                   "samples, samples_bytes) VALUES(?1, ?2, ?3, ?4, ?5, ?6, ?7)",
                   &stmt);
  if (!status.ok()) return status;
  sqlite3_stmt* s = stmt.get();
  int rc = BindText(s, 1, attempt->device);
  if (rc == SQLITE_OK) rc = BindText(s, 2, attempt->created_at);
  if (rc == SQLITE_OK) rc = sqlite3_bind_int(s, 3, attempt->http_status);
  if (rc == SQLITE_OK) rc = BindText(s, 4, attempt->reason);
  if (rc == SQLITE_OK) rc = BindText(s, 5, attempt->query_json);
  if (rc == SQLITE_OK) {
    rc = keep_samples
             ? sqlite3_bind_blob64(s, 6, compressed.data(), compressed.size(), SQLITE_STATIC)
             : sqlite3_bind_null(s, 6);
  }
  if (rc == SQLITE_OK) {
    rc = sqlite3_bind_int64(s, 7, static_cast<sqlite3_int64>(attempt->samples_csv.size()));
  }
  // One statement in autocommit: its own transaction, durable (synchronous=FULL) on return.
  if (rc == SQLITE_OK) rc = sqlite3_step(s);
  if (rc != SQLITE_DONE) return Failure(db_, path_, "store the attempt", rc);
  attempt->id = sqlite3_last_insert_rowid(db_);
  attempt->samples_kept = keep_samples;
  attempt->samples_bytes = static_cast<int64_t>(attempt->samples_csv.size());
  return CheckFilesLocked();
}

Status SqliteStore::Attempts(const std::string& device, std::size_t limit,
                             std::vector<StoredAttempt>* out) {
  CHECK(out != nullptr);
  out->clear();
  const int64_t sql_limit = SqlLimit(limit);
  std::lock_guard<std::mutex> lock(mutex_);
  Status status = CheckFilesLocked();
  if (!status.ok()) return status;
  Statement stmt;
  // Newest first so that LIMIT keeps the newest; reversed below.
  status = Prepare(db_, path_,
                   "SELECT id, device, created_at, http_status, reason, query, samples_bytes, "
                   "samples IS NOT NULL FROM attempts WHERE device = ?1 ORDER BY id DESC LIMIT ?2",
                   &stmt);
  if (!status.ok()) return status;
  int rc = BindText(stmt.get(), 1, device);
  if (rc == SQLITE_OK) rc = sqlite3_bind_int64(stmt.get(), 2, sql_limit);
  if (rc != SQLITE_OK) return Failure(db_, path_, "look the device's attempts up", rc);
  for (;;) {
    rc = sqlite3_step(stmt.get());
    if (rc == SQLITE_DONE) break;
    if (rc != SQLITE_ROW) {
      out->clear();
      return Failure(db_, path_, "read attempts", rc);
    }
    StoredAttempt row;
    row.id = sqlite3_column_int64(stmt.get(), 0);
    row.device = ColumnText(stmt.get(), 1);
    row.created_at = ColumnText(stmt.get(), 2);
    row.http_status = sqlite3_column_int(stmt.get(), 3);
    row.reason = ColumnText(stmt.get(), 4);
    row.query_json = ColumnText(stmt.get(), 5);
    row.samples_bytes = sqlite3_column_int64(stmt.get(), 6);
    row.samples_kept = sqlite3_column_int(stmt.get(), 7) != 0;
    out->push_back(std::move(row));
  }
  std::reverse(out->begin(), out->end());
  return Status::Ok();
}

Status SqliteStore::Prune(const std::string& before, int64_t* calibrations_deleted,
                          int64_t* attempts_deleted) {
  CHECK(calibrations_deleted != nullptr && attempts_deleted != nullptr);
  *calibrations_deleted = *attempts_deleted = 0;
  std::lock_guard<std::mutex> lock(mutex_);
  Status status = CheckFilesLocked();
  if (status.ok()) status = Exec(db_, path_, "start the retention's deletes", "BEGIN IMMEDIATE");
  if (!status.ok()) return status;
  int64_t* counts[] = {calibrations_deleted, attempts_deleted};
  const char* sql[] = {"DELETE FROM calibrations WHERE created_at < ?1",
                       "DELETE FROM attempts WHERE created_at < ?1"};
  for (int table = 0; table < 2 && status.ok(); ++table) {
    Statement stmt;
    status = Prepare(db_, path_, sql[table], &stmt);
    if (!status.ok()) break;
    int rc = BindText(stmt.get(), 1, before);
    if (rc == SQLITE_OK) rc = sqlite3_step(stmt.get());
    if (rc != SQLITE_DONE) status = Failure(db_, path_, "delete old rows", rc);
    *counts[table] = sqlite3_changes64(db_);
  }
  if (status.ok()) status = Exec(db_, path_, "commit the retention's deletes", "COMMIT");
  if (!status.ok()) {
    RollbackIfOpen(db_);
    *calibrations_deleted = *attempts_deleted = 0;
  }
  return status;
}

}  // namespace ironfit
