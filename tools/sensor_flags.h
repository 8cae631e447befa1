// Flags that several commands share: the sensor chain, the local field, the truth file, the
// CSV columns.
#ifndef IRONFIT_TOOLS_SENSOR_FLAGS_H_
#define IRONFIT_TOOLS_SENSOR_FLAGS_H_

#include <gflags/gflags.h>

#include "common/status.h"
#include "pipeline/fit_parameters.h"
#include "sensors/sensor_chain.h"

DECLARE_string(sensor);
DECLARE_string(asa);
DECLARE_int32(ak8963_bits);
DECLARE_double(sensitivity_ut);
DECLARE_double(input_scale);
DECLARE_double(field_ut);
DECLARE_string(truth);
DECLARE_string(columns);
DECLARE_string(imu_column);
DECLARE_string(hofl_column);

namespace ironfit {

// The parameters of a calibration as these flags (and fit's --model, --loss) give them.
FitParameters FitParametersFromFlags();

// The sensor chain the flags describe.
Status SensorFromFlags(SensorChain* chain);

}  // namespace ironfit

#endif  // IRONFIT_TOOLS_SENSOR_FLAGS_H_
