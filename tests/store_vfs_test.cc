// The store's VFS passes a WAL commit's frames on in one write (service/store_vfs.h), and that
// changes nothing anyone can see: another connection reads every commit as soon as it returns,
// with WAL restarts after checkpoints and with frames larger than the VFS's buffer, and a process
// killed right after its commits returned leaves every one of them in the file, also without the
// commit's sync (synchronous=NORMAL); and a rolled-back transaction's frames never land over
// another writer's.
#include "service/store_vfs.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace ironfit {
namespace {

namespace fs = std::filesystem;

// A blob whose bytes depend on its row, so that a page from another commit cannot pass.
std::string RowBytes(int64_t row, int size) {
  std::string bytes(static_cast<std::size_t>(size), '\0');
  uint64_t state = 0x9e3779b97f4a7c15ULL * static_cast<uint64_t>(row + 1);
  for (char& byte : bytes) {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    byte = static_cast<char>(state >> 56);
  }
  return bytes;
}

// Blob sizes from one page to about ten of 4 KiB, so commits span 1 to 12 frames.
int SizeOf(int64_t row) { return 1000 + static_cast<int>((row * 7919) % 40000); }

class StoreVfsTest : public testing::Test {
 protected:
  void SetUp() override {
    ASSERT_NE(GuardedVfsName(), nullptr);
    dir_ = testing::TempDir() + "/store_vfs_" +
           testing::UnitTest::GetInstance()->current_test_info()->name() + "." +
           std::to_string(getpid());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    path_ = dir_ + "/vfs.db";
  }
  void TearDown() override {
    CloseAll();  // Their close checkpoints: before the files go.
    fs::remove_all(dir_);
  }

  // A connection through the VFS in the store's modes; the first also makes the table.
  sqlite3* Connect(int page_bytes = 4096, int autocheckpoint_frames = 1000,
                   const char* synchronous = "FULL") {
    sqlite3* db = nullptr;
    EXPECT_EQ(sqlite3_open_v2(path_.c_str(), &db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE,
                              GuardedVfsName()),
              SQLITE_OK);
    const std::string setup = "PRAGMA page_size = " + std::to_string(page_bytes) +
                              "; PRAGMA journal_mode = WAL; PRAGMA synchronous = " + synchronous +
                              "; CREATE TABLE IF NOT EXISTS t (id INTEGER PRIMARY KEY, b BLOB);";
    EXPECT_EQ(sqlite3_exec(db, setup.c_str(), nullptr, nullptr, nullptr), SQLITE_OK)
        << sqlite3_errmsg(db);
    sqlite3_wal_autocheckpoint(db, autocheckpoint_frames);
    connections_.push_back(db);
    return db;
  }
  void CloseAll() {
    for (sqlite3* db : connections_) EXPECT_EQ(sqlite3_close(db), SQLITE_OK);
    connections_.clear();
  }
  ~StoreVfsTest() override { CloseAll(); }

  static int Insert(sqlite3* db, int64_t row) {
    sqlite3_stmt* stmt = nullptr;
    int rc = sqlite3_prepare_v2(db, "INSERT INTO t (id, b) VALUES (?, ?)", -1, &stmt, nullptr);
    const std::string bytes = RowBytes(row, SizeOf(row));
    sqlite3_bind_int64(stmt, 1, row);
    sqlite3_bind_blob(stmt, 2, bytes.data(), static_cast<int>(bytes.size()), SQLITE_TRANSIENT);
    if (rc == SQLITE_OK) rc = sqlite3_step(stmt);
    sqlite3_finalize(stmt);
    return rc == SQLITE_DONE ? SQLITE_OK : rc;
  }

  // Whether `db` sees rows 0 … count − 1 exactly, each with its own bytes; says the first wrong.
  static testing::AssertionResult SeesRows(sqlite3* db, int64_t count) {
    sqlite3_stmt* stmt = nullptr;
    sqlite3_prepare_v2(db, "SELECT id, b FROM t ORDER BY id", -1, &stmt, nullptr);
    int64_t expected = 0;
    for (; sqlite3_step(stmt) == SQLITE_ROW; ++expected) {
      const int64_t id = sqlite3_column_int64(stmt, 0);
      const std::string bytes(static_cast<const char*>(sqlite3_column_blob(stmt, 1)),
                              static_cast<std::size_t>(sqlite3_column_bytes(stmt, 1)));
      if (id != expected || bytes != RowBytes(id, SizeOf(id))) {
        sqlite3_finalize(stmt);
        return testing::AssertionFailure() << "row " << expected << " is wrong (id " << id << ")";
      }
    }
    sqlite3_finalize(stmt);
    if (expected != count) {
      return testing::AssertionFailure() << expected << " rows seen, " << count << " committed";
    }
    return testing::AssertionSuccess();
  }

  std::string dir_;
  std::string path_;
  std::vector<sqlite3*> connections_;
};

TEST_F(StoreVfsTest, ACommitsFramesGoToTheWalInOneWrite) {
  sqlite3* db = Connect();
  ASSERT_EQ(Insert(db, 0), SQLITE_OK);
  const int64_t before = GuardedWalWrites();
  // About 9 KiB: three pages and the table's leaf, written by SQLite as 8 calls (header, page).
  ASSERT_EQ(Insert(db, 1), SQLITE_OK);
  EXPECT_EQ(GuardedWalWrites() - before, 1);
}

TEST_F(StoreVfsTest, AnotherConnectionReadsEveryCommitThroughWalRestarts) {
  // Checkpoints every 20 frames: the WAL starts again from its head many times over.
  sqlite3* writer = Connect(4096, 20);
  sqlite3* reader = Connect();
  for (int64_t row = 0; row < 150; ++row) {
    ASSERT_EQ(Insert(writer, row), SQLITE_OK) << sqlite3_errmsg(writer);
    ASSERT_TRUE(SeesRows(reader, row + 1)) << "after commit " << row;
  }
}

TEST_F(StoreVfsTest, WithoutASyncACommitsFramesAreInTheFileWhenItReturns) {
  // synchronous=NORMAL: a commit does not sync the WAL; its commit frame's write passes its frames
  // on (and, were that missed, the write lock's release).
  sqlite3* writer = Connect(4096, 1000, "NORMAL");
  sqlite3* reader = Connect();
  for (int64_t row = 0; row < 50; ++row) {
    ASSERT_EQ(Insert(writer, row), SQLITE_OK) << sqlite3_errmsg(writer);
    ASSERT_TRUE(SeesRows(reader, row + 1)) << "after commit " << row;
  }
}

// A transaction too large for its page cache spills frames into the WAL and may then roll back;
// its frames may still be waiting in the VFS when it ends. Another writer then commits frames at
// the same offsets: the rolled-back bytes must never be written over them afterwards (as a
// barrier of the first connection's next read would, were they still waiting).
TEST_F(StoreVfsTest, ARolledBackSpillNeverOverwritesAnotherWritersCommits) {
  sqlite3* spiller = Connect();
  sqlite3* writer = Connect();
  sqlite3* reader = Connect();
  ASSERT_EQ(sqlite3_exec(spiller, "PRAGMA cache_size = 4", nullptr, nullptr, nullptr), SQLITE_OK);
  ASSERT_EQ(Insert(writer, 0), SQLITE_OK);
  for (int round = 0; round < 5; ++round) {
    // Everything checkpointed: the spiller's transaction starts the log again from its head, and
    // its rollback has no page to read back from the log (that read would pass its frames on).
    ASSERT_EQ(
        sqlite3_wal_checkpoint_v2(writer, nullptr, SQLITE_CHECKPOINT_RESTART, nullptr, nullptr),
        SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(spiller, "BEGIN", nullptr, nullptr, nullptr), SQLITE_OK);
    const std::string big = RowBytes(-1, 300000);  // About 75 pages: spilled, cache of 4.
    sqlite3_stmt* stmt = nullptr;
    ASSERT_EQ(sqlite3_prepare_v2(spiller, "INSERT INTO t (id, b) VALUES (1000000, ?)", -1, &stmt,
                                 nullptr),
              SQLITE_OK);
    sqlite3_bind_blob(stmt, 1, big.data(), static_cast<int>(big.size()), SQLITE_TRANSIENT);
    EXPECT_EQ(sqlite3_step(stmt), SQLITE_DONE);
    sqlite3_finalize(stmt);
    ASSERT_EQ(sqlite3_exec(spiller, "ROLLBACK", nullptr, nullptr, nullptr), SQLITE_OK);
    // Commits over all the offsets the spill used (16 rows of 21 KB on average).
    for (int64_t row = 1 + 16 * round; row <= 16 + 16 * round; ++row) {
      ASSERT_EQ(Insert(writer, row), SQLITE_OK) << sqlite3_errmsg(writer);
    }
    // The spiller reads: a read transaction's start passes a barrier on its database file.
    ASSERT_TRUE(SeesRows(spiller, 17 + 16 * round)) << "round " << round;
    ASSERT_TRUE(SeesRows(reader, 17 + 16 * round)) << "round " << round;
  }
}

TEST_F(StoreVfsTest, FramesLargerThanTheBufferAreWrittenAsTheyCome) {
  // 64 KiB pages make each frame larger than the VFS's 64 KiB buffer.
  sqlite3* writer = Connect(65536);
  sqlite3* reader = Connect(65536);
  for (int64_t row = 0; row < 30; ++row) {
    const int64_t before = GuardedWalWrites();
    ASSERT_EQ(Insert(writer, row), SQLITE_OK) << sqlite3_errmsg(writer);
    EXPECT_GE(GuardedWalWrites() - before, 2) << "a 24-byte header and a frame, apart";
    ASSERT_TRUE(SeesRows(reader, row + 1)) << "after commit " << row;
  }
}

TEST_F(StoreVfsTest, CommitsThatReturnedSurviveTheProcessKilled) {
  int acknowledged[2];
  ASSERT_EQ(pipe(acknowledged), 0);
  CloseAll();
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // Commits, says so, and dies of SIGKILL without closing: nothing of ours runs after. A child
    // that hangs dies of the alarm instead, which the parent reports.
    alarm(60);
    close(acknowledged[0]);
    sqlite3* db = Connect();
    for (int64_t row = 0; row < 60; ++row) {
      if (Insert(db, row) != SQLITE_OK) _exit(2);
      if (write(acknowledged[1], &row, sizeof(row)) != sizeof(row)) _exit(3);
    }
    raise(SIGKILL);
    _exit(4);
  }
  close(acknowledged[1]);
  int64_t count = 0;
  for (int64_t row; read(acknowledged[0], &row, sizeof(row)) == sizeof(row);) count = row + 1;
  close(acknowledged[0]);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "the writer failed";
  ASSERT_EQ(count, 60);
  EXPECT_TRUE(SeesRows(Connect(), count));
}

}  // namespace
}  // namespace ironfit
