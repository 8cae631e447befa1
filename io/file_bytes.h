// A whole input file read into memory, refused with a clear message when it changes while it is
// read.
//
// Why not mmap: a mapped file that another process truncates kills the reader with SIGBUS when
// it touches a page past the new end (tried: a 247 MB CSV truncated during `fit`, exit 135 and
// no message). read(2) instead sees the short file as a short read, which is a message.
#ifndef IRONFIT_IO_FILE_BYTES_H_
#define IRONFIT_IO_FILE_BYTES_H_

#include <string>

#include "common/status.h"

namespace ironfit {

// Reads the regular file at `path` into *bytes. BadInput naming the file when it cannot be
// opened or read, is a directory, or shrinks, grows or is rewritten while it is read (size or
// modification time differ before and after). *is_regular is false (nothing read, Ok) for a
// pipe, a device or other non-regular file, which the caller reads as a stream.
Status ReadWholeFile(const std::string& path, std::string* bytes, bool* is_regular);

// For tests only: called with the path once the file's size is known and before it is read, so
// that a test can shrink, grow or rewrite it at exactly that moment (the race with a logger
// made deterministic). nullptr (the default) for none; not thread-safe.
using ReadWholeFileHook = void (*)(const std::string& path);
void SetReadWholeFileHookForTesting(ReadWholeFileHook hook);

}  // namespace ironfit

#endif  // IRONFIT_IO_FILE_BYTES_H_
