// What `ironfit check` prints (FormatCheckReport, pipeline/check.h): the verdict line first, then
// per IMU one aligned table of what was measured, each gate's limit and whether it holds.
#include <fmt/format.h>

#include <cmath>

#include "common/utf8.h"
#include "pipeline/check.h"
#include "report/text_table.h"
#include "report/verdict.h"

namespace ironfit {
namespace {

const GateResult* FindGate(const Verdict& verdict, const std::string& name) {
  for (const GateResult& gate : verdict.gates) {
    if (gate.gate == name) return &gate;
  }
  return nullptr;
}

// The limit and gate cells of a row judged by the gates `names` (the field range has two):
// "≤ 3 %" and "holds", "fails", or "off" when the gate was not applied.
std::vector<std::string> GateCells(const Verdict& verdict, std::vector<std::string> names) {
  std::string limits;
  bool passed = true, applied = false;
  for (const std::string& name : names) {
    const GateResult* gate = FindGate(verdict, name);
    if (gate == nullptr) continue;
    applied = true;
    passed = passed && gate->passed;
    const char* side = name.rfind("min_", 0) == 0 ? "≥ " : "≤ ";
    limits += (limits.empty() ? "" : ", ") + std::string(side) + FormatGateValue(name, gate->limit);
  }
  if (!applied) return {"", "off"};
  return {limits, passed ? "holds" : "fails"};
}

std::string Ut(double value_ut) { return fmt::format("{:.3f} µT", value_ut); }

// A residual and its share of the radius: "1.071 µT (2.23 %)".
std::string ResidualCell(const ResidualStats& stats, double value_ut, double radius_ut) {
  if (stats.count == 0) return "no rows";
  return fmt::format("{} ({:.2f} %)", Ut(value_ut), 100.0 * value_ut / radius_ut);
}

void AddRow(TextTable* table, std::string label, std::string value,
            std::vector<std::string> gate_cells = {"", ""}) {
  table->AddRow({std::move(label), std::move(value), gate_cells[0], gate_cells[1]});
}

std::string ImuTable(const ImuCheck& imu) {
  const Verdict& v = imu.verdict;
  TextTable table;
  table.AddRow({"IMU " + imu.imu, "measured", "limit", "gate"});
  AddRow(&table, "rows", std::to_string(imu.rows));
  AddRow(&table, "saturated (left out)", std::to_string(imu.saturated));
  AddRow(&table, "flagged as outliers",
         fmt::format("{} ({:.2f} %)", imu.outliers, imu.flagged_percent),
         GateCells(v, {"max_flagged_percent"}));
  const double radius_ut = imu.radius_ut;
  // The rms gate judges the kept rows, or every row when none is kept (JudgedResiduals).
  const bool kept = imu.kept.count > 0;
  AddRow(&table, "rms |B| − radius, rows kept", ResidualCell(imu.kept, imu.kept.rms_ut, radius_ut),
         kept ? GateCells(v, {"max_rms_percent"}) : std::vector<std::string>{"", ""});
  AddRow(&table, "max |B| − radius, rows kept",
         ResidualCell(imu.kept, imu.kept.max_abs_ut, radius_ut));
  AddRow(&table, "rms |B| − radius, every row",
         ResidualCell(imu.every, imu.every.rms_ut, radius_ut),
         kept ? std::vector<std::string>{"", ""} : GateCells(v, {"max_rms_percent"}));
  AddRow(&table, "max |B| − radius, every row",
         ResidualCell(imu.every, imu.every.max_abs_ut, radius_ut));
  AddRow(&table, "coverage",
         fmt::format("{:.2f} ({} of {} cells)", imu.coverage.fraction,
                     static_cast<int>(std::lround(imu.coverage.fraction * kCoverageCells)),
                     kCoverageCells),
         GateCells(v, {"min_coverage"}));
  AddRow(&table, "field measured", Ut(imu.measured_field_ut),
         GateCells(v, {"min_field_ut", "max_field_ut"}));
  AddRow(&table, "|offset|", Ut(imu.offset_ut), GateCells(v, {"max_offset_ut"}));
  // The calibration file's own value, shown where the gate judged it (GatesVerdict).
  if (const GateResult* direction = FindGate(v, "max_direction_error_deg")) {
    AddRow(&table, "the file's direction uncertainty", fmt::format("max {:.3f}°", direction->value),
           GateCells(v, {"max_direction_error_deg"}));
  }
  AddRow(&table, "direction spread",
         imu.direction_spread
             ? fmt::format("max {:.3f}°, rms {:.3f}°", imu.direction_spread->max_deg,
                           imu.direction_spread->rms_deg)
             : "not measured",
         {"", "shown only"});
  std::string text = table.Render();
  if (!imu.direction_spread) text += "  direction spread: " + imu.direction_spread_missing + "\n";
  for (const std::string& missing : imu.coverage.missing) text += "  coverage: " + missing + "\n";
  return text;
}

}  // namespace

std::string CheckVerdictLine(const CheckResult& result) {
  std::vector<NamedVerdict> verdicts;
  for (const ImuCheck& imu : result.imus) verdicts.push_back({imu.imu, imu.verdict});
  return FormatVerdictLine(verdicts);
}

std::string FormatCheckReport(const CheckRequest& request, const CheckResult& result) {
  std::size_t rows = 0;
  for (const ImuCheck& imu : result.imus) rows += imu.rows;
  std::string text = CheckVerdictLine(result) + "\n";
  text += fmt::format("checked {} on {} rows of {}\n", PrintableUtf8(request.calibration), rows,
                      PrintableUtf8(request.samples));
  // Said once above the tables: the spread is not fit's direction gate (ImuCheck).
  text +=
      "direction spread: how far the calibration and this recording's own fit point apart "
      "over the sphere (shown, not a gate)\n";
  for (const ImuCheck& imu : result.imus) text += "\n" + ImuTable(imu);
  return text;
}

}  // namespace ironfit
