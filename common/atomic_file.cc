#include "common/atomic_file.h"

#include <fcntl.h>
#include <pthread.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <vector>

namespace ironfit {
namespace {

Status Failure(const std::string& path, const char* what) {
  return Status::BadInput(path + ": cannot " + what + ": " + std::strerror(errno));
}

// The temporary file being written, for the signal handler: a fixed buffer and a flag, since
// a handler may only touch what is async-signal-safe (no std::string, no locks). One output is
// written at a time.
constexpr std::size_t kMaxTempPath = 4096;
char g_temp_path[kMaxTempPath];
volatile std::sig_atomic_t g_temp_active = 0;

void RegisterTemp(const std::string& path) {
  if (path.size() >= kMaxTempPath) return;  // Too long to register: cleanup is best effort.
  std::memcpy(g_temp_path, path.c_str(), path.size() + 1);
  g_temp_active = 1;
}

void UnregisterTemp() { g_temp_active = 0; }

extern "C" void RemoveTempAndDie(int signal_number) {
  if (g_temp_active) unlink(g_temp_path);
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

}  // namespace

void InstallOutputCleanup() {
  for (int signal_number : {SIGINT, SIGTERM, SIGHUP}) {
    struct sigaction action {};
    action.sa_handler = RemoveTempAndDie;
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

Status WriteFileAtomically(const std::string& path, const std::string& contents) {
  if (path == "-") {
    std::cout << contents << std::flush;
    return std::cout ? Status::Ok() : Status::BadInput("stdout: write failed");
  }
  // A target that exists and is not a regular file (/dev/null, /dev/stdout, a FIFO) is written
  // in place: renaming a file over a device node would replace the device for everyone.
  struct stat target;
  if (stat(path.c_str(), &target) == 0 && !S_ISREG(target.st_mode)) {
    if (S_ISDIR(target.st_mode)) {
      errno = EISDIR;
      return Failure(path, "write");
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
  // mkstemp in the target's directory: rename() is atomic only within one file system.
  std::vector<char> temp_name(path.begin(), path.end());
  const std::string suffix = ".tmp.XXXXXX";
  temp_name.insert(temp_name.end(), suffix.begin(), suffix.end());
  temp_name.push_back('\0');
  // The cleanup signals wait while the file is made and registered: one arriving between
  // mkstemp and RegisterTemp would leave a temporary file that no handler knows of.
  sigset_t cleanup_signals, previous_mask;
  sigemptyset(&cleanup_signals);
  for (int signal_number : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&cleanup_signals, signal_number);
  pthread_sigmask(SIG_BLOCK, &cleanup_signals, &previous_mask);
  const int fd = mkstemp(temp_name.data());
  const std::string temp(temp_name.data());
  if (fd >= 0) RegisterTemp(temp);
  pthread_sigmask(SIG_SETMASK, &previous_mask, nullptr);
  if (fd < 0) return Failure(path, "create");
  // Unregistered once the temporary file is gone: unlinked on failure or renamed into place.
  struct Unregister {
    ~Unregister() { UnregisterTemp(); }
  } unregister;
  if (!WriteAll(fd, contents)) {
    Status status = Failure(path, "write");
    close(fd);
    unlink(temp.c_str());
    return status;
  }
  // mkstemp creates 0600; an output file should be as readable as any other the user writes.
  const mode_t mask = umask(0);
  umask(mask);
  fchmod(fd, 0666 & ~mask);
  const bool synced = fsync(fd) == 0;
  const bool closed = close(fd) == 0;
  if (!synced || !closed) {
    Status status = Failure(path, "write");
    unlink(temp.c_str());
    return status;
  }
  if (rename(temp.c_str(), path.c_str()) != 0) {
    Status status = Failure(path, "replace");
    unlink(temp.c_str());
    return status;
  }
  return Status::Ok();
}

}  // namespace ironfit
