#include "io/file_bytes.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <vector>

#include "common/parallel_for.h"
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

// pread of [from, to) into data + from until done or the file ends; the errno of a failure, else
// 0, with *got the bytes read.
int ReadRange(int fd, std::size_t from, std::size_t to, char* data, std::size_t* got) {
  *got = 0;
  while (from + *got < to) {
    const ssize_t n =
        pread(fd, data + from + *got, to - from - *got, static_cast<off_t>(from + *got));
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return errno;
    if (n == 0) break;
    *got += static_cast<std::size_t>(n);
  }
  return 0;
}

}  // namespace

FileBytes::~FileBytes() {
  if (data_ != nullptr) munmap(data_, capacity_);
}

bool FileBytes::Reserve(std::size_t capacity) {
  if (data_ != nullptr) munmap(data_, capacity_);
  data_ = nullptr;
  capacity_ = size_ = 0;
  void* memory = mmap(nullptr, std::max<std::size_t>(capacity, 1), PROT_READ | PROT_WRITE,
                      MAP_PRIVATE | MAP_ANONYMOUS | MAP_POPULATE, -1, 0);
  if (memory == MAP_FAILED) return false;
  data_ = static_cast<char*>(memory);
  capacity_ = std::max<std::size_t>(capacity, 1);
  return true;
}

Status ReadWholeFile(const std::string& path, std::string* bytes, bool* is_regular) {
  FileBytes file;
  const Status status = ReadWholeFile(path, &file, is_regular);
  bytes->assign(file.view());
  return status;
}

Status ReadWholeFile(const std::string& path, FileBytes* bytes, bool* is_regular) {
  const std::string shown = PrintableUtf8(path);
  bytes->set_size(0);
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
  if (!bytes->Reserve(size + 1)) {
    return Status::BadInput(shown + ": cannot read: no memory for " + std::to_string(size) +
                            " bytes");
  }
  // The copy out of the page cache is the cost of read(2) over a mapping: spread over the
  // threads (pread of one range each, 4 MB at least) it costs what the parse's first pass does.
  std::vector<std::size_t> got_in_range(ParallelForThreads(size, ParallelThreads(), 1 << 22), 0);
  std::vector<int> error_in_range(got_in_range.size(), 0);
  const std::size_t per_range = (size + got_in_range.size() - 1) / got_in_range.size();
  ParallelFor(
      got_in_range.size(), static_cast<int>(got_in_range.size()),
      [&](int, std::size_t begin, std::size_t end) {
        for (std::size_t k = begin; k < end; ++k) {
          const std::size_t from = k * per_range, to = std::min(size, from + per_range);
          error_in_range[k] = ReadRange(fd.get(), from, to, bytes->data(), &got_in_range[k]);
        }
      },
      /*min_per_thread=*/1);
  std::size_t done = 0;
  for (std::size_t k = 0; k < got_in_range.size(); ++k) {
    if (error_in_range[k] != 0) {
      return Status::BadInput(shown + ": cannot read: " + std::strerror(error_in_range[k]));
    }
    done += got_in_range[k];
  }
  // One byte more than the file should hold: reading it means the file grew.
  if (done == size) {
    std::size_t extra = 0;
    const int error = ReadRange(fd.get(), size, size + 1, bytes->data(), &extra);
    if (error != 0) return Status::BadInput(shown + ": cannot read: " + std::strerror(error));
    done += extra;
  }
  if (done < size) return Changed(shown, "shrank");
  if (done > size) return Changed(shown, "grew");
  bytes->set_size(size);
  struct stat after = {};
  if (fstat(fd.get(), &after) != 0 || !SameVersion(before, after)) {
    return Changed(shown, "changed");
  }
  return Status::Ok();
}

void SetReadWholeFileHookForTesting(ReadWholeFileHook hook) { read_hook = hook; }

}  // namespace ironfit
