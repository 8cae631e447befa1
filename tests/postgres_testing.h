// The PostgreSQL server that tests/postgres_test.sh starts, for the tests that need one
// (postgres_store_test.cc, postgres_replicas_test.cc): its URI comes in
// IRONFIT_TEST_POSTGRES_URI, and each test gets a database of its own, dropped at its end.
// Without the variable those tests are skipped: the script is what runs them (and what fails in
// CI when PostgreSQL is missing).
#ifndef IRONFIT_TESTS_POSTGRES_TESTING_H_
#define IRONFIT_TESTS_POSTGRES_TESTING_H_

#include <gtest/gtest.h>
#include <libpq-fe.h>
#include <unistd.h>

#include <cstdlib>
#include <string>

namespace ironfit {

inline std::string TestPostgresUri() {
  const char* uri = std::getenv("IRONFIT_TEST_POSTGRES_URI");
  return uri != nullptr ? uri : "";
}

// The test's own connection, to build or inspect a database behind the store's back.
class PgAdmin {
 public:
  explicit PgAdmin(const std::string& uri) : conn_(PQconnectdb(uri.c_str())) {
    EXPECT_EQ(PQstatus(conn_), CONNECTION_OK) << uri << ": " << PQerrorMessage(conn_);
    PQclear(PQexec(conn_, "SET client_min_messages = warning"));
  }
  ~PgAdmin() { PQfinish(conn_); }
  PgAdmin(const PgAdmin&) = delete;
  PgAdmin& operator=(const PgAdmin&) = delete;

  void Exec(const std::string& sql) {
    PGresult* result = PQexec(conn_, sql.c_str());
    const ExecStatusType status = PQresultStatus(result);
    EXPECT_TRUE(status == PGRES_COMMAND_OK || status == PGRES_TUPLES_OK)
        << sql << ": " << PQresultErrorMessage(result);
    PQclear(result);
  }
  // The first column of the first row, as text ("" when there is no row or it is NULL).
  std::string Query(const std::string& sql) {
    PGresult* result = PQexec(conn_, sql.c_str());
    EXPECT_EQ(PQresultStatus(result), PGRES_TUPLES_OK)
        << sql << ": " << PQresultErrorMessage(result);
    std::string value;
    if (PQntuples(result) > 0 && !PQgetisnull(result, 0, 0)) value = PQgetvalue(result, 0, 0);
    PQclear(result);
    return value;
  }

 private:
  PGconn* conn_;
};

// `base` with its database replaced by `database`: postgresql://USER@HOST:PORT/DATABASE.
inline std::string UriOfDatabase(const std::string& base, const std::string& database) {
  char* error = nullptr;
  PQconninfoOption* options = PQconninfoParse(base.c_str(), &error);
  EXPECT_NE(options, nullptr) << base << ": " << (error != nullptr ? error : "");
  PQfreemem(error);
  std::string host, port, user;
  for (PQconninfoOption* option = options; option != nullptr && option->keyword != nullptr;
       ++option) {
    const std::string value = option->val != nullptr ? option->val : "";
    const std::string keyword = option->keyword;
    if (keyword == "host") host = value;
    if (keyword == "port") port = value;
    if (keyword == "user") user = value;
  }
  PQconninfoFree(options);
  return "postgresql://" + (user.empty() ? "" : user + "@") + host +
         (port.empty() ? "" : ":" + port) + "/" + database;
}

// A database of the test's own on the script's server, created empty and dropped at the end
// (WITH (FORCE): the servers a test started may still hold connections).
class TestDatabase {
 public:
  TestDatabase() {
    const testing::TestInfo* info = testing::UnitTest::GetInstance()->current_test_info();
    name_ = "t_" + std::string(info->name()).substr(0, 40) + "_" + std::to_string(getpid());
    for (char& c : name_) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    PgAdmin admin(TestPostgresUri());
    admin.Exec("DROP DATABASE IF EXISTS " + name_ + " WITH (FORCE)");
    admin.Exec("CREATE DATABASE " + name_);
    uri_ = UriOfDatabase(TestPostgresUri(), name_);
  }
  ~TestDatabase() {
    PgAdmin admin(TestPostgresUri());
    admin.Exec("DROP DATABASE IF EXISTS " + name_ + " WITH (FORCE)");
  }
  const std::string& uri() const { return uri_; }
  const std::string& name() const { return name_; }

 private:
  std::string name_;
  std::string uri_;
};

#define IRONFIT_SKIP_WITHOUT_POSTGRES()                                                         \
  do {                                                                                          \
    if (::ironfit::TestPostgresUri().empty()) {                                                 \
      GTEST_SKIP() << "IRONFIT_TEST_POSTGRES_URI is not set: tests/postgres_test.sh runs this " \
                      "against a PostgreSQL server it starts";                                  \
    }                                                                                           \
  } while (0)

}  // namespace ironfit

#endif  // IRONFIT_TESTS_POSTGRES_TESTING_H_
