// The libpq plumbing of the PostgreSQL store (postgres_store.h): results that clear themselves,
// parameters sent in binary, errors that name the database. Private to service/: libpq stays
// out of the store's header.
#ifndef IRONFIT_SERVICE_POSTGRES_SQL_H_
#define IRONFIT_SERVICE_POSTGRES_SQL_H_

#include <endian.h>
#include <libpq-fe.h>

#include <cstdint>
#include <cstring>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "common/status.h"
#include "service/store_sql.h"

namespace ironfit {
namespace postgres_sql {

// The schema this build writes, as for SQLite (store_sql.h); Migrate is postgres_schema.cc's.
Status Migrate(PGconn* conn, const std::string& name, int* version);

struct ResultDeleter {
  void operator()(PGresult* result) const { PQclear(result); }
};
using Result = std::unique_ptr<PGresult, ResultDeleter>;

// Type OIDs (pg_type.h is a server header, not in libpq-dev).
constexpr Oid kByteaOid = 17;
constexpr Oid kInt8Oid = 20;
constexpr Oid kInt4Oid = 23;
constexpr Oid kTextOid = 25;

// Parameters for PQexecParams, all in binary: text as its bytes, integers in network order.
// Text and bytes are not copied: the strings must outlive the call.
class Params {
 public:
  Params& Text(const std::string& text) { return Add(text.data(), text.size(), kTextOid); }
  Params& Bytes(const std::string& bytes) { return Add(bytes.data(), bytes.size(), kByteaOid); }
  Params& Int8(int64_t value) {
    const uint64_t big = htobe64(static_cast<uint64_t>(value));
    owned_.emplace_back(reinterpret_cast<const char*>(&big), sizeof(big));
    return Add(owned_.back().data(), sizeof(big), kInt8Oid);
  }
  Params& Int4(int32_t value) {
    const uint32_t big = htobe32(static_cast<uint32_t>(value));
    owned_.emplace_back(reinterpret_cast<const char*>(&big), sizeof(big));
    return Add(owned_.back().data(), sizeof(big), kInt4Oid);
  }
  Params& Null(Oid type) { return Add(nullptr, 0, type); }
  // A LIMIT of `limit` rows, 0 meaning all: LIMIT NULL is PostgreSQL's "no limit".
  Params& Limit(std::size_t limit) {
    const int64_t sql_limit = store_sql::SqlLimit(limit);
    return sql_limit < 0 ? Null(kInt8Oid) : Int8(sql_limit);
  }

  int size() const { return static_cast<int>(values_.size()); }
  const char* const* values() const { return values_.data(); }
  const int* lengths() const { return lengths_.data(); }
  const int* formats() const { return formats_.data(); }
  const Oid* types() const { return types_.data(); }

 private:
  Params& Add(const char* data, std::size_t size, Oid type) {
    values_.push_back(data);
    lengths_.push_back(static_cast<int>(size));
    formats_.push_back(1);
    types_.push_back(type);
    return *this;
  }
  std::vector<const char*> values_;
  std::vector<int> lengths_;
  std::vector<int> formats_;
  std::vector<Oid> types_;
  std::deque<std::string> owned_;  // A deque: growing it moves no string the values point into.
};

// libpq's last error, without its closing newline.
inline std::string ErrorOf(const PGconn* conn, const PGresult* result = nullptr) {
  std::string text = result != nullptr ? PQresultErrorMessage(result) : "";
  if (text.empty() && conn != nullptr) text = PQerrorMessage(conn);
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  if (text.empty()) text = "no answer from the server";
  return text;
}

// Runs one statement (results in binary); every failure is the storage's: Unavailable.
inline Status Run(PGconn* conn, const std::string& name, const std::string& what, const char* sql,
                  const Params& params = Params(), Result* out = nullptr) {
  Result result(PQexecParams(conn, sql, params.size(), params.types(), params.values(),
                             params.lengths(), params.formats(), /*resultFormat=*/1));
  const ExecStatusType status = result ? PQresultStatus(result.get()) : PGRES_FATAL_ERROR;
  if (status != PGRES_COMMAND_OK && status != PGRES_TUPLES_OK) {
    return Status::Unavailable(name + ": cannot " + what + ": " + ErrorOf(conn, result.get()));
  }
  if (out != nullptr) *out = std::move(result);
  return Status::Ok();
}

inline std::string TextAt(const PGresult* result, int row, int column) {
  return std::string(PQgetvalue(result, row, column),
                     static_cast<std::size_t>(PQgetlength(result, row, column)));
}

inline int64_t Int8At(const PGresult* result, int row, int column) {
  uint64_t big = 0;
  if (PQgetlength(result, row, column) != sizeof(big)) return 0;
  std::memcpy(&big, PQgetvalue(result, row, column), sizeof(big));
  return static_cast<int64_t>(be64toh(big));
}

inline bool BoolAt(const PGresult* result, int row, int column) {
  return PQgetlength(result, row, column) == 1 && PQgetvalue(result, row, column)[0] != 0;
}

}  // namespace postgres_sql
}  // namespace ironfit

#endif  // IRONFIT_SERVICE_POSTGRES_SQL_H_
