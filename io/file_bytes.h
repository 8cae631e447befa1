// A whole input file read into memory, refused with a clear message when it changes while it is
// read.
//
// Why not mmap: a mapped file that another process truncates kills the reader with SIGBUS when
// it touches a page past the new end (tried: a 247 MB CSV truncated during `fit`, exit 135 and
// no message). read(2) instead sees the short file as a short read, which is a message.
#ifndef IRONFIT_IO_FILE_BYTES_H_
#define IRONFIT_IO_FILE_BYTES_H_

#include <cstddef>
#include <string>
#include <string_view>

#include "common/status.h"

namespace ironfit {

// A file's bytes in anonymous memory mapped and populated in one call (MAP_POPULATE): a fresh
// std::string of a 12 MB file costs a memset and a page fault per 4 KB before read(2) even
// starts, 40 ms of a 1M-row read here, where the mapping costs one system call.
class FileBytes {
 public:
  FileBytes() = default;
  ~FileBytes();
  FileBytes(const FileBytes&) = delete;
  FileBytes& operator=(const FileBytes&) = delete;

  // Room for `capacity` bytes, the old contents gone; false when the memory is not there.
  bool Reserve(std::size_t capacity);
  char* data() { return data_; }
  std::size_t capacity() const { return capacity_; }
  void set_size(std::size_t size) { size_ = size; }
  std::string_view view() const { return std::string_view(data_, size_); }

 private:
  char* data_ = nullptr;
  std::size_t capacity_ = 0;
  std::size_t size_ = 0;
};

// Reads the regular file at `path` into *bytes. BadInput naming the file when it cannot be
// opened or read, is a directory, or shrinks, grows or is rewritten while it is read (size or
// modification time differ before and after). *is_regular is false (nothing read, Ok) for a
// pipe, a device or other non-regular file, which the caller reads as a stream.
Status ReadWholeFile(const std::string& path, FileBytes* bytes, bool* is_regular);
// The same into a string (a copy), for callers that keep the text.
Status ReadWholeFile(const std::string& path, std::string* bytes, bool* is_regular);

// For tests only: called with the path once the file's size is known and before it is read, so
// that a test can shrink, grow or rewrite it at exactly that moment (the race with a logger
// made deterministic). nullptr (the default) for none; not thread-safe.
using ReadWholeFileHook = void (*)(const std::string& path);
void SetReadWholeFileHookForTesting(ReadWholeFileHook hook);

}  // namespace ironfit

#endif  // IRONFIT_IO_FILE_BYTES_H_
