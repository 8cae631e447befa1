#include "common/atomic_file.h"

#include <fcntl.h>
#include <pthread.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <set>
#include <utility>

namespace ironfit {
namespace {

Status Failure(const std::string& path, const char* what) {
  return Status::BadInput(path + ": cannot " + what + ": " + std::strerror(errno));
}

// The temporary files being written, for the signal handler: a fixed table of C strings, since
// a handler may only touch what is async-signal-safe (no std::string, no locks; lock-free
// atomics are). A set of more files than this is cleaned up on a signal as far as the table
// goes; its other temporaries are still removed on every error path.
constexpr std::size_t kMaxTemps = 256;
std::atomic<char*> g_temps[kMaxTemps];

std::function<Status()>& CommitHook() {
  static std::function<Status()> hook;
  return hook;
}

// Holds SIGINT, SIGTERM and SIGHUP in this thread while it lives: around a table change, so
// that no signal finds a temporary file that no slot knows of, and around a commit's renames.
class HeldCleanupSignals {
 public:
  HeldCleanupSignals() {
    sigset_t signals;
    sigemptyset(&signals);
    for (int signal_number : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&signals, signal_number);
    pthread_sigmask(SIG_BLOCK, &signals, &previous_);
  }
  ~HeldCleanupSignals() { pthread_sigmask(SIG_SETMASK, &previous_, nullptr); }

 private:
  sigset_t previous_;
};

void RegisterTemp(const std::string& path) {
  char* copy = strdup(path.c_str());
  for (std::atomic<char*>& slot : g_temps) {
    char* empty = nullptr;
    if (copy != nullptr && slot.compare_exchange_strong(empty, copy)) return;
  }
  std::free(copy);  // The table is full: cleanup on a signal is best effort.
}

void UnregisterTemp(const std::string& path) {
  for (std::atomic<char*>& slot : g_temps) {
    char* held = slot.load();
    if (held != nullptr && path == held && slot.compare_exchange_strong(held, nullptr)) {
      std::free(held);
      return;
    }
  }
}

extern "C" void RemoveTempsAndDie(int signal_number) {
  for (std::atomic<char*>& slot : g_temps) {
    char* held = slot.load();
    if (held != nullptr) unlink(held);
  }
  // The default action, so that the parent sees the signal in the exit status.
  std::signal(signal_number, SIG_DFL);
  raise(signal_number);
}

// All of contents to fd; false with errno set on a failed write (a full disk, EFBIG).
bool WriteAll(int fd, const std::string& contents) {
  const char* data = contents.data();
  std::size_t left = contents.size();
  while (left > 0) {
    const ssize_t written = write(fd, data, left);
    if (written < 0 && errno == EINTR) continue;
    if (written < 0) return false;
    data += written;
    left -= static_cast<std::size_t>(written);
  }
  return true;
}

// A target that is there and is not a regular file, written as it is (see Stage).
Status WriteInPlace(const std::string& path, const std::string& contents) {
  if (path == "-") {
    std::cout << contents << std::flush;
    return std::cout ? Status::Ok() : Status::BadInput("stdout: write failed");
  }
  const int fd = open(path.c_str(), O_WRONLY);
  if (fd < 0) return Failure(path, "open");
  if (!WriteAll(fd, contents)) {
    Status status = Failure(path, "write");
    close(fd);
    return status;
  }
  return close(fd) == 0 ? Status::Ok() : Failure(path, "write");
}

// `contents` in a new, synced temporary file beside `path`, registered for the signal handler:
// its name in *temp.
Status WriteTemp(const std::string& path, const std::string& contents, std::string* temp) {
  // mkstemp in the target's directory: rename() is atomic only within one file system.
  std::string pattern = path + ".tmp.XXXXXX";
  int fd = -1;
  {
    const HeldCleanupSignals held;
    fd = mkstemp(pattern.data());
    if (fd >= 0) RegisterTemp(pattern);
  }
  if (fd < 0) return Failure(path, "create");
  *temp = pattern;
  // mkstemp creates 0600; an output file should be as readable as any other the user writes.
  const mode_t mask = umask(0);
  umask(mask);
  fchmod(fd, 0666 & ~mask);
  int error = 0;  // The errno of the first step that failed, for the message.
  if (!WriteAll(fd, contents) || fsync(fd) != 0) error = errno;
  if (close(fd) != 0 && error == 0) error = errno;
  if (error == 0) return Status::Ok();
  errno = error;
  return Failure(path, "write");  // The caller removes *temp.
}

// Syncs a directory after renames into it, so that the new names survive a power loss too.
void SyncDirectoryOf(const std::string& path) {
  const std::size_t slash = path.rfind('/');
  const std::string dir = slash == std::string::npos ? "." : path.substr(0, slash + 1);
  const int fd = open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) return;  // Best effort: the files themselves are whole either way.
  fsync(fd);
  close(fd);
}

}  // namespace

void SetOutputCommitHookForTesting(std::function<Status()> hook) { CommitHook() = std::move(hook); }

OutputSet::~OutputSet() { Discard(); }

void OutputSet::Discard() {
  for (Entry& entry : entries_) {
    if (entry.temp.empty()) continue;
    unlink(entry.temp.c_str());
    const HeldCleanupSignals held;
    UnregisterTemp(entry.temp);
  }
  entries_.clear();
}

Status OutputSet::Stage(const std::string& path, const std::string& contents) {
  Entry entry;
  entry.path = path;
  struct stat target;
  if (path != "-" && stat(path.c_str(), &target) == 0 && S_ISDIR(target.st_mode)) {
    errno = EISDIR;
    const Status status = Failure(path, "write");
    if (stage_failure_.ok()) stage_failure_ = status;
    return status;
  }
  if (path == "-" || (stat(path.c_str(), &target) == 0 && !S_ISREG(target.st_mode))) {
    entry.contents = contents;
  } else {
    std::string temp;
    const Status status = WriteTemp(path, contents, &temp);
    // A temporary that failed is kept for Discard to remove, never for Commit to rename.
    if (!temp.empty()) entries_.push_back({path, temp, "", false});
    if (!status.ok() && stage_failure_.ok()) stage_failure_ = status;
    return status;
  }
  entries_.push_back(std::move(entry));
  return Status::Ok();
}

void OutputSet::RemoveAtCommit(const std::string& path) {
  Entry entry;
  entry.path = path;
  entry.remove = true;
  entries_.push_back(std::move(entry));
}

Status OutputSet::Commit() {
  if (!stage_failure_.ok()) {
    Discard();
    return stage_failure_;
  }
  if (CommitHook()) {
    const Status status = CommitHook()();
    if (!status.ok()) {
      Discard();
      return status;
    }
  }
  std::string replaced;  // For the message of a rename that fails midway.
  std::set<std::string> renamed;
  Status status;
  {
    const HeldCleanupSignals held;  // A Ctrl-C now acts once the set is whole.
    for (Entry& entry : entries_) {
      if (!status.ok()) break;
      if (entry.remove) {
        if (unlink(entry.path.c_str()) != 0 && errno != ENOENT)
          status = Failure(entry.path, "remove");
      } else if (entry.temp.empty()) {
        status = WriteInPlace(entry.path, entry.contents);
      } else if (rename(entry.temp.c_str(), entry.path.c_str()) != 0) {
        status = Failure(entry.path, "replace");
      } else {
        UnregisterTemp(entry.temp);
        entry.temp.clear();
        renamed.insert(entry.path);
        replaced += (replaced.empty() ? "" : ", ") + entry.path;
      }
    }
  }
  for (const std::string& path : renamed) SyncDirectoryOf(path);
  Discard();
  if (!status.ok() && !replaced.empty()) {
    return Status::BadInput(status.message() + " (already replaced: " + replaced + ")");
  }
  return status;
}

Status WriteFileAtomically(const std::string& path, const std::string& contents) {
  OutputSet set;
  const Status status = set.Stage(path, contents);
  return status.ok() ? set.Commit() : status;
}

void InstallOutputCleanup() {
  for (int signal_number : {SIGINT, SIGTERM, SIGHUP}) {
    struct sigaction action {};
    action.sa_handler = RemoveTempsAndDie;
    sigemptyset(&action.sa_mask);
    sigaction(signal_number, &action, nullptr);
  }
  std::signal(SIGXFSZ, SIG_IGN);  // write() then fails with EFBIG, handled like ENOSPC.
}

bool SameFile(const std::string& a, const std::string& b) {
  struct stat sa, sb;
  return a != "-" && b != "-" && stat(a.c_str(), &sa) == 0 && stat(b.c_str(), &sb) == 0 &&
         sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

}  // namespace ironfit
