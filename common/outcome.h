// What a run came to, mapped once to the command line's exit status and once to the service's
// HTTP status. Bad input, then data that cannot determine a calibration, then a calibration
// that fails a quality gate, then success: a run of several files or IMUs reports the worst.
#ifndef IRONFIT_COMMON_OUTCOME_H_
#define IRONFIT_COMMON_OUTCOME_H_

#include "common/status.h"

namespace ironfit {

enum class Outcome {
  kCalibrated,    // Exit 0; HTTP 201 (stored).
  kGateFailed,    // Exit 4: calibrated, but a quality gate fails; HTTP 201, verdict "fail".
  kUndetermined,  // Exit 3: the data cannot determine a calibration; HTTP 422.
  kBadInput,      // Exit 2: a malformed file, flag or request; HTTP 400.
  kUnavailable,   // Exit 1: the service could not do its part (storage, shutdown); HTTP 503.
};

// The outcome of a failed operation (a Status that is not ok); kCalibrated for ok.
Outcome OutcomeOf(const Status& status);

int ExitStatus(Outcome outcome);
int HttpStatus(Outcome outcome);
// The outcome an exit status stands for (0, 1, 2, 3, 4); anything else is bad input.
Outcome OutcomeOfExitStatus(int exit_status);

// The worse of two outcomes, in the order above.
Outcome Worse(Outcome a, Outcome b);

}  // namespace ironfit

#endif  // IRONFIT_COMMON_OUTCOME_H_
