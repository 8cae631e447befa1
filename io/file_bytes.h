// A whole input file mapped into memory, refused with a clear message when it changes while it
// is read.
//
// A mapped file that another process truncates would kill the reader with SIGBUS when it touches
// a page past the new end (tried: a 247 MB CSV truncated during `fit`, exit 135 and no message);
// io/sigbus_guard.h turns that page into zeros and a mark, and CheckUnchanged() into a message.
// Why a mapping and not read(2): the copy out of the page cache cost 20 ms of an 85 ms read of
// 1M CSV rows here.
#ifndef IRONFIT_IO_FILE_BYTES_H_
#define IRONFIT_IO_FILE_BYTES_H_

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "common/status.h"
#include "io/sigbus_guard.h"

namespace ironfit {

// A regular file's bytes, valid while this lives. Until CheckUnchanged() has said Ok they may be
// a mix of versions (a logger still writing) or end in zeros (a truncation): use them, then ask.
class FileBytes {
 public:
  FileBytes() = default;
  ~FileBytes();
  FileBytes(const FileBytes&) = delete;
  FileBytes& operator=(const FileBytes&) = delete;

  std::string_view view() const { return view_; }
  // Call once the bytes have been used: BadInput naming the file when it shrank, grew or was
  // rewritten (size or modification time differ from when it was opened) since it was opened.
  Status CheckUnchanged() const;

 private:
  friend Status ReadWholeFile(const std::string& path, FileBytes* bytes, bool* is_regular);
  void Release();
  Status MapOrCopy(std::size_t size);

  std::string shown_;  // the path, printable
  int fd_ = -1;
  std::int64_t opened_size_ = 0;
  std::int64_t opened_mtime_ns_ = 0;
  char* mapping_ = nullptr;
  std::size_t mapped_length_ = 0;
  int guard_slot_ = kNoSlot;
  std::string copy_;  // the bytes read by pread when every guard slot is taken
  std::string_view view_;
};

// Opens the regular file at `path` into *bytes. BadInput naming the file when it cannot be opened
// or read or is a directory. *is_regular is false (nothing read, Ok) for a pipe, a device or other
// non-regular file, which the caller reads as a stream.
Status ReadWholeFile(const std::string& path, FileBytes* bytes, bool* is_regular);
// The same into a string (a copy, already checked with CheckUnchanged), for callers that keep it.
Status ReadWholeFile(const std::string& path, std::string* bytes, bool* is_regular);

// For tests only: called with the path once the file's size is known and before it is mapped, so
// that a test can shrink, grow or rewrite it at exactly that moment (the race with a logger made
// deterministic). nullptr (the default) for none; not thread-safe.
using ReadWholeFileHook = void (*)(const std::string& path);
void SetReadWholeFileHookForTesting(ReadWholeFileHook hook);

}  // namespace ironfit

#endif  // IRONFIT_IO_FILE_BYTES_H_
