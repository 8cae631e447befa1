// The store's contract on PostgreSQL (service/postgres_store.h): every field kept, ids that grow
// and are never reused, created_at that never goes back, the same schema versions and
// migrations as SQLite's, refusals that change nothing, and two stores on one database (two
// replicas) that keep one history. Run by tests/postgres_test.sh, skipped without its server.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <regex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "service/calibration_store.h"
#include "tests/postgres_testing.h"
#include "tests/store_testing.h"

namespace ironfit {
namespace {

class PostgresStoreTest : public testing::Test {
 protected:
  void SetUp() override {
    IRONFIT_SKIP_WITHOUT_POSTGRES();
    database_ = std::make_unique<TestDatabase>();
  }
  std::unique_ptr<CalibrationStore> OpenOrDie() {
    std::unique_ptr<CalibrationStore> store;
    const Status status = CalibrationStore::Open(database_->uri(), &store);
    EXPECT_TRUE(status.ok()) << status.message();
    return store;
  }
  // Open refuses the database with BadInput and leaves no store; the message.
  std::string ExpectOpenRefused() {
    std::unique_ptr<CalibrationStore> store;
    const Status status = CalibrationStore::Open(database_->uri(), &store);
    EXPECT_EQ(status.code(), Status::Code::kBadInput) << status.message();
    EXPECT_EQ(store, nullptr);
    std::printf("%s\n", status.message().c_str());
    return status.message();
  }
  std::unique_ptr<TestDatabase> database_;
};

TEST_F(PostgresStoreTest, CreatesSchemaAtCurrentVersion) {
  auto store = OpenOrDie();
  ASSERT_NE(store, nullptr);
  EXPECT_EQ(store->schema_version(), CalibrationStore::CurrentSchemaVersion());
  EXPECT_EQ(store->path(), database_->uri());
  PgAdmin raw(database_->uri());
  EXPECT_EQ(raw.Query("SELECT version FROM ironfit_schema"),
            std::to_string(CalibrationStore::CurrentSchemaVersion()));
  EXPECT_EQ(raw.Query("SELECT value FROM meta WHERE key = 'created_by'"),
            "ironfit " IRONFIT_VERSION);
  EXPECT_EQ(raw.Query("SELECT count(*) FROM pg_indexes WHERE indexname = 'calibrations_by_device'"),
            "1");
  const StoreHealth health = store->Health();
  EXPECT_TRUE(health.ok) << health.message;
  EXPECT_EQ(health.state, "ok");
  EXPECT_EQ(health.calibrations, 0);
}

TEST_F(PostgresStoreTest, RoundTripsEveryField) {
  auto store = OpenOrDie();
  ASSERT_NE(store, nullptr);
  ExpectRoundTripsEveryField(store.get());
}

TEST_F(PostgresStoreTest, HistoryIsOldestFirstAndKeepsTheNewest) {
  auto store = OpenOrDie();
  ASSERT_NE(store, nullptr);
  ExpectHistoryIsOldestFirstAndKeepsTheNewest(store.get());
}

TEST_F(PostgresStoreTest, RejectsUnknownVerdict) {
  auto store = OpenOrDie();
  ASSERT_NE(store, nullptr);
  ExpectUnknownVerdictRefused(store.get());
}

TEST_F(PostgresStoreTest, AttemptsKeepTheirSamplesOnlyWhenAsked) {
  auto store = OpenOrDie();
  ASSERT_NE(store, nullptr);
  ASSERT_NO_FATAL_FAILURE(ExpectAttemptsKeepTheirSamplesOnlyWhenAsked(store.get()));
  PgAdmin raw(database_->uri());
  EXPECT_EQ(raw.Query("SELECT count(*) FROM attempts WHERE samples IS NULL"), "1");
  EXPECT_EQ(raw.Query("SELECT count(*) FROM calibrations"), "0");
}

TEST_F(PostgresStoreTest, PruneDeletesOnlyWhatIsOlderAndIdsAreNotReused) {
  auto store = OpenOrDie();
  ASSERT_NE(store, nullptr);
  ExpectPruneDeletesOnlyWhatIsOlderAndIdsAreNotReused(store.get());
}

TEST_F(PostgresStoreTest, CreatedAtNeverGoesBackwardsAsIdsGoForwards) {
  auto store = OpenOrDie();
  ASSERT_NE(store, nullptr);
  StoredCalibration ahead = Calibration("SN-T");
  ahead.created_at = "2999-01-01T00:00:00.000Z";
  ASSERT_TRUE(store->Insert(&ahead).ok());
  StoredCalibration next = Calibration("SN-U");
  ASSERT_TRUE(store->Insert(&next).ok());
  EXPECT_EQ(next.created_at, ahead.created_at);
  std::string integrity;
  ASSERT_TRUE(store->IntegrityCheck(&integrity).ok());
  EXPECT_EQ(integrity, "ok");
  // The check can fail: a row stamped earlier than the one before it, written behind our back.
  PgAdmin raw(database_->uri());
  raw.Exec("UPDATE calibrations SET created_at = '2000-01-01T00:00:00.000Z' WHERE id = " +
           std::to_string(next.id));
  ASSERT_TRUE(store->IntegrityCheck(&integrity).ok());
  EXPECT_NE(integrity.find("earlier than the id before"), std::string::npos) << integrity;
}

// Two stores on one database are two replicas: posts for the same devices through both, at
// once, are all kept, with unique ids, in one order that readers never see going back.
TEST_F(PostgresStoreTest, TwoStoresOnOneDatabaseKeepOneHistory) {
  auto first = OpenOrDie();
  auto second = OpenOrDie();
  ASSERT_NE(first, nullptr);
  ASSERT_NE(second, nullptr);
  constexpr int kWritersEach = 4;
  constexpr int kPerWriter = 40;
  constexpr int kDevices = 3;
  std::mutex mutex;
  std::map<std::string, std::set<int64_t>> ids_by_device;
  std::vector<std::string> failures;
  std::atomic<bool> writing{true};
  // A reader polls each device's latest through the other store: it never goes back.
  std::thread reader([&] {
    std::map<std::string, int64_t> seen;
    while (writing) {
      for (int d = 0; d < kDevices; ++d) {
        const std::string device = "SN-R" + std::to_string(d);
        StoredCalibration latest;
        bool found = false;
        const Status status = second->Latest(device, false, &latest, &found);
        std::lock_guard<std::mutex> lock(mutex);
        if (!status.ok()) failures.push_back(status.message());
        if (found && latest.id < seen[device]) failures.push_back("latest went back");
        if (found) seen[device] = latest.id;
      }
    }
  });
  std::vector<std::thread> writers;
  for (int w = 0; w < 2 * kWritersEach; ++w) {
    CalibrationStore* store = (w % 2 == 0 ? first : second).get();
    writers.emplace_back([&, store, w] {
      for (int i = 0; i < kPerWriter; ++i) {
        StoredCalibration c = Calibration("SN-R" + std::to_string((w + i) % kDevices));
        c.samples_csv = RealisticCsv(50 + i);
        const Status status = store->Insert(&c);
        std::lock_guard<std::mutex> lock(mutex);
        if (!status.ok()) failures.push_back(status.message());
        if (status.ok() && !ids_by_device[c.device].insert(c.id).second) {
          failures.push_back("id " + std::to_string(c.id) + " given twice");
        }
      }
    });
  }
  for (std::thread& writer : writers) writer.join();
  writing = false;
  reader.join();
  ASSERT_TRUE(failures.empty()) << failures.size() << " failures, first: " << failures[0];
  std::set<int64_t> all;
  for (const auto& [device, ids] : ids_by_device) {
    std::vector<StoredCalibration> history;
    ASSERT_TRUE(first->History(device, 0, &history).ok());
    std::set<int64_t> stored;
    for (std::size_t i = 0; i < history.size(); ++i) {
      stored.insert(history[i].id);
      if (i > 0) {
        EXPECT_LT(history[i - 1].id, history[i].id);
        EXPECT_LE(history[i - 1].created_at, history[i].created_at) << "id " << history[i].id;
      }
    }
    EXPECT_EQ(stored, ids) << device;
    StoredCalibration latest;
    bool found = false;
    ASSERT_TRUE(second->Latest(device, false, &latest, &found).ok());
    EXPECT_EQ(latest.id, *ids.rbegin());
    all.insert(ids.begin(), ids.end());
  }
  EXPECT_EQ(all.size(), static_cast<std::size_t>(2 * kWritersEach * kPerWriter));
  std::string integrity;
  ASSERT_TRUE(first->IntegrityCheck(&integrity).ok());
  EXPECT_EQ(integrity, "ok");
}

// Replicas starting together on a new database: one migrates, the others find it done.
TEST_F(PostgresStoreTest, ReplicasOpeningTogetherMigrateOnce) {
  std::vector<std::unique_ptr<CalibrationStore>> stores(4);
  std::vector<Status> statuses(stores.size());
  std::vector<std::thread> openers;
  for (std::size_t i = 0; i < stores.size(); ++i) {
    openers.emplace_back(
        [&, i] { statuses[i] = CalibrationStore::Open(database_->uri(), &stores[i]); });
  }
  for (std::thread& opener : openers) opener.join();
  for (std::size_t i = 0; i < stores.size(); ++i) {
    ASSERT_TRUE(statuses[i].ok()) << statuses[i].message();
    EXPECT_EQ(stores[i]->schema_version(), CalibrationStore::CurrentSchemaVersion());
  }
  PgAdmin raw(database_->uri());
  EXPECT_EQ(raw.Query("SELECT count(*) FROM ironfit_schema"), "1");
  EXPECT_EQ(raw.Query("SELECT count(*) FROM meta"), "1");
}

// Version 1 as SQLite's first release wrote it, in PostgreSQL's types: migrated in place.
TEST_F(PostgresStoreTest, MigratesVersion1Database) {
  {
    PgAdmin raw(database_->uri());
    raw.Exec(
        "CREATE TABLE ironfit_schema(version INTEGER NOT NULL); "
        "INSERT INTO ironfit_schema VALUES(1); "
        "CREATE TABLE calibrations(id BIGINT GENERATED BY DEFAULT AS IDENTITY PRIMARY KEY, "
        "device TEXT NOT NULL, created_at TEXT NOT NULL, verdict TEXT NOT NULL, "
        "parameters TEXT NOT NULL, calibration TEXT NOT NULL, header TEXT NOT NULL DEFAULT '', "
        "samples BYTEA NOT NULL, samples_bytes BIGINT NOT NULL); "
        "INSERT INTO calibrations(device, created_at, verdict, parameters, calibration, samples, "
        "samples_bytes) VALUES('SN-OLD', '2026-01-01T00:00:00.000Z', 'pass', '{}', '{}', "
        "'\\x789c030000000001', 0)");
  }
  auto store = OpenOrDie();
  ASSERT_NE(store, nullptr);
  EXPECT_EQ(store->schema_version(), CalibrationStore::CurrentSchemaVersion());
  StoredCalibration old;
  bool found = false;
  ASSERT_TRUE(store->Latest("SN-OLD", true, &old, &found).ok());
  ASSERT_TRUE(found);
  EXPECT_EQ(old.id, 1);
  StoredAttempt attempt;
  attempt.device = "SN-OLD";
  attempt.http_status = 400;
  attempt.reason = "r";
  attempt.query_json = "{}";
  EXPECT_TRUE(store->InsertAttempt(false, &attempt).ok());
}

TEST_F(PostgresStoreTest, RefusesNewerSchemaUnchanged) {
  { OpenOrDie(); }
  PgAdmin raw(database_->uri());
  raw.Exec("UPDATE ironfit_schema SET version = 99");
  const std::string message = ExpectOpenRefused();
  EXPECT_NE(message.find("schema version 99 is newer"), std::string::npos) << message;
  EXPECT_EQ(raw.Query("SELECT version FROM ironfit_schema"), "99");
}

TEST_F(PostgresStoreTest, RefusesAnotherProgramsTableUnchanged) {
  PgAdmin raw(database_->uri());
  raw.Exec("CREATE TABLE calibrations(something_else INTEGER)");
  const std::string message = ExpectOpenRefused();
  EXPECT_NE(message.find("another program"), std::string::npos) << message;
  EXPECT_EQ(raw.Query("SELECT to_regclass('ironfit_schema') IS NULL"), "t");
}

TEST_F(PostgresStoreTest, UnreachableServerIsBadInputWithoutThePassword) {
  std::unique_ptr<CalibrationStore> store;
  const Status status =
      CalibrationStore::Open("postgresql://someone:secret@127.0.0.1:1/nothing", &store);
  EXPECT_EQ(status.code(), Status::Code::kBadInput);
  EXPECT_EQ(store, nullptr);
  EXPECT_NE(status.message().find("postgresql://someone@127.0.0.1:1/nothing"), std::string::npos)
      << status.message();
  EXPECT_EQ(status.message().find("secret"), std::string::npos) << status.message();
}

// Sessions ended by the server (a restart, an administrator's pg_terminate_backend): the next
// calls open new connections instead of failing.
TEST_F(PostgresStoreTest, ReconnectsWhenItsSessionsAreEnded) {
  auto store = OpenOrDie();
  ASSERT_NE(store, nullptr);
  StoredCalibration before = Calibration("SN-C");
  ASSERT_TRUE(store->Insert(&before).ok());
  PgAdmin raw(database_->uri());
  EXPECT_NE(raw.Query("SELECT count(pg_terminate_backend(pid)) FROM pg_stat_activity WHERE "
                      "datname = current_database() AND pid <> pg_backend_pid()"),
            "0");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  StoredCalibration after = Calibration("SN-C");
  const Status inserted = store->Insert(&after);
  EXPECT_TRUE(inserted.ok()) << inserted.message();
  EXPECT_GT(after.id, before.id);
  const StoreHealth health = store->Health();
  EXPECT_TRUE(health.ok) << health.message;
  EXPECT_EQ(health.calibrations, 2);
}

}  // namespace
}  // namespace ironfit
