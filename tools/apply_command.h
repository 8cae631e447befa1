// `ironfit apply --calibration=CAL.json [--output=OUT.csv] SAMPLES.csv`: the calibration applied
// to every row of a samples file of the same sensor (io/applied_csv.h says what is written).
#ifndef IRONFIT_TOOLS_APPLY_COMMAND_H_
#define IRONFIT_TOOLS_APPLY_COMMAND_H_

#include <string>
#include <vector>

namespace ironfit {

// Returns the process exit status (interface.md).
int RunApplyCommand(const std::vector<std::string>& files);

// The flags of `apply`, for `ironfit help`.
const char* ApplyUsage();

}  // namespace ironfit

#endif  // IRONFIT_TOOLS_APPLY_COMMAND_H_
