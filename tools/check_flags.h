// The flags `ironfit check` and `ironfit apply` share (check_command.cc): the inputs to judge and
// the gates to judge them by.
#ifndef IRONFIT_TOOLS_CHECK_FLAGS_H_
#define IRONFIT_TOOLS_CHECK_FLAGS_H_

#include <gflags/gflags.h>

#include <string>

#include "common/status.h"
#include "pipeline/check.h"

DECLARE_string(calibration);  // apply_command.cc

namespace ironfit {

// The calibration (--calibration), the samples file, the sensor and column flags given, for
// `command` ("check" or "apply").
CheckRequest CheckRequestFromFlags(const char* command, const std::string& samples);

// fit's quality gates (--max_rms_percent, ...) and --max_flagged_percent.
Status CheckGatesFromFlags(CheckGates* gates);

// The usage errors both commands share: one samples file and --calibration; `command` names
// the command in the message.
Status CheckCommandArguments(const char* command, const std::vector<std::string>& files);

}  // namespace ironfit

#endif  // IRONFIT_TOOLS_CHECK_FLAGS_H_
