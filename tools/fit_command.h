// `ironfit fit`: read samples, calibrate each IMU, print the report, write the outputs.
#ifndef IRONFIT_TOOLS_FIT_COMMAND_H_
#define IRONFIT_TOOLS_FIT_COMMAND_H_

#include <string>
#include <vector>

#include "common/status.h"
#include "solver/quality_gates.h"

namespace ironfit {

// arguments: samples files, or directories of .csv files. Returns the process exit status
// (interface.md): with several files, the worst of them.
int RunFitCommand(const std::vector<std::string>& arguments);

// The quality gates the flags give (shared with the service).
Status GatesFromFlags(QualityGates* gates);

// The flags of `fit`, for `ironfit help`.
const char* FitUsage();

}  // namespace ironfit

#endif  // IRONFIT_TOOLS_FIT_COMMAND_H_
