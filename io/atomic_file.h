// Writing an output file so that it is either complete or not there at all.
#ifndef IRONFIT_IO_ATOMIC_FILE_H_
#define IRONFIT_IO_ATOMIC_FILE_H_

#include <string>

#include "common/status.h"

namespace ironfit {

// Writes contents to a temporary file beside path and renames it into place, so an interrupted
// run never leaves a truncated file and never damages an existing one. "-" writes stdout.
Status WriteFileAtomically(const std::string& path, const std::string& contents);

}  // namespace ironfit

#endif  // IRONFIT_IO_ATOMIC_FILE_H_
