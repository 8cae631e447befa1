// The verdict line: the first line of what `ironfit check` and `ironfit apply` print (and, later,
// of the text and HTML reports), "verdict: holds" or "verdict: fails: " with each failed gate,
// its measured value and its limit, so that a reader sees at a glance whether to ship.
#ifndef IRONFIT_REPORT_VERDICT_H_
#define IRONFIT_REPORT_VERDICT_H_

#include <string>
#include <vector>

#include "solver/verdict.h"

namespace ironfit {

struct NamedVerdict {
  std::string imu;  // Shown before its failed gates when there are several IMUs.
  Verdict verdict;
};

// A gate's value or limit with its unit, from the gate's name: "41.2 %", "0.43", "0.52°",
// "412 µT" (the names end in _percent, _deg or _ut; the coverage is a fraction); "not a number"
// for NaN, which fails every gate.
std::string FormatGateValue(const std::string& gate, double value);

// "max_rms_percent 41.2 % > 3 %": a failed gate, its value, the side it failed on, its limit.
std::string FormatFailedGate(const GateResult& gate);

// "verdict: holds" when every IMU passes, else "verdict: fails: " and each failed gate, with
// "IMU name: " before them when there is more than one IMU. No line end.
std::string FormatVerdictLine(const std::vector<NamedVerdict>& verdicts);

}  // namespace ironfit

#endif  // IRONFIT_REPORT_VERDICT_H_
