// The outcome of the quality gates (quality_gates.h) for one calibration.
#ifndef IRONFIT_SOLVER_VERDICT_H_
#define IRONFIT_SOLVER_VERDICT_H_

#include <string>
#include <vector>

namespace ironfit {

struct GateResult {
  std::string gate;  // "max_rms_percent", ... (the flag's name)
  double value = 0.0;
  double limit = 0.0;
  bool passed = true;
};

struct Verdict {
  bool pass = true;
  std::vector<GateResult> gates;  // Every gate that is on, failed or not.
};

}  // namespace ironfit

#endif  // IRONFIT_SOLVER_VERDICT_H_
