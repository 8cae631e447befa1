// `--spacing_ut` for a whole table: each IMU's samples kept by solver/sample_spacing.h's rule,
// in file order, in the µT of the chain they are read with. `ironfit live` keeps the samples of
// its stream by the same rule, so `ironfit fit --spacing_ut=2` of its recording fits the samples
// live fitted.
#ifndef IRONFIT_PIPELINE_SPACED_SAMPLES_H_
#define IRONFIT_PIPELINE_SPACED_SAMPLES_H_

#include <cstdint>

#include "io/samples_csv.h"
#include "sensors/sensor_chain.h"

namespace ironfit {

// Removes the rows (values and every per-row member) that lie within spacing_ut of a row of
// the same IMU kept before them; returns how many. spacing_ut 0 keeps every row.
int64_t KeepSpacedSamples(double spacing_ut, const SensorChain& chain, SampleTable* table);

}  // namespace ironfit

#endif  // IRONFIT_PIPELINE_SPACED_SAMPLES_H_
