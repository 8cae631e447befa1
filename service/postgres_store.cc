// The PostgreSQL store's connections, its inserts and its reads (postgres_store.h); attempts,
// retention and health are in postgres_attempts.cc, the schema in postgres_schema.cc.
#include "service/postgres_store.h"

#include <glog/logging.h>
#include <libpq-fe.h>

#include <algorithm>
#include <chrono>

#include "service/postgres_sql.h"
#include "service/store_sql.h"

namespace ironfit {

using namespace postgres_sql;  // NOLINT: the store's own plumbing (postgres_sql.h).

namespace {

// Taken by every calibration insert, held to its commit (postgres_store.h): ids commit in order.
constexpr int64_t kInsertLockKey = 0x69726f6e66697401;  // "ironfit" 01
// How long a call waits for a free connection before it is Unavailable.
constexpr auto kPoolWait = std::chrono::seconds(10);

// The columns ReadRow expects, in its order; the samples only when they are wanted.
std::string SelectSql(bool with_samples, const char* rest) {
  return std::string(
             "SELECT id, device, created_at, verdict, parameters, calibration, header, "
             "samples_bytes, octet_length(samples)::bigint, samples_encoding") +
         (with_samples ? ", samples" : "") + " FROM calibrations " + rest;
}

Status ReadRow(const PGresult* result, int row, const std::string& name, bool with_samples,
               StoredCalibration* out) {
  out->id = Int8At(result, row, 0);
  out->device = TextAt(result, row, 1);
  out->created_at = TextAt(result, row, 2);
  out->verdict = TextAt(result, row, 3);
  out->parameters_json = TextAt(result, row, 4);
  out->calibration_json = TextAt(result, row, 5);
  out->header = TextAt(result, row, 6);
  out->samples_bytes = Int8At(result, row, 7);
  out->samples_stored_bytes = Int8At(result, row, 8);
  out->samples_csv.clear();
  if (!with_samples) return Status::Ok();
  const std::string encoding = TextAt(result, row, 9);
  if (encoding != "zlib") {
    return Status::Unavailable(name + ": calibration " + std::to_string(out->id) +
                               ": samples in an unknown encoding \"" + encoding +
                               "\" (written by a newer ironfit?)");
  }
  return store_sql::Inflate(name, out->id, PQgetvalue(result, row, 10),
                            PQgetlength(result, row, 10), out->samples_bytes, &out->samples_csv);
}

Status ReadRows(PGconn* conn, const std::string& name, const std::string& sql, const Params& params,
                bool with_samples, std::vector<StoredCalibration>* rows) {
  rows->clear();
  Result result;
  Status status = Run(conn, name, "read calibrations", sql.c_str(), params, &result);
  if (!status.ok()) return status;
  const int count = PQntuples(result.get());
  rows->resize(static_cast<std::size_t>(count));
  for (int row = 0; row < count && status.ok(); ++row) {
    status = ReadRow(result.get(), row, name, with_samples, &(*rows)[row]);
  }
  if (!status.ok()) rows->clear();
  return status;
}

}  // namespace

std::string PostgresStore::WithoutPassword(const std::string& uri) {
  std::string shown = uri;
  const std::size_t scheme = shown.find("://");
  if (scheme != std::string::npos) {
    const std::size_t start = scheme + 3;
    const std::size_t at = shown.find('@', start);
    const std::size_t slash = shown.find('/', start);
    if (at != std::string::npos && (slash == std::string::npos || at < slash)) {
      const std::size_t colon = shown.find(':', start);
      if (colon != std::string::npos && colon < at) shown.erase(colon, at - colon);
    }
  }
  // A password given as a query parameter.
  const std::size_t parameter = shown.find("password=");
  if (parameter != std::string::npos) {
    const std::size_t value = parameter + 9;
    const std::size_t end = shown.find('&', value);
    shown.replace(value, end == std::string::npos ? std::string::npos : end - value, "***");
  }
  return shown;
}

Status PostgresStore::Open(const std::string& uri, std::unique_ptr<CalibrationStore>* store) {
  CHECK(store != nullptr);
  store->reset();
  std::unique_ptr<PostgresStore> opened(new PostgresStore(WithoutPassword(uri), uri));
  PGconn* conn = nullptr;
  Status status = opened->Connect(&conn);
  if (!status.ok()) return Status::BadInput(status.message());
  int version = 0;
  status = Migrate(conn, opened->path_, &version);
  if (!status.ok()) {
    PQfinish(conn);
    return Status::BadInput(status.message());
  }
  opened->schema_version_ = version;
  opened->open_connections_ = 1;
  opened->Release(conn);
  *store = std::move(opened);
  return Status::Ok();
}

PostgresStore::~PostgresStore() {
  std::lock_guard<std::mutex> lock(pool_mutex_);
  // Every call has returned its connection by now (the store outlives its users).
  for (PGconn* conn : idle_) PQfinish(conn);
}

Status PostgresStore::Connect(PGconn** out) {
  *out = nullptr;
  // The URI (dbname, expanded) comes last so that what it says wins over these defaults.
  const char* keys[] = {"connect_timeout", "fallback_application_name", "dbname", nullptr};
  const char* values[] = {"5", "ironfit serve", uri_.c_str(), nullptr};
  PGconn* conn = PQconnectdbParams(keys, values, /*expand_dbname=*/1);
  if (conn == nullptr) return Status::Unavailable(path_ + ": cannot connect: out of memory");
  if (PQstatus(conn) != CONNECTION_OK) {
    const Status failed = Status::Unavailable(path_ + ": cannot connect: " + ErrorOf(conn));
    PQfinish(conn);
    return failed;
  }
  // synchronous_commit on whatever the server's default: a commit that returned is on disk
  // (and on the synchronous standbys, if there are any). A statement that hangs (a lock held
  // by a stuck session) ends as a 503 rather than a request that never returns. A replica that
  // stops mid-transaction (frozen, its host gone) would hold the insert lock from every other
  // replica: the server ends such a session after 5 s idle in a transaction, sooner than the
  // others' statements time out; ours are never idle there for more than a round trip.
  const Status set = Run(conn, path_, "set up the session",
                         "SELECT set_config('synchronous_commit', 'on', false), "
                         "set_config('statement_timeout', '15s', false), "
                         "set_config('idle_in_transaction_session_timeout', '5s', false), "
                         "set_config('client_min_messages', 'warning', false)");
  if (!set.ok()) {
    PQfinish(conn);
    return set;
  }
  *out = conn;
  return Status::Ok();
}

Status PostgresStore::Acquire(PGconn** out) {
  *out = nullptr;
  PGconn* conn = nullptr;
  {
    std::unique_lock<std::mutex> lock(pool_mutex_);
    if (!pool_free_.wait_for(lock, kPoolWait, [&] {
          return !idle_.empty() || open_connections_ < kPoolConnections;
        })) {
      return Status::Unavailable(path_ + ": all " + std::to_string(kPoolConnections) +
                                 " connections to the database stayed busy");
    }
    if (!idle_.empty()) {
      conn = idle_.back();
      idle_.pop_back();
    } else {
      ++open_connections_;  // This slot is ours; Connect fills it below.
    }
  }
  if (conn != nullptr) {
    // A server that restarted or ended our session has closed the socket: reading what waits
    // there (without blocking: libpq's sockets are non-blocking) shows it, and the connection
    // is opened again instead of failing the call.
    if (PQconsumeInput(conn) == 1 && PQstatus(conn) == CONNECTION_OK) {
      *out = conn;
      return Status::Ok();
    }
    LOG(WARNING) << path_ << ": the connection was lost (" << ErrorOf(conn) << "); reconnecting";
    PQfinish(conn);
  }
  const Status connected = Connect(&conn);
  if (!connected.ok()) {
    std::lock_guard<std::mutex> lock(pool_mutex_);
    --open_connections_;
    pool_free_.notify_one();
    return connected;
  }
  *out = conn;
  return Status::Ok();
}

bool PostgresStore::Broken(PGconn* conn) { return PQstatus(conn) != CONNECTION_OK; }

void PostgresStore::Release(PGconn* conn) {
  // A call that failed inside a transaction leaves it open: roll it back, or drop the
  // connection when even that fails.
  if (PQstatus(conn) == CONNECTION_OK && PQtransactionStatus(conn) != PQTRANS_IDLE) {
    Result rolled_back(PQexec(conn, "ROLLBACK"));
  }
  const bool usable = PQstatus(conn) == CONNECTION_OK && PQtransactionStatus(conn) == PQTRANS_IDLE;
  if (!usable) PQfinish(conn);
  std::lock_guard<std::mutex> lock(pool_mutex_);
  if (usable) {
    idle_.push_back(conn);
  } else {
    --open_connections_;
  }
  pool_free_.notify_one();
}

void PostgresStore::CommitBatch(const std::vector<PendingInsert*>& batch) {
  const auto finish = [&](const Status& status) {
    for (PendingInsert* pending : batch) {
      pending->status = status;
      if (!status.ok()) pending->calibration->id = 0;
    }
    std::lock_guard<std::mutex> lock(write_error_mutex_);
    last_write_error_ = status.ok() ? std::string() : status.message();
  };
  Lease lease(this);
  if (!lease.status().ok()) return finish(lease.status());
  Status status = lease.First(
      [&](PGconn* conn) { return Run(conn, path_, "start storing calibrations", "BEGIN"); });
  PGconn* conn = lease.get();
  // Ids drawn and committed under one lock: in order across replicas (postgres_store.h).
  if (status.ok()) {
    status = Run(conn, path_, "wait for the insert lock", "SELECT pg_advisory_xact_lock($1)",
                 Params().Int8(kInsertLockKey));
  }
  std::string last_created_at;
  if (status.ok()) {
    Result last;
    status = Run(conn, path_, "read the last calibration's time",
                 "SELECT created_at FROM calibrations ORDER BY id DESC LIMIT 1", Params(), &last);
    if (status.ok() && PQntuples(last.get()) == 1) last_created_at = TextAt(last.get(), 0, 0);
  }
  for (PendingInsert* pending : batch) {
    if (!status.ok()) break;
    if (pending->created_at.empty()) {
      pending->created_at =
          std::max(store_sql::FormatUtcMs(store_sql::NowUnixMs()), last_created_at);
    }
    last_created_at = std::max(last_created_at, pending->created_at);
    const StoredCalibration& calibration = *pending->calibration;
    Result inserted;
    status = Run(conn, path_, "store the calibration",
                 "INSERT INTO calibrations(device, created_at, verdict, parameters, calibration, "
                 "header, samples, samples_bytes, samples_encoding) "
                 "VALUES($1, $2, $3, $4, $5, $6, $7, $8, 'zlib') RETURNING id",
                 Params()
                     .Text(calibration.device)
                     .Text(pending->created_at)
                     .Text(calibration.verdict)
                     .Text(calibration.parameters_json)
                     .Text(calibration.calibration_json)
                     .Text(calibration.header)
                     .Bytes(pending->compressed)
                     .Int8(static_cast<int64_t>(calibration.samples_csv.size())),
                 &inserted);
    if (status.ok()) pending->calibration->id = Int8At(inserted.get(), 0, 0);
  }
  if (status.ok()) {
    Result committed;
    status = Run(conn, path_, "commit the calibrations", "COMMIT", Params(), &committed);
    // COMMIT of a transaction that failed answers "ROLLBACK", not an error.
    if (status.ok() && std::string(PQcmdStatus(committed.get())) != "COMMIT") {
      status = Status::Unavailable(path_ +
                                   ": cannot commit the calibrations: the server rolled "
                                   "the transaction back");
    }
  }
  finish(status);
  if (status.ok()) VLOG(1) << "committed " << batch.size() << " calibration(s) in one transaction";
}

Status PostgresStore::Latest(const std::string& device, bool with_samples, StoredCalibration* out,
                             bool* found) {
  CHECK(out != nullptr && found != nullptr);
  *found = false;
  Lease lease(this);
  if (!lease.status().ok()) return lease.status();
  std::vector<StoredCalibration> rows;
  const Status status = lease.First([&](PGconn* conn) {
    return ReadRows(conn, path_,
                    SelectSql(with_samples, "WHERE device = $1 ORDER BY id DESC LIMIT 1"),
                    Params().Text(device), with_samples, &rows);
  });
  if (!status.ok()) return status;
  *found = !rows.empty();
  if (*found) *out = std::move(rows.front());
  return Status::Ok();
}

Status PostgresStore::History(const std::string& device, std::size_t limit,
                              std::vector<StoredCalibration>* out) {
  CHECK(out != nullptr);
  out->clear();
  Lease lease(this);
  if (!lease.status().ok()) return lease.status();
  Params params;
  params.Text(device).Limit(limit);
  // Newest first so that LIMIT keeps the newest; reversed below.
  const Status status = lease.First([&](PGconn* conn) {
    return ReadRows(conn, path_, SelectSql(false, "WHERE device = $1 ORDER BY id DESC LIMIT $2"),
                    params, false, out);
  });
  if (!status.ok()) return status;
  std::reverse(out->begin(), out->end());
  return Status::Ok();
}

Status PostgresStore::Get(int64_t id, bool with_samples, StoredCalibration* out, bool* found) {
  CHECK(out != nullptr && found != nullptr);
  *found = false;
  Lease lease(this);
  if (!lease.status().ok()) return lease.status();
  std::vector<StoredCalibration> rows;
  const Status status = lease.First([&](PGconn* conn) {
    return ReadRows(conn, path_, SelectSql(with_samples, "WHERE id = $1"), Params().Int8(id),
                    with_samples, &rows);
  });
  if (!status.ok()) return status;
  *found = !rows.empty();
  if (*found) *out = std::move(rows.front());
  return Status::Ok();
}

}  // namespace ironfit
