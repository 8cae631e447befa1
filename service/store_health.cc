// The store's view of its own files (service/calibration_store.h): still the files it opened,
// writable, with room, its shared memory intact.
#include <glog/logging.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include "service/store_sqlite.h"
#include "service/store_vfs.h"

namespace ironfit {
namespace {

std::string DirectoryOf(const std::string& path) {
  const std::size_t slash = path.rfind('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

}  // namespace

void SqliteStore::RecordFiles() {
  files_.clear();
  for (const char* suffix : {"", "-wal", "-shm"}) {
    FileIdentity file;
    file.path = path_ + suffix;
    struct stat status;
    // A -wal or -shm not made yet is made by SQLite later, under our eyes: nothing to compare.
    if (::stat(file.path.c_str(), &status) != 0) continue;
    file.device = static_cast<uint64_t>(status.st_dev);
    file.inode = static_cast<uint64_t>(status.st_ino);
    files_.push_back(file);
  }
  shm_faults_at_open_ = GuardedShmFaults();
}

Status SqliteStore::CheckFilesLocked() {
  if (!broken_.empty()) {
    return Status::Unavailable(broken_ + "; restart the server once the database is restored");
  }
  if (GuardedShmFaults() != shm_faults_at_open_) {
    broken_state_ = "unavailable";
    broken_ = path_ +
              "-shm: SQLite's shared memory could not be written (SIGBUS on its mapping: the "
              "file made immutable, or its filesystem full or read-only)";
  }
  for (const FileIdentity& file : files_) {
    if (!broken_.empty()) break;
    struct stat status;
    if (::stat(file.path.c_str(), &status) != 0) {
      broken_state_ = "deleted";
      broken_ = file.path + ": deleted while the server had it open";
    } else if (static_cast<uint64_t>(status.st_dev) != file.device ||
               static_cast<uint64_t>(status.st_ino) != file.inode) {
      broken_state_ = "replaced";
      broken_ = file.path + ": replaced by another file while the server had it open";
    }
  }
  if (broken_.empty()) return Status::Ok();
  // Once: from here every call fails with this message, without a line each.
  LOG(ERROR) << broken_ << "; nothing more is stored or read until the server is restarted";
  return Status::Unavailable(broken_ + "; restart the server once the database is restored");
}

StoreHealth SqliteStore::Health() {
  StoreHealth health;
  struct statvfs disk;
  if (::statvfs(DirectoryOf(path_).c_str(), &disk) == 0) {
    health.free_bytes = static_cast<int64_t>(disk.f_bavail) * static_cast<int64_t>(disk.f_frsize);
  }
  const bool writable = ::access(path_.c_str(), W_OK) == 0 && (disk.f_flag & ST_RDONLY) == 0;
  std::string last_write_error;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const Status files = CheckFilesLocked();
    if (!files.ok()) {
      health.state = broken_state_;
      health.message = files.message();
      return health;
    }
    last_write_error = last_write_error_;
  }
  const Status counted = Count(&health.calibrations);
  if (!counted.ok()) {
    health.state = "unavailable";
    health.message = counted.message();
  } else if (!writable) {
    health.state = "read_only";
    health.message = path_ + ": the database or its filesystem is read-only";
  } else if (health.free_bytes >= 0 && health.free_bytes < min_free_bytes_) {
    health.state = "disk_full";
    health.message = DirectoryOf(path_) + ": " + std::to_string(health.free_bytes) +
                     " bytes free, less than the " + std::to_string(min_free_bytes_) +
                     " the store needs (--min_free_mb)";
  } else if (!last_write_error.empty()) {
    health.state = "write_failed";
    health.message = "the last commit failed: " + last_write_error;
  } else {
    health.ok = true;
    health.state = "ok";
  }
  return health;
}

}  // namespace ironfit
