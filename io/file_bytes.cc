#include "io/file_bytes.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "common/utf8.h"

namespace ironfit {
namespace {

// Closes the descriptor on every path out.
class FileDescriptor {
 public:
  explicit FileDescriptor(int fd) : fd_(fd) {}
  ~FileDescriptor() {
    if (fd_ >= 0) close(fd_);
  }
  FileDescriptor(const FileDescriptor&) = delete;
  FileDescriptor& operator=(const FileDescriptor&) = delete;
  int get() const { return fd_; }

 private:
  int fd_;
};

ReadWholeFileHook read_hook = nullptr;

bool SameVersion(const struct stat& before, const struct stat& after) {
  return before.st_size == after.st_size && before.st_mtim.tv_sec == after.st_mtim.tv_sec &&
         before.st_mtim.tv_nsec == after.st_mtim.tv_nsec;
}

Status Changed(const std::string& shown, const char* how) {
  return Status::BadInput(shown + ": the file " + how +
                          " while it was read (is a logger still writing it?): read it again "
                          "once it is complete, or read a copy");
}

}  // namespace

Status ReadWholeFile(const std::string& path, std::string* bytes, bool* is_regular) {
  const std::string shown = PrintableUtf8(path);
  bytes->clear();
  *is_regular = false;
  // A FIFO is not opened here: its opening pairs it with a writer, and the stream reader's own
  // opening would then wait for another one (a hang, found by tests/file_bytes_test.cc).
  struct stat first = {};
  if (stat(path.c_str(), &first) == 0 && !S_ISREG(first.st_mode) && !S_ISDIR(first.st_mode)) {
    return Status::Ok();
  }
  const FileDescriptor fd(open(path.c_str(), O_RDONLY | O_CLOEXEC));
  if (fd.get() < 0) return Status::BadInput(shown + ": cannot open: " + std::strerror(errno));
  struct stat before = {};
  if (fstat(fd.get(), &before) != 0) {
    return Status::BadInput(shown + ": cannot read: " + std::strerror(errno));
  }
  if (S_ISDIR(before.st_mode)) return Status::BadInput(shown + ": is a directory");
  if (!S_ISREG(before.st_mode)) return Status::Ok();
  *is_regular = true;
  const std::size_t size = static_cast<std::size_t>(before.st_size);
  if (read_hook != nullptr) read_hook(path);
  // One byte more than the file should hold: reading it means the file grew.
  bytes->resize(size + 1);
  std::size_t done = 0;
  while (done < bytes->size()) {
    const ssize_t got = read(fd.get(), bytes->data() + done, bytes->size() - done);
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) return Status::BadInput(shown + ": cannot read: " + std::strerror(errno));
    if (got == 0) break;
    done += static_cast<std::size_t>(got);
  }
  if (done < size) return Changed(shown, "shrank");
  if (done > size) return Changed(shown, "grew");
  bytes->resize(size);
  struct stat after = {};
  if (fstat(fd.get(), &after) != 0 || !SameVersion(before, after)) {
    return Changed(shown, "changed");
  }
  return Status::Ok();
}

void SetReadWholeFileHookForTesting(ReadWholeFileHook hook) { read_hook = hook; }

}  // namespace ironfit
