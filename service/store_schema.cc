// The schema of the calibration store and its migrations (service/calibration_store.h).
#include <glog/logging.h>

#include <string>

#include "service/store_sql.h"

#ifndef IRONFIT_VERSION
#define IRONFIT_VERSION "unknown"
#endif

namespace ironfit {
namespace store_sql {
namespace {

// --- Schema. Each step takes the schema from the previous version to its own; Migrate runs it in
// a transaction together with the user_version update. Steps are never edited once released:
// a change is a new step.

Status CreateVersion1(sqlite3* db, const std::string& path) {
  return Exec(db, path, "create the table", R"sql(
      CREATE TABLE calibrations(
        id INTEGER PRIMARY KEY AUTOINCREMENT,
        device TEXT NOT NULL,
        created_at TEXT NOT NULL,
        verdict TEXT NOT NULL CHECK(verdict IN ('pass', 'fail')),
        parameters TEXT NOT NULL,
        calibration TEXT NOT NULL,
        header TEXT NOT NULL DEFAULT '',
        samples BLOB NOT NULL,
        samples_bytes INTEGER NOT NULL);
  )sql");
}

Status MigrateToVersion2(sqlite3* db, const std::string& path) {
  // Latest and History look a device up; without the index each request scans the table.
  // samples_encoding lets a later version change the compression without rewriting old rows.
  Status status = Exec(db, path, "add the index, the encoding column and the meta table", R"sql(
      CREATE INDEX calibrations_by_device ON calibrations(device, id);
      ALTER TABLE calibrations ADD COLUMN samples_encoding TEXT NOT NULL DEFAULT 'zlib';
      CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT NOT NULL);
  )sql");
  if (!status.ok()) return status;
  Statement stmt;
  status = Prepare(db, path, "INSERT INTO meta(key, value) VALUES('created_by', ?1)", &stmt);
  if (!status.ok()) return status;
  static const std::string kCreatedBy = "ironfit " IRONFIT_VERSION;
  int rc = BindText(stmt.get(), 1, kCreatedBy);
  if (rc == SQLITE_OK) rc = sqlite3_step(stmt.get());
  if (rc != SQLITE_DONE) return Failure(db, path, "record the creator", rc);
  return Status::Ok();
}

Status MigrateToVersion3(sqlite3* db, const std::string& path) {
  // Refusals (400, 422) kept so that support can see why a unit failed; samples only when the
  // server keeps them (NULL otherwise). The time indexes serve the retention's deletes.
  return Exec(db, path, "add the attempts table", R"sql(
      CREATE TABLE attempts(
        id INTEGER PRIMARY KEY AUTOINCREMENT,
        device TEXT NOT NULL,
        created_at TEXT NOT NULL,
        http_status INTEGER NOT NULL,
        reason TEXT NOT NULL,
        query TEXT NOT NULL,
        samples BLOB,
        samples_bytes INTEGER NOT NULL,
        samples_encoding TEXT NOT NULL DEFAULT 'zlib');
      CREATE INDEX attempts_by_device ON attempts(device, id);
      CREATE INDEX attempts_by_time ON attempts(created_at);
      CREATE INDEX calibrations_by_time ON calibrations(created_at);
  )sql");
}

struct Migration {
  int version;
  Status (*step)(sqlite3* db, const std::string& path);
};

constexpr Migration kMigrations[] = {
    {1, &CreateVersion1},
    {2, &MigrateToVersion2},
    {3, &MigrateToVersion3},
};
static_assert(sizeof(kMigrations) / sizeof(kMigrations[0]) == kCurrentSchemaVersion,
              "one migration step per schema version");

}  // namespace

Status Migrate(sqlite3* db, const std::string& path, int* version) {
  for (const Migration& migration : kMigrations) {
    CHECK_EQ(migration.version, (&migration - kMigrations) + 1) << "migration steps out of order";
    if (migration.version <= *version) continue;
    // IMMEDIATE takes the write lock at once: another ironfit opening the same file waits here
    // instead of both running the step.
    Status status = Exec(db, path, "start the schema migration", "BEGIN IMMEDIATE");
    if (!status.ok()) return status;
    int now = 0;
    // Read again under the lock: another process may have migrated since Open's first read.
    status = ReadUserVersion(db, path, nullptr, &now);
    if (status.ok() && now < migration.version) {
      status = migration.step(db, path);
      if (status.ok()) {
        // An integer of ours, not user text: a pragma's value cannot be bound.
        const std::string sql = "PRAGMA user_version = " + std::to_string(migration.version);
        status = Exec(db, path, "record the schema version", sql.c_str());
      }
      now = migration.version;
    }
    if (status.ok()) status = Exec(db, path, "commit the schema migration", "COMMIT");
    if (!status.ok()) {
      RollbackIfOpen(db);
      return Status::Unavailable(
          status.message() + " (migrating the schema from version " + std::to_string(*version) +
          " to " + std::to_string(migration.version) + "; the database stays at version " +
          std::to_string(*version) + ")");
    }
    *version = now;
  }
  return Status::Ok();
}

}  // namespace store_sql
}  // namespace ironfit
