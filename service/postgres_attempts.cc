// The PostgreSQL store's attempts, retention, counts and health (postgres_store.h).
#include <glog/logging.h>
#include <libpq-fe.h>

#include <algorithm>
#include <cstdlib>

#include "service/postgres_sql.h"
#include "service/postgres_store.h"
#include "service/store_sql.h"

namespace ironfit {

using namespace postgres_sql;  // NOLINT: the store's own plumbing (postgres_sql.h).

Status PostgresStore::InsertAttempt(bool keep_samples, StoredAttempt* attempt) {
  CHECK(attempt != nullptr);
  std::string compressed;
  if (keep_samples) {
    const Status status = store_sql::Deflate(path_, attempt->samples_csv, &compressed);
    if (!status.ok()) return status;
  }
  Lease lease(this);
  if (!lease.status().ok()) return lease.status();
  if (attempt->created_at.empty()) {
    attempt->created_at = store_sql::FormatUtcMs(store_sql::NowUnixMs());
  }
  Params params;
  params.Text(attempt->device)
      .Text(attempt->created_at)
      .Int4(attempt->http_status)
      .Text(attempt->reason)
      .Text(attempt->query_json);
  if (keep_samples) {
    params.Bytes(compressed);
  } else {
    params.Null(kByteaOid);
  }
  params.Int8(static_cast<int64_t>(attempt->samples_csv.size()));
  // In a transaction of its own, begun on a connection known to work (Lease::First), so that a
  // dead connection is replaced without the risk of storing the attempt twice.
  Status status = lease.First(
      [&](PGconn* conn) { return Run(conn, path_, "start storing the attempt", "BEGIN"); });
  Result result;
  if (status.ok()) {
    status = Run(lease.get(), path_, "store the attempt",
                 "INSERT INTO attempts(device, created_at, http_status, reason, query, samples, "
                 "samples_bytes) VALUES($1, $2, $3, $4, $5, $6, $7) RETURNING id",
                 params, &result);
  }
  if (status.ok()) status = Run(lease.get(), path_, "commit the attempt", "COMMIT");
  // A failure leaves the transaction open: the lease's release rolls it back.
  if (!status.ok()) return status;
  attempt->id = Int8At(result.get(), 0, 0);
  attempt->samples_kept = keep_samples;
  attempt->samples_bytes = static_cast<int64_t>(attempt->samples_csv.size());
  return Status::Ok();
}

Status PostgresStore::Attempts(const std::string& device, std::size_t limit,
                               std::vector<StoredAttempt>* out) {
  CHECK(out != nullptr);
  out->clear();
  Lease lease(this);
  if (!lease.status().ok()) return lease.status();
  Params params;
  params.Text(device).Limit(limit);
  Result result;
  // Newest first so that LIMIT keeps the newest; reversed below.
  const Status status = lease.First([&](PGconn* conn) {
    return Run(conn, path_, "read attempts",
               "SELECT id, device, created_at, http_status::bigint, reason, query, samples_bytes, "
               "samples IS NOT NULL FROM attempts WHERE device = $1 ORDER BY id DESC LIMIT $2",
               params, &result);
  });
  if (!status.ok()) return status;
  const PGresult* rows = result.get();
  for (int row = 0; row < PQntuples(rows); ++row) {
    StoredAttempt attempt;
    attempt.id = Int8At(rows, row, 0);
    attempt.device = TextAt(rows, row, 1);
    attempt.created_at = TextAt(rows, row, 2);
    attempt.http_status = static_cast<int>(Int8At(rows, row, 3));
    attempt.reason = TextAt(rows, row, 4);
    attempt.query_json = TextAt(rows, row, 5);
    attempt.samples_bytes = Int8At(rows, row, 6);
    attempt.samples_kept = BoolAt(rows, row, 7);
    out->push_back(std::move(attempt));
  }
  std::reverse(out->begin(), out->end());
  return Status::Ok();
}

Status PostgresStore::Prune(const std::string& before, int64_t* calibrations_deleted,
                            int64_t* attempts_deleted) {
  CHECK(calibrations_deleted != nullptr && attempts_deleted != nullptr);
  *calibrations_deleted = *attempts_deleted = 0;
  Lease lease(this);
  if (!lease.status().ok()) return lease.status();
  Status status = lease.First(
      [&](PGconn* conn) { return Run(conn, path_, "start the retention's deletes", "BEGIN"); });
  PGconn* conn = lease.get();
  int64_t* counts[] = {calibrations_deleted, attempts_deleted};
  const char* sql[] = {"DELETE FROM calibrations WHERE created_at < $1",
                       "DELETE FROM attempts WHERE created_at < $1"};
  for (int table = 0; table < 2 && status.ok(); ++table) {
    Result result;
    status = Run(conn, path_, "delete old rows", sql[table], Params().Text(before), &result);
    if (status.ok()) *counts[table] = std::atoll(PQcmdTuples(result.get()));
  }
  if (status.ok()) status = Run(conn, path_, "commit the retention's deletes", "COMMIT");
  // A failure leaves the transaction open: the lease's release rolls it back.
  if (!status.ok()) *calibrations_deleted = *attempts_deleted = 0;
  return status;
}

Status PostgresStore::Count(int64_t* count) {
  CHECK(count != nullptr);
  Lease lease(this);
  if (!lease.status().ok()) return lease.status();
  Result result;
  const Status status = lease.First([&](PGconn* conn) {
    return Run(conn, path_, "count the calibrations", "SELECT count(*) FROM calibrations", Params(),
               &result);
  });
  if (status.ok()) *count = Int8At(result.get(), 0, 0);
  return status;
}

Status PostgresStore::IntegrityCheck(std::string* result) {
  CHECK(result != nullptr);
  result->clear();
  Lease lease(this);
  if (!lease.status().ok()) return lease.status();
  // PostgreSQL checks its own pages (and amcheck is the tool for that); what is ours to check
  // is the store's contract over every row.
  Result found;
  const Status status = lease.First([&](PGconn* conn) {
    return Run(
        conn, path_, "check the calibrations",
        "SELECT count(*) FILTER (WHERE created_at < previous), "
        "count(*) FILTER (WHERE samples_encoding <> 'zlib') FROM "
        "(SELECT created_at, samples_encoding, lag(created_at) OVER (ORDER BY id) AS previous "
        "FROM calibrations) AS rows",
        Params(), &found);
  });
  if (!status.ok()) return status;
  const int64_t backwards = Int8At(found.get(), 0, 0);
  const int64_t unknown = Int8At(found.get(), 0, 1);
  if (backwards > 0) {
    result->append(std::to_string(backwards) +
                   " calibration(s) with a created_at earlier than the id before");
  }
  if (unknown > 0) {
    if (!result->empty()) result->push_back('\n');
    result->append(std::to_string(unknown) + " calibration(s) with samples in an unknown encoding");
  }
  if (result->empty()) *result = "ok";
  return Status::Ok();
}

StoreHealth PostgresStore::Health() {
  StoreHealth health;
  Lease lease(this);
  Status status = lease.status();
  Result result;
  if (status.ok()) {
    status = lease.First([&](PGconn* conn) {
      return Run(conn, path_, "read the store's state",
                 "SELECT (SELECT count(*) FROM calibrations), "
                 "(SELECT max(version)::bigint FROM ironfit_schema), pg_is_in_recovery(), "
                 "current_setting('transaction_read_only')",
                 Params(), &result);
    });
  }
  if (!status.ok()) {
    health.state = "unavailable";
    health.message = status.message();
    return health;
  }
  health.calibrations = Int8At(result.get(), 0, 0);
  const int64_t version = Int8At(result.get(), 0, 1);
  const bool standby = BoolAt(result.get(), 0, 2);
  const bool read_only = TextAt(result.get(), 0, 3) == "on";
  std::string last_write_error;
  {
    std::lock_guard<std::mutex> lock(write_error_mutex_);
    last_write_error = last_write_error_;
  }
  if (version != schema_version_) {
    // Another replica, of another ironfit, migrated the database since this one opened it.
    health.state = "unavailable";
    health.message = path_ + ": the schema is now version " + std::to_string(version) +
                     ", not the " + std::to_string(schema_version_) +
                     " this server opened; restart it with the ironfit that migrated it";
  } else if (standby || read_only) {
    health.state = "read_only";
    health.message = path_ + (standby ? ": the server is a read-only standby"
                                      : ": the server's transactions are read-only");
  } else if (!last_write_error.empty()) {
    health.state = "write_failed";
    health.message = "the last commit failed: " + last_write_error;
  } else {
    health.ok = true;
    health.state = "ok";
  }
  return health;
}

}  // namespace ironfit
