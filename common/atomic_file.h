// Writing output files so that each is either complete or not there at all, never over an
// input, and so that the outputs of one run are replaced together.
//
// A file is written to a temporary file beside it (same directory, so that rename() is atomic)
// and renamed into place: an interrupted run, a full disk or a failed write never leaves a
// truncated file and never damages an existing one. The temporary file is removed on a write
// error and, once InstallOutputCleanup has run, on SIGINT, SIGTERM and SIGHUP too (SIGKILL can
// leave a stale "NAME.tmp.XXXXXX" behind, but never touches NAME).
//
// Several files that belong together (one run's JSON, header, report, plots: OutputSet) are all
// written to temporaries first and renamed only once every one of them is complete. What that
// can and cannot guarantee, since POSIX renames one file at a time:
//  - any failure before OutputSet::Commit (a write error, a full disk, a refused output, a
//    signal) leaves every old file as it was and no temporary file;
//  - SIGINT, SIGTERM and SIGHUP are held during the renames and act once the last is done, so
//    an interrupted run leaves the whole new set;
//  - SIGKILL or a power loss in the renames themselves (microseconds, no data written) can
//    leave some files new and the rest old, with the rest's temporaries beside them. Commit
//    renames in the order the files were staged, so the caller stages the file that others
//    read first as the set's commit marker last (the run's calibration JSON): a new marker
//    means the whole set is new;
//  - a rename that fails (the target turned into a directory meanwhile) stops the commit: the
//    message names the files already replaced, and the remaining temporaries are removed.
#ifndef IRONFIT_COMMON_ATOMIC_FILE_H_
#define IRONFIT_COMMON_ATOMIC_FILE_H_

#include <functional>
#include <string>
#include <vector>

#include "common/status.h"

namespace ironfit {

// "-" writes stdout. One OutputSet of one file.
Status WriteFileAtomically(const std::string& path, const std::string& contents);

// The outputs of one run, replaced together (see above). Not thread-safe; one set per run.
class OutputSet {
 public:
  OutputSet() = default;
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;
  // Removes the temporaries of a set that was not committed.
  ~OutputSet();

  // Writes `contents` to a temporary file beside `path`, complete and synced. "-" (stdout) and
  // a target that exists and is not a regular file (/dev/null, a FIFO: renaming over a device
  // node would replace it for everyone) are kept and written in place at Commit. A directory
  // is refused.
  Status Stage(const std::string& path, const std::string& contents);
  // A file of an earlier run that this set no longer has (a plot): removed at Commit, after the
  // files staged so far are renamed and before the ones staged later.
  void RemoveAtCommit(const std::string& path);
  // Renames every staged file into place, in staging order; on failure see above. After a
  // Stage that failed, replaces nothing and returns that failure.
  Status Commit();

 private:
  struct Entry {
    std::string path;
    std::string temp;      // Empty: written in place at Commit (or a removal).
    std::string contents;  // What an in-place target gets.
    bool remove = false;   // RemoveAtCommit.
  };
  void Discard();
  std::vector<Entry> entries_;
  Status stage_failure_;  // The first Stage that failed.
};

// For tests: called by every OutputSet::Commit once all its files are staged and before the
// first rename; a failure it returns fails the commit as a write error would (the old files
// kept, the temporaries removed). nullptr: none.
void SetOutputCommitHookForTesting(std::function<Status()> hook);

// Installs the signal handlers that remove the temporary files being written before the
// signal ends the process (with the signal's own status), and ignores SIGXFSZ so that a
// file-size limit is a write error like a full disk. Call once, early in main.
void InstallOutputCleanup();

// Whether the two paths name the same existing file (same device and inode), whatever the
// spelling; "-" is never a file.
bool SameFile(const std::string& a, const std::string& b);

}  // namespace ironfit

#endif  // IRONFIT_COMMON_ATOMIC_FILE_H_
