// `ironfit synth`: a synthetic distorted sphere with known truth (solver/synthetic.h) turned
// into the files a user fits: the samples CSV as the sensor would give it (whole counts within
// the register, some saturated on request) and the truth file (docs/calibration-format.md).
#ifndef IRONFIT_PIPELINE_SYNTH_H_
#define IRONFIT_PIPELINE_SYNTH_H_

#include <cstddef>
#include <string>

#include "common/status.h"
#include "pipeline/fit_parameters.h"
#include "solver/synthetic.h"

namespace ironfit {

struct SynthRequest {
  SyntheticOptions options;  // Checked by WriteSynthFiles.
  FitParameters sensor;      // The sensor whose output is simulated (its sensor members).
  // Counts sensors: the share of samples with one axis pinned at the register's limit.
  double saturated_fraction = 0.0;
  std::string samples_path;  // Required.
  std::string truth_path;    // Empty: no truth file.
};

struct SynthSummary {
  std::size_t samples = 0;
  std::size_t outliers = 0;
  std::size_t saturated = 0;
};

// Makes the samples and writes the files, each whole or not at all; kBadInput for a request
// that does not make sense (a saturated share without a counts sensor, ...).
Status WriteSynthFiles(const SynthRequest& request, SynthSummary* summary);

}  // namespace ironfit

#endif  // IRONFIT_PIPELINE_SYNTH_H_
