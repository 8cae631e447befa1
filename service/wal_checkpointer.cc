#include "service/wal_checkpointer.h"

#include <glog/logging.h>
#include <sqlite3.h>

#include <utility>

namespace ironfit {

std::unique_ptr<WalCheckpointer> WalCheckpointer::Start(const std::string& path, const char* vfs,
                                                        sqlite3* writer) {
  sqlite3* own = nullptr;
  const int rc =
      sqlite3_open_v2(path.c_str(), &own, SQLITE_OPEN_READWRITE | SQLITE_OPEN_NOMUTEX, vfs);
  // The database's pages synced after each checkpoint, as the writer's log is after each commit.
  if (rc == SQLITE_OK &&
      sqlite3_exec(own, "PRAGMA synchronous = FULL", nullptr, nullptr, nullptr) == SQLITE_OK) {
    return std::unique_ptr<WalCheckpointer>(new WalCheckpointer(path, own, writer));
  }
  LOG(WARNING) << path << ": no connection for checkpoints (" << sqlite3_errmsg(own)
               << "); the commits checkpoint the log themselves";
  sqlite3_close(own);
  return nullptr;
}

WalCheckpointer::WalCheckpointer(std::string path, sqlite3* own, sqlite3* writer)
    : path_(std::move(path)), own_(own), writer_(writer) {
  thread_ = std::thread([this] { Run(); });
  // Replaces the hook by which sqlite3_wal_autocheckpoint checkpoints inside the commit.
  sqlite3_wal_hook(writer_, &WalCheckpointer::OnCommit, this);
}

WalCheckpointer::~WalCheckpointer() {
  sqlite3_wal_autocheckpoint(writer_, kFrames);  // SQLite's own again, for the writer's close.
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wanted_.notify_one();
  thread_.join();
  sqlite3_close(own_);
}

int WalCheckpointer::OnCommit(void* self, sqlite3* db, const char*, int frames) {
  if (frames < kFrames) return SQLITE_OK;
  auto* checkpointer = static_cast<WalCheckpointer*>(self);
  if (frames >= kMostFrames) {
    // Commits so close together that the checkpoints beside them never caught up: the log starts
    // from its beginning again only after a checkpoint that no commit overlapped. This commit
    // makes one, passive as SQLite's own hook's: it never waits (busy while the thread's runs, or
    // short of the end while another process reads), and the next commit past the bound tries
    // again.
    int log_frames = 0, copied = 0;
    if (sqlite3_wal_checkpoint_v2(db, nullptr, SQLITE_CHECKPOINT_PASSIVE, &log_frames, &copied) ==
            SQLITE_OK &&
        copied > 0) {
      checkpointer->checkpoints_in_commits_.fetch_add(1);
    }
    return SQLITE_OK;
  }
  {
    std::lock_guard<std::mutex> lock(checkpointer->mutex_);
    checkpointer->due_ = true;
  }
  checkpointer->wanted_.notify_one();
  return SQLITE_OK;
}

void WalCheckpointer::Run() {
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wanted_.wait(lock, [this] { return due_ || stop_; });
      if (stop_) return;
      due_ = false;
    }
    // Passive: copies what no reader still needs, never waits for a lock, never blocks a commit.
    int log_frames = 0, copied = 0;
    const int rc =
        sqlite3_wal_checkpoint_v2(own_, nullptr, SQLITE_CHECKPOINT_PASSIVE, &log_frames, &copied);
    if (rc == SQLITE_OK && copied > 0) checkpoints_.fetch_add(1);
    if (rc == SQLITE_OK) {
      VLOG(1) << path_ << ": checkpointed " << copied << " of " << log_frames << " log frames";
    } else if (rc != SQLITE_BUSY) {
      LOG(WARNING) << path_ << ": checkpoint failed: " << sqlite3_errstr(rc)
                   << "; the log grows until one succeeds";
    }
  }
}

}  // namespace ironfit
