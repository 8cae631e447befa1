// Writing an output file so that it is either complete or not there at all, and never over an
// input.
//
// A file is written to a temporary file beside it (same directory, so that rename() is atomic)
// and renamed into place: an interrupted run, a full disk or a failed write never leaves a
// truncated file and never damages an existing one. The temporary file is removed on a write
// error and, once InstallOutputCleanup has run, on SIGINT, SIGTERM and SIGHUP too (SIGKILL can
// leave a stale "NAME.tmp.XXXXXX" behind, but never touches NAME).
#ifndef IRONFIT_COMMON_ATOMIC_FILE_H_
#define IRONFIT_COMMON_ATOMIC_FILE_H_

#include <string>

#include "common/status.h"

namespace ironfit {

// "-" writes stdout.
Status WriteFileAtomically(const std::string& path, const std::string& contents);

// Installs the signal handlers that remove a temporary file being written before the signal
// ends the process (with the signal's own status), and ignores SIGXFSZ so that a file-size
// limit is a write error like a full disk. Call once, early in main.
void InstallOutputCleanup();

// Whether the two paths name the same existing file (same device and inode), whatever the
// spelling; "-" is never a file.
bool SameFile(const std::string& a, const std::string& b);

}  // namespace ironfit

#endif  // IRONFIT_COMMON_ATOMIC_FILE_H_
