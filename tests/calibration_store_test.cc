// The service's storage keeps every field as given, survives a reopen and a process that dies
// without closing, migrates a version-1 file in place, and refuses what it must not touch (a
// text file, another program's database, a newer schema) without changing a byte of it.
// service/calibration_store.h says how.
#include "service/calibration_store.h"

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>
#include <zlib.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <mutex>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "tests/store_testing.h"
#include "tests/testing.h"

namespace ironfit {
namespace {

namespace fs = std::filesystem;

std::string Compress(const std::string& text) {
  uLongf size = compressBound(text.size());
  std::string out(size, '\0');
  EXPECT_EQ(compress2(reinterpret_cast<Bytef*>(&out[0]), &size,
                      reinterpret_cast<const Bytef*>(text.data()), text.size(), 6),
            Z_OK);
  out.resize(size);
  return out;
}

// A connection of the test's own, to build or inspect a file behind the store's back.
class RawDb {
 public:
  explicit RawDb(const std::string& path) {
    EXPECT_EQ(sqlite3_open(path.c_str(), &db_), SQLITE_OK) << path;
  }
  ~RawDb() { sqlite3_close(db_); }

  void Exec(const std::string& sql) {
    char* error = nullptr;
    EXPECT_EQ(sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &error), SQLITE_OK)
        << sql << ": " << (error != nullptr ? error : "");
    sqlite3_free(error);
  }
  // The first column of the first row, as text ("" when there is no row).
  std::string Query(const std::string& sql) {
    sqlite3_stmt* stmt = nullptr;
    EXPECT_EQ(sqlite3_prepare_v2(db_, sql.c_str(), -1, &stmt, nullptr), SQLITE_OK) << sql;
    std::string value;
    if (sqlite3_step(stmt) == SQLITE_ROW && sqlite3_column_text(stmt, 0) != nullptr) {
      value = reinterpret_cast<const char*>(sqlite3_column_text(stmt, 0));
    }
    sqlite3_finalize(stmt);
    return value;
  }
  // Runs sql with ?1 bound to a blob.
  void ExecWithBlob(const std::string& sql, const std::string& blob) {
    sqlite3_stmt* stmt = nullptr;
    ASSERT_EQ(sqlite3_prepare_v2(db_, sql.c_str(), -1, &stmt, nullptr), SQLITE_OK) << sql;
    sqlite3_bind_blob(stmt, 1, blob.data(), static_cast<int>(blob.size()), SQLITE_TRANSIENT);
    EXPECT_EQ(sqlite3_step(stmt), SQLITE_DONE) << sqlite3_errmsg(db_);
    sqlite3_finalize(stmt);
  }

 private:
  sqlite3* db_ = nullptr;
};

// Open refuses `path` with BadInput naming the file, and leaves no store; the message, which is
// printed so that the log shows what a user would read.
std::string ExpectOpenRefused(const std::string& path) {
  std::unique_ptr<CalibrationStore> store;
  const Status status = CalibrationStore::Open(path, &store);
  EXPECT_EQ(status.code(), Status::Code::kBadInput);
  EXPECT_EQ(store, nullptr);
  EXPECT_NE(status.message().find(path), std::string::npos) << status.message();
  std::printf("%s\n", status.message().c_str());
  return status.message();
}

// The store holds `expected` calibrations and SQLite's full integrity check finds it sound.
void ExpectCountAndSound(CalibrationStore* store, int64_t expected) {
  int64_t count = 0;
  ASSERT_TRUE(store->Count(&count).ok());
  EXPECT_EQ(count, expected);
  std::string integrity;
  ASSERT_TRUE(store->IntegrityCheck(&integrity).ok());
  EXPECT_EQ(integrity, "ok");
}

class CalibrationStoreTest : public testing::Test {
 protected:
  void SetUp() override {
    const testing::TestInfo* info = testing::UnitTest::GetInstance()->current_test_info();
    dir_ = (fs::temp_directory_path() /
            ("calibration_store_" + std::string(info->name()) + "_" + std::to_string(getpid())))
               .string();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string PathOf(const std::string& name) const { return dir_ + "/" + name; }

  std::unique_ptr<CalibrationStore> OpenOrDie(const std::string& path) {
    std::unique_ptr<CalibrationStore> store;
    const Status status = CalibrationStore::Open(path, &store);
    EXPECT_TRUE(status.ok()) << status.message();
    return store;
  }

  std::string dir_;
};

TEST_F(CalibrationStoreTest, CreatesDatabaseAtCurrentVersion) {
  const std::string path = PathOf("new.db");
  auto store = OpenOrDie(path);
  ASSERT_NE(store, nullptr);
  EXPECT_EQ(CalibrationStore::CurrentSchemaVersion(), 3);
  EXPECT_EQ(store->schema_version(), 3);
  EXPECT_EQ(store->path(), path);
  int64_t count = -1;
  ASSERT_TRUE(store->Count(&count).ok());
  EXPECT_EQ(count, 0);

  RawDb raw(path);
  EXPECT_EQ(raw.Query("PRAGMA journal_mode"), "wal");
  EXPECT_EQ(raw.Query("PRAGMA user_version"), "3");
  EXPECT_EQ(raw.Query("SELECT value FROM meta WHERE key = 'created_by'"),
            "ironfit " IRONFIT_VERSION);
  EXPECT_EQ(raw.Query("SELECT count(*) FROM sqlite_master WHERE type = 'index' AND "
                      "name = 'calibrations_by_device'"),
            "1");
}

TEST_F(CalibrationStoreTest, UnknownDeviceHasNothing) {
  auto store = OpenOrDie(PathOf("empty.db"));
  ASSERT_NE(store, nullptr);
  StoredCalibration out;
  bool found = true;
  ASSERT_TRUE(store->Latest("NOPE", true, &out, &found).ok());
  EXPECT_FALSE(found);
  found = true;
  ASSERT_TRUE(store->Get(1, true, &out, &found).ok());
  EXPECT_FALSE(found);
  std::vector<StoredCalibration> history(3);
  ASSERT_TRUE(store->History("NOPE", 0, &history).ok());
  EXPECT_TRUE(history.empty());
}

TEST_F(CalibrationStoreTest, RoundTripsEveryField) {
  auto store = OpenOrDie(PathOf("roundtrip.db"));
  ASSERT_NE(store, nullptr);
  ExpectRoundTripsEveryField(store.get());
}

TEST_F(CalibrationStoreTest, FillsCreatedAtAndIdsIncrease) {
  auto store = OpenOrDie(PathOf("ids.db"));
  ASSERT_NE(store, nullptr);
  const std::regex iso8601(R"(^\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\.\d{3}Z$)");
  int64_t previous = 0;
  for (int i = 0; i < 5; ++i) {
    StoredCalibration c = Calibration("SN-7");
    ASSERT_TRUE(store->Insert(&c).ok());
    EXPECT_GT(c.id, previous);
    previous = c.id;
    EXPECT_TRUE(std::regex_match(c.created_at, iso8601)) << c.created_at;
  }
}

TEST_F(CalibrationStoreTest, RejectsUnknownVerdict) {
  auto store = OpenOrDie(PathOf("verdict.db"));
  ASSERT_NE(store, nullptr);
  ExpectUnknownVerdictRefused(store.get());
}

TEST_F(CalibrationStoreTest, HistoryIsOldestFirstAndKeepsTheNewest) {
  auto store = OpenOrDie(PathOf("history.db"));
  ASSERT_NE(store, nullptr);
  ExpectHistoryIsOldestFirstAndKeepsTheNewest(store.get());
}

TEST_F(CalibrationStoreTest, CompressionShrinksRealisticCsv) {
  auto store = OpenOrDie(PathOf("compression.db"));
  ASSERT_NE(store, nullptr);
  StoredCalibration c = Calibration("SN-Z");
  c.samples_csv = RealisticCsv(2000);
  ASSERT_TRUE(store->Insert(&c).ok());
  EXPECT_LT(c.samples_stored_bytes, c.samples_bytes / 2);
  RecordProperty("samples_bytes", std::to_string(c.samples_bytes));
  RecordProperty("samples_stored_bytes", std::to_string(c.samples_stored_bytes));
  std::printf(
      "2000-sample CSV: %lld bytes, stored as %lld (%.1f%%)\n",
      static_cast<long long>(c.samples_bytes), static_cast<long long>(c.samples_stored_bytes),
      100.0 * static_cast<double>(c.samples_stored_bytes) / static_cast<double>(c.samples_bytes));
}

TEST_F(CalibrationStoreTest, SurvivesReopen) {
  const std::string path = PathOf("durable.db");
  std::vector<StoredCalibration> inserted;
  {
    auto store = OpenOrDie(path);
    ASSERT_NE(store, nullptr);
    for (int i = 0; i < 3; ++i) {
      inserted.push_back(Calibration("SN-" + std::to_string(i)));
      ASSERT_TRUE(store->Insert(&inserted.back()).ok());
    }
  }
  auto store = OpenOrDie(path);
  ASSERT_NE(store, nullptr);
  EXPECT_EQ(store->schema_version(), 3);
  ExpectCountAndSound(store.get(), 3);
  for (const StoredCalibration& expected : inserted) {
    StoredCalibration out;
    bool found = false;
    ASSERT_TRUE(store->Latest(expected.device, true, &out, &found).ok());
    ASSERT_TRUE(found);
    ExpectSameFields(out, expected, true);
  }
}

// A committed calibration is in the write-ahead log, not waiting for a close or a checkpoint: a
// process that dies right after Insert loses nothing.
TEST_F(CalibrationStoreTest, SurvivesProcessDeathWithoutClose) {
  const std::string path = PathOf("killed.db");
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    std::unique_ptr<CalibrationStore> store;
    if (!CalibrationStore::Open(path, &store).ok()) _exit(1);
    StoredCalibration c = Calibration("SN-K");
    if (!store->Insert(&c).ok()) _exit(2);
    _exit(0);  // No destructor, no close, no checkpoint.
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 0);
  auto store = OpenOrDie(path);
  ASSERT_NE(store, nullptr);
  ExpectCountAndSound(store.get(), 1);
}

TEST_F(CalibrationStoreTest, ConcurrentInsertsAndReads) {
  auto store = OpenOrDie(PathOf("concurrent.db"));
  ASSERT_NE(store, nullptr);
  constexpr int kThreads = 8;
  constexpr int kPerThread = 50;
  std::mutex mutex;
  std::vector<int64_t> ids;
  std::vector<std::string> failures;
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      const std::string device = "SN-T" + std::to_string(t);
      for (int i = 0; i < kPerThread; ++i) {
        StoredCalibration c = Calibration(device);
        c.samples_csv = RealisticCsv(50 + i);
        Status status = store->Insert(&c);
        StoredCalibration out;
        bool found = false;
        if (status.ok()) status = store->Get(c.id, true, &out, &found);
        if (status.ok() && (!found || out.samples_csv != c.samples_csv)) {
          status = Status::Unavailable("Get does not return what was inserted");
        }
        if (status.ok()) status = store->Latest(device, false, &out, &found);
        if (status.ok() && (!found || out.id != c.id)) {
          status = Status::Unavailable("Latest is not the last insert");
        }
        std::vector<StoredCalibration> history;
        if (status.ok()) status = store->History(device, 0, &history);
        if (status.ok() && history.size() != static_cast<std::size_t>(i + 1)) {
          status = Status::Unavailable("History has " + std::to_string(history.size()));
        }
        std::lock_guard<std::mutex> lock(mutex);
        if (!status.ok()) failures.push_back(status.message());
        ids.push_back(c.id);
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  EXPECT_TRUE(failures.empty()) << failures.size() << " failures, first: " << failures[0];
  int64_t count = 0;
  ASSERT_TRUE(store->Count(&count).ok());
  EXPECT_EQ(count, kThreads * kPerThread);
  EXPECT_EQ(std::set<int64_t>(ids.begin(), ids.end()).size(),
            static_cast<std::size_t>(kThreads * kPerThread));
  std::string integrity;
  ASSERT_TRUE(store->IntegrityCheck(&integrity).ok());
  EXPECT_EQ(integrity, "ok");
}

// Version 1 as the first release wrote it.
void CreateVersion1(const std::string& path, const std::string& samples) {
  RawDb raw(path);
  raw.Exec(
      "CREATE TABLE calibrations(id INTEGER PRIMARY KEY AUTOINCREMENT, device TEXT NOT NULL, "
      "created_at TEXT NOT NULL, verdict TEXT NOT NULL CHECK(verdict IN ('pass','fail')), "
      "parameters TEXT NOT NULL, calibration TEXT NOT NULL, header TEXT NOT NULL DEFAULT '', "
      "samples BLOB NOT NULL, samples_bytes INTEGER NOT NULL)");
  raw.ExecWithBlob(
      "INSERT INTO calibrations(device, created_at, verdict, parameters, calibration, header, "
      "samples, samples_bytes) VALUES('OLD-1', '2025-01-02T03:04:05.678Z', 'pass', '{}', "
      "'{\"offset\":[1,2,3]}', '', ?1, " +
          std::to_string(samples.size()) + ")",
      Compress(samples));
  raw.Exec("PRAGMA user_version = 1");
}

TEST_F(CalibrationStoreTest, MigratesVersion1Database) {
  const std::string path = PathOf("v1.db");
  const std::string samples = RealisticCsv(300);
  CreateVersion1(path, samples);
  {
    RawDb raw(path);
    ASSERT_EQ(raw.Query("PRAGMA user_version"), "1");
  }
  auto store = OpenOrDie(path);
  ASSERT_NE(store, nullptr);
  EXPECT_EQ(store->schema_version(), 3);

  StoredCalibration out;
  bool found = false;
  ASSERT_TRUE(store->Get(1, true, &out, &found).ok());
  ASSERT_TRUE(found);
  EXPECT_EQ(out.device, "OLD-1");
  EXPECT_EQ(out.created_at, "2025-01-02T03:04:05.678Z");
  EXPECT_EQ(out.calibration_json, "{\"offset\":[1,2,3]}");
  EXPECT_TRUE(out.samples_csv == samples);
  EXPECT_EQ(out.samples_bytes, static_cast<int64_t>(samples.size()));
  found = false;
  ASSERT_TRUE(store->Latest("OLD-1", true, &out, &found).ok());
  ASSERT_TRUE(found);
  EXPECT_EQ(out.id, 1);
  EXPECT_TRUE(out.samples_csv == samples);

  // New rows go on after the old one.
  StoredCalibration c = Calibration("OLD-1");
  ASSERT_TRUE(store->Insert(&c).ok());
  EXPECT_EQ(c.id, 2);

  RawDb raw(path);
  EXPECT_EQ(raw.Query("PRAGMA user_version"), "3");
  EXPECT_EQ(raw.Query("SELECT count(*) FROM sqlite_master WHERE type = 'index' AND "
                      "name = 'calibrations_by_device'"),
            "1");
  EXPECT_EQ(raw.Query("SELECT samples_encoding FROM calibrations WHERE id = 1"), "zlib");
  EXPECT_EQ(raw.Query("SELECT value FROM meta WHERE key = 'created_by'"),
            "ironfit " IRONFIT_VERSION);
  EXPECT_EQ(raw.Query("SELECT count(*) FROM attempts"), "0");
}

// Version 2 to 3: the attempts table and the time indexes; the rows stay.
TEST_F(CalibrationStoreTest, MigratesVersion2DatabaseWithAttempts) {
  const std::string path = PathOf("v2.db");
  CreateVersion1(path, "x,y,z\n1,2,3\n");
  {
    RawDb raw(path);
    raw.Exec(
        "CREATE INDEX calibrations_by_device ON calibrations(device, id);"
        "ALTER TABLE calibrations ADD COLUMN samples_encoding TEXT NOT NULL DEFAULT 'zlib';"
        "CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT NOT NULL);"
        "PRAGMA user_version = 2");
  }
  auto store = OpenOrDie(path);
  ASSERT_NE(store, nullptr);
  EXPECT_EQ(store->schema_version(), 3);
  StoredAttempt attempt;
  attempt.device = "OLD-1";
  attempt.http_status = 422;
  attempt.reason = "IMU 0: the samples lie near one plane";
  attempt.query_json = R"({"device":"OLD-1"})";
  ASSERT_TRUE(store->InsertAttempt(false, &attempt).ok());
  std::vector<StoredAttempt> attempts;
  ASSERT_TRUE(store->Attempts("OLD-1", 0, &attempts).ok());
  ASSERT_EQ(attempts.size(), 1u);
  EXPECT_EQ(attempts[0].reason, attempt.reason);
  int64_t count = 0;
  ASSERT_TRUE(store->Count(&count).ok());
  EXPECT_EQ(count, 1);
  RawDb raw(path);
  EXPECT_EQ(raw.Query("SELECT count(*) FROM sqlite_master WHERE type = 'index' AND "
                      "name IN ('attempts_by_device', 'attempts_by_time', 'calibrations_by_time')"),
            "3");
}

TEST_F(CalibrationStoreTest, AttemptsKeepTheirSamplesOnlyWhenAsked) {
  const std::string path = PathOf("attempts.db");
  auto store = OpenOrDie(path);
  ASSERT_NE(store, nullptr);
  ASSERT_NO_FATAL_FAILURE(ExpectAttemptsKeepTheirSamplesOnlyWhenAsked(store.get()));
  RawDb raw(path);
  EXPECT_EQ(raw.Query("SELECT count(*) FROM attempts WHERE samples IS NULL"), "1");
  EXPECT_EQ(raw.Query("SELECT count(*) FROM calibrations"), "0");
}

TEST_F(CalibrationStoreTest, PruneDeletesOnlyWhatIsOlderAndIdsAreNotReused) {
  auto store = OpenOrDie(PathOf("prune.db"));
  ASSERT_NE(store, nullptr);
  ExpectPruneDeletesOnlyWhatIsOlderAndIdsAreNotReused(store.get());
}

// A step that fails halfway (here: a table in the way of step 2's meta table, created after the
// index) is rolled back whole, index included, and the file stays a valid version 1.
TEST_F(CalibrationStoreTest, FailedMigrationLeavesPreviousVersion) {
  const std::string path = PathOf("blocked.db");
  CreateVersion1(path, "x,y,z\n");
  {
    RawDb raw(path);
    raw.Exec("CREATE TABLE meta(something_else INTEGER)");
  }
  const std::string message = ExpectOpenRefused(path);
  EXPECT_NE(message.find("stays at version 1"), std::string::npos) << message;
  RawDb raw(path);
  EXPECT_EQ(raw.Query("PRAGMA user_version"), "1");
  EXPECT_EQ(raw.Query("SELECT count(*) FROM sqlite_master WHERE type = 'index' AND "
                      "name = 'calibrations_by_device'"),
            "0");
  EXPECT_EQ(raw.Query("SELECT count(*) FROM pragma_table_info('calibrations') WHERE "
                      "name = 'samples_encoding'"),
            "0");
  EXPECT_EQ(raw.Query("SELECT count(*) FROM calibrations"), "1");
}

TEST_F(CalibrationStoreTest, RefusesNewerSchemaUnchanged) {
  const std::string path = PathOf("future.db");
  {
    RawDb raw(path);
    raw.Exec("CREATE TABLE calibrations(id INTEGER PRIMARY KEY, hologram BLOB)");
    raw.Exec("PRAGMA user_version = 99");
  }
  const std::string before = Slurp(path);
  ASSERT_FALSE(before.empty());
  const std::string message = ExpectOpenRefused(path);
  EXPECT_NE(message.find("99"), std::string::npos) << message;
  std::printf("%s\n", message.c_str());
  EXPECT_NE(message.find("newer ironfit"), std::string::npos) << message;
  EXPECT_NE(message.find(path), std::string::npos) << message;
  EXPECT_TRUE(Slurp(path) == before);
  EXPECT_FALSE(fs::exists(path + "-wal"));
}

TEST_F(CalibrationStoreTest, RefusesTextFileUnchanged) {
  for (const std::string& text : {std::string("x,y,z\n1.00,2.00,3.00\n"), RealisticCsv(1000)}) {
    const std::string path = PathOf("x.db");
    WriteFile(path, text);
    const std::string message = ExpectOpenRefused(path);
    EXPECT_NE(message.find("not an SQLite database"), std::string::npos) << message;
    EXPECT_TRUE(Slurp(path) == text);
    EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1)
        << "no -wal, -shm or -journal beside it";
  }
}

TEST_F(CalibrationStoreTest, RefusesAnotherProgramsDatabase) {
  const std::string path = PathOf("other.db");
  {
    RawDb raw(path);
    raw.Exec("CREATE TABLE contacts(name TEXT)");
  }
  const std::string before = Slurp(path);
  std::unique_ptr<CalibrationStore> store;
  const Status status = CalibrationStore::Open(path, &store);
  EXPECT_EQ(status.code(), Status::Code::kBadInput);
  EXPECT_NE(status.message().find(path), std::string::npos) << status.message();
  std::printf("%s\n", status.message().c_str());
  EXPECT_TRUE(Slurp(path) == before);
}

TEST_F(CalibrationStoreTest, MissingDirectoryIsBadInput) {
  const std::string path = PathOf("no/such/dir/calibrations.db");
  const std::string message = ExpectOpenRefused(path);
  EXPECT_FALSE(fs::exists(PathOf("no")));
}

TEST_F(CalibrationStoreTest, CorruptSamplesAreUnavailable) {
  const std::string path = PathOf("corrupt.db");
  auto store = OpenOrDie(path);
  ASSERT_NE(store, nullptr);
  StoredCalibration garbled = Calibration("SN-C");
  ASSERT_TRUE(store->Insert(&garbled).ok());
  StoredCalibration oversized = Calibration("SN-D");
  ASSERT_TRUE(store->Insert(&oversized).ok());
  {
    RawDb raw(path);
    raw.ExecWithBlob(
        "UPDATE calibrations SET samples = ?1 WHERE id = " + std::to_string(garbled.id),
        "this is not zlib");
    // A size no stored stream can inflate to: must be refused before it is allocated.
    raw.Exec("UPDATE calibrations SET samples_bytes = 1000000000000000 WHERE id = " +
             std::to_string(oversized.id));
  }
  for (const StoredCalibration* c : {&garbled, &oversized}) {
    StoredCalibration out;
    bool found = false;
    Status status = store->Get(c->id, true, &out, &found);
    EXPECT_EQ(status.code(), Status::Code::kUnavailable);
    const std::string id = "calibration " + std::to_string(c->id);
    EXPECT_NE(status.message().find(id), std::string::npos) << status.message();
    EXPECT_NE(status.message().find(path), std::string::npos) << status.message();
    std::printf("%s\n", status.message().c_str());
    status = store->Latest(c->device, true, &out, &found);
    EXPECT_EQ(status.code(), Status::Code::kUnavailable);
    // Without the samples, the rest of the row is still readable.
    ASSERT_TRUE(store->Get(c->id, false, &out, &found).ok());
    EXPECT_TRUE(found);
    EXPECT_EQ(out.device, c->device);
  }
}

TEST_F(CalibrationStoreTest, CreatedAtNeverGoesBackwardsAsIdsGoForwards) {
  auto store = OpenOrDie(PathOf("clock.db"));
  ASSERT_NE(store, nullptr);
  // A row stamped later than the clock (a clock stepped back since): the next is not earlier.
  StoredCalibration ahead = Calibration("SN-T");
  ahead.created_at = "2999-01-01T00:00:00.000Z";
  ASSERT_TRUE(store->Insert(&ahead).ok());
  StoredCalibration next = Calibration("SN-T");
  ASSERT_TRUE(store->Insert(&next).ok());
  EXPECT_EQ(next.created_at, ahead.created_at);
  // Many writers through the group commit: the stamps follow the ids.
  auto fresh = OpenOrDie(PathOf("clock2.db"));
  ASSERT_NE(fresh, nullptr);
  std::vector<std::thread> writers;
  for (int w = 0; w < 4; ++w) {
    writers.emplace_back([&] {
      for (int i = 0; i < 25; ++i) {
        StoredCalibration c = Calibration("SN-M");
        c.samples_csv = RealisticCsv(200 + 50 * i);
        EXPECT_TRUE(fresh->Insert(&c).ok());
      }
    });
  }
  for (std::thread& writer : writers) writer.join();
  std::vector<StoredCalibration> history;
  ASSERT_TRUE(fresh->History("SN-M", 0, &history).ok());
  ASSERT_EQ(history.size(), 100u);
  for (std::size_t i = 1; i < history.size(); ++i) {
    EXPECT_LE(history[i - 1].created_at, history[i].created_at) << "id " << history[i].id;
  }
}

TEST_F(CalibrationStoreTest, ADeletedFileMakesEveryCallUnavailable) {
  const std::string path = PathOf("deleted.db");
  auto store = OpenOrDie(path);
  ASSERT_NE(store, nullptr);
  StoredCalibration first = Calibration("SN-X");
  ASSERT_TRUE(store->Insert(&first).ok());
  EXPECT_TRUE(store->Health().ok);
  fs::remove(path);
  StoredCalibration second = Calibration("SN-X");
  const Status status = store->Insert(&second);
  EXPECT_EQ(status.code(), Status::Code::kUnavailable);
  EXPECT_NE(status.message().find("deleted"), std::string::npos) << status.message();
  EXPECT_EQ(second.id, 0);
  int64_t count = 0;
  EXPECT_EQ(store->Count(&count).code(), Status::Code::kUnavailable);
  const StoreHealth health = store->Health();
  EXPECT_FALSE(health.ok);
  EXPECT_EQ(health.state, "deleted");
  // Its -wal and -shm are still there (the store has them open): a new Open must not make an
  // empty database beside them.
  const std::string message = ExpectOpenRefused(path);
  EXPECT_NE(message.find("-wal"), std::string::npos) << message;
  EXPECT_FALSE(fs::exists(path));
}

TEST_F(CalibrationStoreTest, AReplacedFileIsUnavailable) {
  const std::string path = PathOf("replaced.db");
  auto store = OpenOrDie(path);
  ASSERT_NE(store, nullptr);
  StoredCalibration first = Calibration("SN-R");
  ASSERT_TRUE(store->Insert(&first).ok());
  fs::copy_file(path, path + ".copy");
  fs::rename(path + ".copy", path);
  StoredCalibration second = Calibration("SN-R");
  EXPECT_EQ(store->Insert(&second).code(), Status::Code::kUnavailable);
  EXPECT_EQ(store->Health().state, "replaced");
}

TEST_F(CalibrationStoreTest, HealthSaysDiskFullBelowTheFloor) {
  auto store = OpenOrDie(PathOf("floor.db"));
  ASSERT_NE(store, nullptr);
  EXPECT_EQ(store->Health().state, "ok");
  store->set_min_free_bytes(std::numeric_limits<int64_t>::max());
  const StoreHealth health = store->Health();
  EXPECT_EQ(health.state, "disk_full");
  EXPECT_EQ(health.calibrations, 0);
}

}  // namespace
}  // namespace ironfit
