#include "io/file_bytes.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "common/utf8.h"

namespace ironfit {
namespace {

ReadWholeFileHook read_hook = nullptr;

std::int64_t ModificationNs(const struct stat& status) {
  return static_cast<std::int64_t>(status.st_mtim.tv_sec) * 1000000000 + status.st_mtim.tv_nsec;
}

Status Changed(const std::string& shown, const char* how) {
  return Status::BadInput(shown + ": the file " + how +
                          " while it was read (is a logger still writing it?): read it again "
                          "once it is complete, or read a copy");
}

Status CannotRead(const std::string& shown, int error) {
  return Status::BadInput(shown + ": cannot read: " + std::strerror(error));
}

}  // namespace

FileBytes::~FileBytes() { Release(); }

void FileBytes::Release() {
  UnregisterGuardedMapping(guard_slot_);
  guard_slot_ = kNoSlot;
  if (mapping_ != nullptr) munmap(mapping_, mapped_length_);
  mapping_ = nullptr;
  mapped_length_ = 0;
  if (fd_ >= 0) close(fd_);
  fd_ = -1;
  copy_.clear();
  view_ = {};
}

// The mapping, watched by the SIGBUS guard; a copy by pread (one byte more than the file should
// hold: reading it means the file grew) when the guard has no slot left.
Status FileBytes::MapOrCopy(std::size_t size) {
  if (size == 0) return Status::Ok();
  void* mapping = mmap(nullptr, size, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd_, 0);
  if (mapping != MAP_FAILED) {
    guard_slot_ = RegisterGuardedMapping(mapping, size);
    if (guard_slot_ != kNoSlot) {
      mapping_ = static_cast<char*>(mapping);
      mapped_length_ = size;
      view_ = std::string_view(mapping_, size);
      return Status::Ok();
    }
    munmap(mapping, size);
  }
  copy_.resize(size + 1);
  std::size_t done = 0;
  while (done < copy_.size()) {
    const ssize_t n =
        pread(fd_, copy_.data() + done, copy_.size() - done, static_cast<off_t>(done));
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return CannotRead(shown_, errno);
    if (n == 0) break;
    done += static_cast<std::size_t>(n);
  }
  if (done < size) return Changed(shown_, "shrank");
  if (done > size) return Changed(shown_, "grew");
  view_ = std::string_view(copy_.data(), size);
  return Status::Ok();
}

Status FileBytes::CheckUnchanged() const {
  if (fd_ < 0) return Status::Ok();
  if (GuardedMappingWasHit(guard_slot_)) return Changed(shown_, "shrank");
  struct stat now = {};
  if (fstat(fd_, &now) != 0) return CannotRead(shown_, errno);
  if (now.st_size < opened_size_) return Changed(shown_, "shrank");
  if (now.st_size > opened_size_) return Changed(shown_, "grew");
  if (ModificationNs(now) != opened_mtime_ns_) return Changed(shown_, "changed");
  return Status::Ok();
}

Status ReadWholeFile(const std::string& path, std::string* bytes, bool* is_regular) {
  FileBytes file;
  Status status = ReadWholeFile(path, &file, is_regular);
  bytes->assign(file.view());
  if (status.ok()) status = file.CheckUnchanged();
  return status;
}

Status ReadWholeFile(const std::string& path, FileBytes* bytes, bool* is_regular) {
  bytes->Release();
  bytes->shown_ = PrintableUtf8(path);
  *is_regular = false;
  // A FIFO is not opened here: its opening pairs it with a writer, and the stream reader's own
  // opening would then wait for another one (a hang, found by tests/file_bytes_test.cc).
  struct stat first = {};
  if (stat(path.c_str(), &first) == 0 && !S_ISREG(first.st_mode) && !S_ISDIR(first.st_mode)) {
    return Status::Ok();
  }
  bytes->fd_ = open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (bytes->fd_ < 0) {
    return Status::BadInput(bytes->shown_ + ": cannot open: " + std::strerror(errno));
  }
  struct stat opened = {};
  if (fstat(bytes->fd_, &opened) != 0) return CannotRead(bytes->shown_, errno);
  if (S_ISDIR(opened.st_mode)) return Status::BadInput(bytes->shown_ + ": is a directory");
  if (!S_ISREG(opened.st_mode)) return Status::Ok();
  *is_regular = true;
  bytes->opened_size_ = opened.st_size;
  bytes->opened_mtime_ns_ = ModificationNs(opened);
  if (read_hook != nullptr) read_hook(path);
  return bytes->MapOrCopy(static_cast<std::size_t>(opened.st_size));
}

void SetReadWholeFileHookForTesting(ReadWholeFileHook hook) { read_hook = hook; }

}  // namespace ironfit
