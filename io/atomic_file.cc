#include "io/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <vector>

namespace ironfit {
namespace {

Status Failure(const std::string& path, const char* what) {
  return Status::BadInput(path + ": cannot " + what + ": " + std::strerror(errno));
}

}  // namespace

Status WriteFileAtomically(const std::string& path, const std::string& contents) {
  if (path == "-") {
    std::cout << contents << std::flush;
    return std::cout ? Status::Ok() : Status::BadInput("stdout: write failed");
  }
  // mkstemp in the target's directory: rename() is atomic only within one file system.
  std::vector<char> temp_name(path.begin(), path.end());
  const std::string suffix = ".tmp.XXXXXX";
  temp_name.insert(temp_name.end(), suffix.begin(), suffix.end());
  temp_name.push_back('\0');
  const int fd = mkstemp(temp_name.data());
  if (fd < 0) return Failure(path, "create");
  const std::string temp(temp_name.data());
  const char* data = contents.data();
  std::size_t left = contents.size();
  while (left > 0) {
    const ssize_t written = write(fd, data, left);
    if (written < 0) {
      if (errno == EINTR) continue;
      Status status = Failure(path, "write");
      close(fd);
      unlink(temp.c_str());
      return status;
    }
    data += written;
    left -= static_cast<std::size_t>(written);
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
