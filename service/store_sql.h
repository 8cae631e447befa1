// The SQL plumbing the store's files share (calibration_store.cc, store_schema.cc,
// attempt_store.cc): a statement that finalizes itself, errors that name the file, and the
// schema's version and migration. Private to service/: SQLite stays out of the store's header.
#ifndef IRONFIT_SERVICE_STORE_SQL_H_
#define IRONFIT_SERVICE_STORE_SQL_H_

#include <libdeflate.h>
#include <sqlite3.h>
#include <zlib.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "common/status.h"

namespace ironfit {
namespace store_sql {

// The schema this build writes: the last migration's version (store_schema.cc).
constexpr int kCurrentSchemaVersion = 3;

// Takes the schema from *version to kCurrentSchemaVersion one step at a time, each step in its
// own transaction; *version is the version reached, also on failure (store_schema.cc).
Status Migrate(sqlite3* db, const std::string& path, int* version);

class Statement {
 public:
  Statement() = default;
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  sqlite3_stmt* get() const { return stmt_; }
  sqlite3_stmt** out() { return &stmt_; }
  void Finalize() {
    sqlite3_finalize(stmt_);
    stmt_ = nullptr;
  }

 private:
  sqlite3_stmt* stmt_ = nullptr;
};

// SQLite's words for the last error and, when it comes from the system (a missing directory,
// a full disk), the system's too, which say more.
inline std::string Describe(sqlite3* db, int rc) {
  std::string text = db != nullptr ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
  const int primary = rc & 0xff;
  const int system_errno = db != nullptr ? sqlite3_system_errno(db) : 0;
  if ((primary == SQLITE_CANTOPEN || primary == SQLITE_IOERR || primary == SQLITE_FULL) &&
      system_errno != 0) {
    text += std::string(" (") + std::strerror(system_errno) + ")";
  }
  return text;
}

// Every failure once the database is open is the storage's, not the request's.
inline Status Failure(sqlite3* db, const std::string& path, const std::string& what, int rc) {
  return Status::Unavailable(path + ": cannot " + what + ": " + Describe(db, rc));
}

inline Status Prepare(sqlite3* db, const std::string& path, const std::string& sql,
                      Statement* stmt) {
  const int rc = sqlite3_prepare_v2(db, sql.c_str(), -1, stmt->out(), nullptr);
  if (rc != SQLITE_OK) return Failure(db, path, "prepare a query", rc);
  return Status::Ok();
}

// For constant SQL only (schema steps, pragmas, transaction control): nothing from a request.
inline Status Exec(sqlite3* db, const std::string& path, const std::string& what, const char* sql) {
  const int rc = sqlite3_exec(db, sql, nullptr, nullptr, nullptr);
  if (rc != SQLITE_OK) return Failure(db, path, what, rc);
  return Status::Ok();
}

// A row limit as SQL's LIMIT takes it: 0 (all) and a limit beyond int64 are -1, SQLite's "no
// limit".
inline int64_t SqlLimit(std::size_t limit) {
  return limit == 0 || limit > static_cast<std::size_t>(std::numeric_limits<int64_t>::max())
             ? -1
             : static_cast<int64_t>(limit);
}

inline int BindText(sqlite3_stmt* stmt, int index, const std::string& text) {
  // SQLITE_STATIC: the strings outlive the step that reads them.
  return sqlite3_bind_text64(stmt, index, text.data(), text.size(), SQLITE_STATIC, SQLITE_UTF8);
}

inline std::string ColumnText(sqlite3_stmt* stmt, int column) {
  const unsigned char* text = sqlite3_column_text(stmt, column);
  if (text == nullptr) return std::string();
  return std::string(reinterpret_cast<const char*>(text),
                     static_cast<std::size_t>(sqlite3_column_bytes(stmt, column)));
}

// Prepares a constant query (a pragma, a count) and steps to its first row.
inline Status StepToRow(sqlite3* db, const std::string& path, const std::string& what,
                        const char* sql, Statement* stmt, int* rc_out = nullptr) {
  int rc = sqlite3_prepare_v2(db, sql, -1, stmt->out(), nullptr);
  if (rc == SQLITE_OK) rc = sqlite3_step(stmt->get());
  if (rc_out != nullptr) *rc_out = rc;
  if (rc != SQLITE_ROW) return Failure(db, path, what, rc);
  return Status::Ok();
}

inline Status ReadUserVersion(sqlite3* db, const std::string& path, int* rc, int* version) {
  Statement stmt;
  Status status = StepToRow(db, path, "read the schema version", "PRAGMA user_version", &stmt, rc);
  if (status.ok()) *version = sqlite3_column_int(stmt.get(), 0);
  return status;
}

inline void RollbackIfOpen(sqlite3* db) {
  if (sqlite3_get_autocommit(db) == 0) sqlite3_exec(db, "ROLLBACK", nullptr, nullptr, nullptr);
}

// Samples as stored: the zlib format (RFC 1950), written by libdeflate and read by zlib. Why
// libdeflate: at its level 1 a 2,000-sample CSV (25 KB) compresses in 61 µs to 11.2 KB where
// zlib's level 1 took 148 µs for 11.8 KB (a twentieth of a request's CPU); on the bundled
// recordings it is 2× as fast and 5–11 % smaller. Compressors are made once and kept in a
// pool (CompressorPool below): tables allocated and zeroed per call cost page faults.
class Deflater {
 public:
  Deflater() : compressor_(libdeflate_alloc_compressor(kLevel)) {}
  ~Deflater() {
    if (compressor_ != nullptr) libdeflate_free_compressor(compressor_);
  }
  Deflater(const Deflater&) = delete;
  Deflater& operator=(const Deflater&) = delete;

  // False when the compressor could not be made (out of memory).
  bool Compress(const std::string& text, std::string* out) {
    // Out of memory once, not for good.
    if (compressor_ == nullptr) compressor_ = libdeflate_alloc_compressor(kLevel);
    if (compressor_ == nullptr) return false;
    out->resize(libdeflate_zlib_compress_bound(compressor_, text.size()));
    // Within the bound the compression always fits (libdeflate.h).
    out->resize(
        libdeflate_zlib_compress(compressor_, text.data(), text.size(), &(*out)[0], out->size()));
    return !out->empty();
  }

 private:
  static constexpr int kLevel = 1;
  libdeflate_compressor* compressor_;
};

// The compressors of every thread, each lent to one at a time, the last returned lent first.
// Why not one per thread: the service's 32 handler threads each had their own, and whichever
// thread ran a request found its compressor's tables out of the cache (a compression under
// load took twice as long as alone); the most recently used one is still in the core's cache.
class CompressorPool {
 public:
  std::unique_ptr<Deflater> Take() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!idle_.empty()) {
        std::unique_ptr<Deflater> deflater = std::move(idle_.back());
        idle_.pop_back();
        return deflater;
      }
    }
    return std::make_unique<Deflater>();
  }
  void Return(std::unique_ptr<Deflater> deflater) {
    std::lock_guard<std::mutex> lock(mutex_);
    idle_.push_back(std::move(deflater));
  }

 private:
  std::mutex mutex_;
  std::vector<std::unique_ptr<Deflater>> idle_;  // At most one per thread that compressed.
};

inline Status Deflate(const std::string& path, const std::string& text, std::string* out) {
  if (text.size() > std::numeric_limits<uInt>::max() / 2) {  // Inflate reads it with zlib.
    return Status::Unavailable(path + ": cannot compress the samples: too large");
  }
  static CompressorPool* const pool = new CompressorPool;  // Never destroyed: threads outlive.
  std::unique_ptr<Deflater> deflater = pool->Take();
  const bool compressed = deflater->Compress(text, out);
  pool->Return(std::move(deflater));
  if (!compressed) {
    return Status::Unavailable(path + ": cannot compress the samples: out of memory");
  }
  return Status::Ok();
}

// Deflate cannot expand more than this (zlib's FAQ: 1032:1); a stored size beyond it means a
// corrupt row, which must not make us allocate gigabytes before uncompress finds out.
constexpr int64_t kMaxDeflateRatio = 1032;

// The samples of calibration `id` as stored (`size` bytes of zlib) back to the `expected` bytes
// recorded beside them; Unavailable, naming the row, when they do not inflate to exactly that.
inline Status Inflate(const std::string& path, int64_t id, const void* data, int64_t size,
                      int64_t expected, std::string* out) {
  const auto corrupt = [&](const std::string& why) {
    return Status::Unavailable(path + ": calibration " + std::to_string(id) +
                               ": the stored samples are corrupt (" + why + ")");
  };
  if (expected < 0 || expected / kMaxDeflateRatio > size) {
    return corrupt(std::to_string(size) + " compressed bytes cannot make " +
                   std::to_string(expected));
  }
  out->assign(static_cast<std::size_t>(expected), '\0');
  uLongf length = static_cast<uLongf>(expected);
  // A zero-length destination still needs a valid pointer for zlib.
  Bytef dummy = 0;
  Bytef* destination = expected > 0 ? reinterpret_cast<Bytef*>(&(*out)[0]) : &dummy;
  const int rc =
      uncompress(destination, &length, static_cast<const Bytef*>(data), static_cast<uLong>(size));
  if (rc != Z_OK) {
    out->clear();
    return corrupt(std::string("zlib: ") +
                   (rc == Z_BUF_ERROR ? "longer than recorded" : zError(rc)));
  }
  if (static_cast<int64_t>(length) != expected) {
    out->clear();
    return corrupt(std::to_string(length) + " bytes instead of " + std::to_string(expected));
  }
  return Status::Ok();
}

inline int64_t NowUnixMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// The stored form of a time: UTC, ISO 8601 with milliseconds, "2026-12-14T23:17:00.123Z"; as
// text of one width, it sorts as the times do.
inline std::string FormatUtcMs(int64_t unix_ms) {
  const std::time_t seconds = static_cast<std::time_t>(unix_ms / 1000);
  std::tm tm{};
  gmtime_r(&seconds, &tm);
  char date[32];
  std::strftime(date, sizeof(date), "%Y-%m-%dT%H:%M:%S", &tm);
  char text[48];
  std::snprintf(text, sizeof(text), "%s.%03dZ", date, static_cast<int>(unix_ms % 1000));
  return text;
}

}  // namespace store_sql
}  // namespace ironfit

#endif  // IRONFIT_SERVICE_STORE_SQL_H_
