// A file whose format says what its values are worth (a MotionCal stream in 0.1 µT, a PX4 ULog
// in gauss, a CSV header naming µT): read in that unit unless the user described the sensor,
// and refused when the user's description contradicts it.
#ifndef IRONFIT_PIPELINE_DECLARED_UNITS_H_
#define IRONFIT_PIPELINE_DECLARED_UNITS_H_

#include "common/status.h"
#include "io/samples_csv.h"
#include "pipeline/fit_parameters.h"
#include "sensors/sensor_chain.h"

namespace ironfit {

// The chain to read `table` with: settings.chain when the table declares no unit or the sensor
// flags agree with it (the same µT per value), a generic chain of the declared µT per value when
// no sensor flag was given (FitSettings::sensor_flags); else BadInput naming the file, its unit
// and the flags that do not apply.
Status ChainForTable(const SampleTable& table, const FitSettings& settings, SensorChain* chain);

}  // namespace ironfit

#endif  // IRONFIT_PIPELINE_DECLARED_UNITS_H_
