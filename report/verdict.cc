#include "report/verdict.h"

#include <fmt/format.h>

#include <cmath>

namespace ironfit {
namespace {

bool EndsWith(const std::string& text, const std::string& suffix) {
  return text.size() >= suffix.size() &&
         text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

std::string FormatGateValue(const std::string& gate, double value) {
  // Four significant digits: a limit of 3 prints as "3", a value as "41.23"; enough to see how
  // far past its limit a value is without reading noise digits.
  if (std::isnan(value)) return "not a number";
  const std::string number = fmt::format("{:.4g}", value);
  if (EndsWith(gate, "_percent")) return number + " %";
  if (EndsWith(gate, "_deg")) return number + "°";
  if (EndsWith(gate, "_ut")) return number + " µT";
  return number;
}

std::string FormatFailedGate(const GateResult& gate) {
  // A min_ gate fails below its limit, every other (max_) gate above it.
  const char* side = gate.gate.rfind("min_", 0) == 0 ? " < " : " > ";
  return gate.gate + " " + FormatGateValue(gate.gate, gate.value) + side +
         FormatGateValue(gate.gate, gate.limit);
}

std::string FormatVerdictLine(const std::vector<NamedVerdict>& verdicts) {
  std::string failures;
  for (const NamedVerdict& named : verdicts) {
    if (named.verdict.pass) continue;
    std::string gates;
    for (const GateResult& gate : named.verdict.gates) {
      if (!gate.passed) gates += (gates.empty() ? "" : ", ") + FormatFailedGate(gate);
    }
    if (verdicts.size() > 1) gates = "IMU " + named.imu + ": " + gates;
    failures += (failures.empty() ? "" : "; ") + gates;
  }
  return failures.empty() ? "verdict: holds" : "verdict: fails: " + failures;
}

}  // namespace ironfit
