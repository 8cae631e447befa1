// Checkpoints an SQLite database's write-ahead log on a thread and a connection of its own, so
// that no request waits for it. SQLite's default checkpoints in the commit that takes the log past
// 1,000 frames: it copies some 4 MB into the database and syncs it, inside that request's commit,
// while every other request waits for its own. With 8 stations posting 2,000-sample calibrations
// that stall came every ~100 requests and cost 5 % of the throughput (docs/performance.md).
// Commits still sync the log (synchronous=FULL): a 201 stays a row on disk. Should commits come so
// fast that the log passes kMostFrames, a commit checkpoints it (passive, as SQLite's own hook
// does), which keeps the log bounded unless another process holds a read open on it.
#ifndef IRONFIT_SERVICE_WAL_CHECKPOINTER_H_
#define IRONFIT_SERVICE_WAL_CHECKPOINTER_H_

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

struct sqlite3;

namespace ironfit {

class WalCheckpointer {
 public:
  // Log frames after a commit at which a checkpoint is started: SQLite's own default.
  static constexpr int kFrames = 1000;
  // Log frames at which a commit checkpoints after all (OnCommit says why).
  static constexpr int kMostFrames = 4 * kFrames;

  // Opens a second connection to the database at `path` (through the VFS `vfs`) and takes the
  // checkpoints over from the writer's connection `writer`. Null where that connection cannot be
  // opened: the writer then goes on checkpointing itself, as SQLite does by default.
  static std::unique_ptr<WalCheckpointer> Start(const std::string& path, const char* vfs,
                                                sqlite3* writer);
  // Hands the checkpoints back to the writer and ends the thread (after a checkpoint under way).
  // No commit may run on the writer meanwhile.
  ~WalCheckpointer();
  WalCheckpointer(const WalCheckpointer&) = delete;
  WalCheckpointer& operator=(const WalCheckpointer&) = delete;

  // Checkpoints of this thread that copied frames into the database (complete or not: a passive
  // one copies what no reader still needs).
  int64_t checkpoints() const { return checkpoints_.load(); }
  // The same for those the commits made, beyond kMostFrames.
  int64_t checkpoints_in_commits() const { return checkpoints_in_commits_.load(); }

 private:
  WalCheckpointer(std::string path, sqlite3* own, sqlite3* writer);
  // The writer's commit hook: asks for a checkpoint beyond kFrames, and returns at once.
  static int OnCommit(void* self, sqlite3* db, const char* name, int frames);
  void Run();

  const std::string path_;
  sqlite3* const own_;     // Owned: the checkpoints' connection.
  sqlite3* const writer_;  // The store's; not owned.
  std::mutex mutex_;
  std::condition_variable wanted_;
  bool due_ = false;   // Guarded by mutex_.
  bool stop_ = false;  // Guarded by mutex_.
  std::atomic<int64_t> checkpoints_{0};
  std::atomic<int64_t> checkpoints_in_commits_{0};
  std::thread thread_;
};

}  // namespace ironfit

#endif  // IRONFIT_SERVICE_WAL_CHECKPOINTER_H_
