// The flags of `ironfit fit` that `ironfit live` takes too, with the same meaning: the model
// and loss, the outputs, and the checks of them all before any sample is read.
#ifndef IRONFIT_TOOLS_FIT_FLAGS_H_
#define IRONFIT_TOOLS_FIT_FLAGS_H_

#include <gflags/gflags.h>

#include "common/status.h"
#include "pipeline/fit_parameters.h"
#include "pipeline/output_paths.h"

DECLARE_string(model);
DECLARE_string(loss);
DECLARE_string(json);
DECLARE_string(header);
DECLARE_string(report);
DECLARE_string(plots);
DECLARE_string(ardupilot);
DECLARE_string(px4);
DECLARE_int32(compass_index);

namespace ironfit {

// The fit settings and output templates these flags and the sensor flags give; the checks
// behind each message, so that a typo does not wait for a long fit or a device turned by hand.
Status FitSettingsFromFlags(FitSettings* settings, OutputTemplates* outputs);

}  // namespace ironfit

#endif  // IRONFIT_TOOLS_FIT_FLAGS_H_
