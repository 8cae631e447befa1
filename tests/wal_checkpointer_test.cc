// The write-ahead log is checkpointed by WalCheckpointer's thread, not by the commits: past
// kFrames of log it checkpoints, the log stays bounded, and every committed row is there after
// the connections close.
#include "service/wal_checkpointer.h"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>

namespace ironfit {
namespace {

namespace fs = std::filesystem;

void Exec(sqlite3* db, const std::string& sql) {
  ASSERT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr), SQLITE_OK)
      << sql << ": " << sqlite3_errmsg(db);
}

TEST(WalCheckpointerTest, TheLogIsCheckpointedBesideTheCommits) {
  const fs::path dir = fs::temp_directory_path() / ("ironfit_wal_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "wal.db").string();
  sqlite3* writer = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &writer), SQLITE_OK);
  sqlite3_busy_timeout(writer, 5000);  // As the store's connection.
  Exec(writer, "PRAGMA journal_mode = WAL");
  Exec(writer, "PRAGMA synchronous = OFF");  // The commits' syncs are not what is tested here.
  Exec(writer, "CREATE TABLE rows(id INTEGER PRIMARY KEY, data BLOB)");
  std::unique_ptr<WalCheckpointer> checkpointer = WalCheckpointer::Start(path, nullptr, writer);
  ASSERT_NE(checkpointer, nullptr);
  // Each commit a row of two pages and more, 6 × kFrames rows: many times the threshold. The log
  // file keeps the size it reached (a restart reuses it from its beginning), so a bounded log
  // shows as a file that stops growing: as large after all the rows as after half of them, where
  // passive checkpoints alone, never restarting it, would have doubled it (the commits' own,
  // beyond kMostFrames, see to that here: these commits come far faster than the service's).
  const int rows = 6 * WalCheckpointer::kFrames;
  std::uintmax_t log_bytes_at_half = 0;
  for (int i = 0; i < rows; ++i) {
    Exec(writer, "INSERT INTO rows(data) VALUES(zeroblob(5000))");
    if (i == rows / 2) log_bytes_at_half = fs::file_size(path + "-wal");
  }
  const std::uintmax_t log_bytes_at_end = fs::file_size(path + "-wal");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (checkpointer->checkpoints() == 0 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  // Without the hook the writer would have checkpointed itself and the count stayed 0.
  EXPECT_GT(checkpointer->checkpoints(), 0);
  EXPECT_LT(log_bytes_at_end, log_bytes_at_half * 3 / 2)
      << "the log grew from " << log_bytes_at_half << " to " << log_bytes_at_end << " bytes";
  checkpointer.reset();
  ASSERT_EQ(sqlite3_close(writer), SQLITE_OK);

  sqlite3* reader = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &reader), SQLITE_OK);
  sqlite3_stmt* count = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(reader, "SELECT count(*) FROM rows", -1, &count, nullptr),
            SQLITE_OK);
  ASSERT_EQ(sqlite3_step(count), SQLITE_ROW);
  EXPECT_EQ(sqlite3_column_int(count, 0), rows);
  sqlite3_finalize(count);
  sqlite3_close(reader);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace ironfit
