// The write-ahead log is checkpointed by WalCheckpointer's thread, not by the commits, at a
// service's pace; the log stays bounded even when commits come back to back; and every committed
// row is there after the connections close.
#include "service/wal_checkpointer.h"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>

namespace ironfit {
namespace {

namespace fs = std::filesystem;

void Exec(sqlite3* db, const std::string& sql) {
  ASSERT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr), SQLITE_OK)
      << sql << ": " << sqlite3_errmsg(db);
}

// A database in WAL mode as the store opens it, with a table of rows, and its checkpointer.
struct Database {
  explicit Database(const std::string& name) {
    dir = fs::temp_directory_path() / ("ironfit_wal_" + name + "_" + std::to_string(getpid()));
    fs::create_directories(dir);
    path = (dir / "wal.db").string();
    EXPECT_EQ(sqlite3_open(path.c_str(), &writer), SQLITE_OK);
    sqlite3_busy_timeout(writer, 5000);  // As the store's connection.
    Exec(writer, "PRAGMA journal_mode = WAL");
    Exec(writer, "PRAGMA synchronous = OFF");  // The commits' syncs are not what is tested here.
    Exec(writer, "CREATE TABLE rows(id INTEGER PRIMARY KEY, data BLOB)");
    checkpointer = WalCheckpointer::Start(path, nullptr, writer);
  }
  // Closes both connections and counts the rows from a new one.
  int CloseAndCountRows() {
    checkpointer.reset();
    EXPECT_EQ(sqlite3_close(writer), SQLITE_OK);
    sqlite3* reader = nullptr;
    EXPECT_EQ(sqlite3_open(path.c_str(), &reader), SQLITE_OK);
    sqlite3_stmt* count = nullptr;
    EXPECT_EQ(sqlite3_prepare_v2(reader, "SELECT count(*) FROM rows", -1, &count, nullptr),
              SQLITE_OK);
    const int rows = sqlite3_step(count) == SQLITE_ROW ? sqlite3_column_int(count, 0) : -1;
    sqlite3_finalize(count);
    sqlite3_close(reader);
    fs::remove_all(dir);
    return rows;
  }
  std::uintmax_t LogBytes() const { return fs::file_size(path + "-wal"); }

  fs::path dir;
  std::string path;
  sqlite3* writer = nullptr;
  std::unique_ptr<WalCheckpointer> checkpointer;
};

// Each commit a row of two pages and more. The log file keeps the size it reached (a restart
// reuses it from its beginning), so a bounded log shows as a file that stops growing: as large
// after all the rows as after half of them, where a log never restarted would have doubled.
void InsertRows(Database* db, int rows, std::chrono::microseconds pause,
                std::uintmax_t* log_bytes_at_half) {
  for (int i = 0; i < rows; ++i) {
    Exec(db->writer, "INSERT INTO rows(data) VALUES(zeroblob(5000))");
    if (i == rows / 2) *log_bytes_at_half = db->LogBytes();
    if (pause.count() > 0) std::this_thread::sleep_for(pause);
  }
}

// Commits at a service's pace (about a millisecond apart at 1,000 requests/s, a few rows a
// batch): the thread's checkpoints keep the log bounded, 2,000 rows being some 6 × kFrames frames,
// and the commits hardly ever have to make one. Without the hook the writer would checkpoint itself
// and the thread's count stay 0.
TEST(WalCheckpointerTest, TheThreadCheckpointsBesideTheCommits) {
  Database db("paced");
  ASSERT_NE(db.checkpointer, nullptr);
  const int rows = 2000;
  std::uintmax_t log_bytes_at_half = 0;
  InsertRows(&db, rows, std::chrono::microseconds(1000), &log_bytes_at_half);
  const std::uintmax_t log_bytes_at_end = db.LogBytes();
  EXPECT_GT(db.checkpointer->checkpoints(), 0);
  // None on an idle machine; a loaded one (the sanitizer build beside other tests) may starve
  // the thread now and then, so: most.
  EXPECT_GT(db.checkpointer->checkpoints(), db.checkpointer->checkpoints_in_commits());
  EXPECT_LT(log_bytes_at_end, log_bytes_at_half * 3 / 2)
      << "the log grew from " << log_bytes_at_half << " to " << log_bytes_at_end << " bytes";
  EXPECT_EQ(db.CloseAndCountRows(), rows);
}

// Commits back to back, far faster than the service's: the thread's checkpoints never catch up,
// and past kMostFrames the commits' own keep the log bounded.
TEST(WalCheckpointerTest, BackToBackCommitsStillBoundTheLog) {
  Database db("fast");
  ASSERT_NE(db.checkpointer, nullptr);
  const int rows = 6 * WalCheckpointer::kFrames;
  std::uintmax_t log_bytes_at_half = 0;
  InsertRows(&db, rows, std::chrono::microseconds(0), &log_bytes_at_half);
  const std::uintmax_t log_bytes_at_end = db.LogBytes();
  EXPECT_GT(db.checkpointer->checkpoints_in_commits(), 0);
  EXPECT_LT(log_bytes_at_end, log_bytes_at_half * 3 / 2)
      << "the log grew from " << log_bytes_at_half << " to " << log_bytes_at_end << " bytes";
  EXPECT_EQ(db.CloseAndCountRows(), rows);
}

}  // namespace
}  // namespace ironfit
