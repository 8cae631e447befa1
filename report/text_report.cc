#include "report/text_report.h"

#include <cstdio>

#include "report/text_table.h"

namespace ironfit {
namespace {

std::vector<std::string> VectorRow(const std::string& label, const Eigen::Vector3d& v,
                                   int decimals) {
  return {label, FormatFixed(v[0], decimals), FormatFixed(v[1], decimals),
          FormatFixed(v[2], decimals)};
}

std::vector<std::string> StatsRow(const std::string& label, const ResidualStats& s) {
  return {label,
          FormatFixed(s.rms_ut, 3),
          FormatFixed(s.mean_ut, 3),
          FormatFixed(s.stddev_ut, 3),
          FormatFixed(s.max_abs_ut, 3),
          FormatFixed(s.p95_abs_ut, 3),
          FormatFixed(s.rms_percent, 2)};
}

// Words of text on lines of at most width characters, the first after first_prefix.
std::string WrapText(const std::string& text, const std::string& first_prefix,
                     const std::string& prefix, std::size_t width) {
  std::string out;
  std::string line = first_prefix;
  std::size_t start = 0;
  bool line_has_word = false;
  while (start < text.size()) {
    std::size_t end = text.find(' ', start);
    if (end == std::string::npos) end = text.size();
    const std::string word = text.substr(start, end - start);
    if (line_has_word && DisplayWidth(line) + 1 + DisplayWidth(word) > width) {
      out += line + "\n";
      line = prefix;
      line_has_word = false;
    }
    line += (line_has_word ? " " : "") + word;
    line_has_word = true;
    start = end + 1;
  }
  return out + line + "\n";
}

std::string Printf(const char* format, double a, double b = 0, double c = 0, double d = 0) {
  char buffer[256];
  std::snprintf(buffer, sizeof(buffer), format, a, b, c, d);
  return buffer;
}

// Parameters of min/max and the fit side by side, with the fit's standard errors.
std::string ParameterTable(const ImuCalibration& imu) {
  const MinMaxCalibration& minmax = imu.minmax;
  const Calibration mm = minmax.AsCalibration();
  TextTable table;
  if (imu.fit_ok) {
    const EllipsoidFit& fit = imu.fit;
    table.AddRow({"parameters", "min/max", "fit (" + EllipsoidModelName(fit.model) + ")", "±1σ"});
    static const char* const kAxis[3] = {"x", "y", "z"};
    for (int i = 0; i < 3; ++i) {
      table.AddRow({std::string("offset ") + kAxis[i] + " µT", FormatFixed(mm.offset_ut[i], 3),
                    FormatFixed(fit.calibration.offset_ut[i], 3),
                    FormatFixed(fit.offset_stddev_ut[i], 3)});
    }
    for (int r = 0; r < 3; ++r) {
      for (int c = r; c < 3; ++c) {
        table.AddRow({std::string("soft iron ") + kAxis[r] + kAxis[c],
                      FormatFixed(mm.soft_iron(r, c), 5),
                      FormatFixed(fit.calibration.soft_iron(r, c), 5),
                      FormatFixed(fit.soft_iron_stddev(r, c), 5)});
      }
    }
    table.AddRow({"radius µT", FormatFixed(mm.radius_ut, 3),
                  FormatFixed(fit.calibration.radius_ut, 3), FormatFixed(fit.radius_stddev_ut, 3)});
  } else {
    table.AddRow({"min/max (seed method)", "x", "y", "z"});
    table.AddRow(VectorRow("offset µT", minmax.offset_ut, 3));
    table.AddRow(VectorRow("scale µT (half range)", minmax.scale_ut, 3));
    table.AddRow(VectorRow("soft iron (average/scale)", mm.soft_iron.diagonal(), 5));
    table.AddRow({"radius µT (average)", FormatFixed(minmax.average_ut, 3), "", ""});
  }
  return table.Render("  ");
}

void ErrorRow(TextTable* table, const std::string& label, const CalibrationError& e) {
  table->AddRow({label, FormatFixed(e.offset_error_ut.norm(), 4),
                 FormatFixed(100.0 * e.shape_error, 4), FormatFixed(e.direction.max_deg, 4),
                 FormatFixed(e.direction.rms_deg, 4)});
}

// What the seed's firmware formula does to these samples, and how to do better, in words
// (solver/firmware_judgement.h has the derivation).
std::string FirmwareNotes(const ImuCalibration& imu) {
  const FirmwareJudgement& f = *imu.firmware;
  const FirmwareConstants& c = f.constants;
  std::string out;
  if (f.variant == FirmwareVariant::kMpu9250 && !AsaFactorsDiffer(f)) {
    out += WrapText(Printf("firmware formula (seed notes, MPU9250): the three ASA factors are "
                           "equal (×%.5g), so multiplying by them after the per-axis "
                           "normalisation costs nothing here; unequal factors would re-distort "
                           "the sphere by their spread.",
                           c.factor[0]),
                    "  ", "    ", 96);
  } else if (f.variant == FirmwareVariant::kMpu9250) {
    const double spread =
        100.0 * (f.axis_radius_ut.maxCoeff() - f.axis_radius_ut.minCoeff()) / f.radius_ut;
    out += WrapText(
        Printf("firmware formula (seed notes, MPU9250): each axis is divided by its raw "
               "half-range and only then multiplied by its ASA factor, so the axes come out with "
               "radii %.2f, %.2f and %.2f µT: the factors re-distort the sphere by %.1f %%. ",
               f.axis_radius_ut[0], f.axis_radius_ut[1], f.axis_radius_ut[2], spread) +
            Printf(
                "Corrected order: no per-axis factor, one avg_adjusted[k] = (factor·scale summed "
                "over the axes) / 3 = %.3f instead of factor[k][i]·avg[k] (avg %.3f).",
                f.avg_adjusted, c.avg),
        "  ", "    ", 96);
  } else {
    out += WrapText(
        Printf("firmware formula (seed notes, LIS2MDL): offset 0 because the chip subtracts the "
               "hard-iron offset itself: write OFFSET_X/Y/Z_REG (0x45-0x4A) = %.0f, %.0f, %.0f "
               "counts; the formula is judged on the counts the chip then delivers.",
               f.offset_registers[0], f.offset_registers[1], f.offset_registers[2]),
        "  ", "    ", 96);
  }
  // The corrected formula is min/max in µT but for the cast: their difference is the cast's.
  out += WrapText(
      Printf("The (int16) cast truncates each axis toward zero to whole µT, which shifts |B| by "
             "%.2f µT on average here (corrected formula vs min/max); keep the result in float, "
             "or in units of 0.01 µT.",
             f.corrected_residuals.mean_ut - imu.minmax_residuals.mean_ut),
      "    ", "    ", 96);
  return out;
}

// The quality gates, each with its value and limit.
std::string GatesTable(const Verdict& verdict) {
  TextTable table;
  table.AddRow({std::string("quality gates: ") + (verdict.pass ? "pass" : "FAIL (exit 4)"), "value",
                "limit", ""});
  for (const GateResult& g : verdict.gates) {
    const int decimals = g.gate == "min_coverage" ? 2 : 3;
    table.AddRow({g.gate, FormatFixed(g.value, decimals), FormatFixed(g.limit, decimals),
                  g.passed ? "ok" : "FAIL"});
  }
  return table.Render("  ");
}

std::string FormatImu(const ImuCalibration& imu) {
  std::string out = "IMU " + imu.imu + ": " + std::to_string(imu.samples.read) + " samples read, " +
                    std::to_string(imu.samples.used) + " used, " +
                    std::to_string(imu.samples.saturated) + " saturated, " +
                    std::to_string(imu.samples.outliers) + " outliers\n";
  if (!imu.status.ok())
    out += WrapText("not calibrated: " + imu.status.message(), "  ", "    ", 96);
  if (imu.minmax_ok) {
    out += "\n" + ParameterTable(imu);
    TextTable residuals;
    residuals.AddRow(
        {"residual |cal| − radius", "rms µT", "mean µT", "stddev µT", "max µT", "p95 µT", "rms %"});
    residuals.AddRow(StatsRow("raw, offset removed", imu.raw_residuals));
    residuals.AddRow(StatsRow("min/max", imu.minmax_residuals));
    if (imu.firmware) {
      residuals.AddRow(StatsRow("firmware formula", imu.firmware->residuals));
      if (AsaFactorsDiffer(*imu.firmware)) {
        residuals.AddRow(StatsRow("firmware, corrected", imu.firmware->corrected_residuals));
      }
    }
    if (imu.fit_ok) residuals.AddRow(StatsRow("fit", imu.fit_residuals));
    out += "\n" + residuals.Render("  ");
    out += "\n  coverage (100 equal-area cells)  min/max " +
           Printf("%.0f %%", 100.0 * imu.minmax_coverage.fraction);
    if (imu.fit_ok) out += Printf(", fit %.0f %%", 100.0 * imu.coverage.fraction);
    out += "\n";
  }
  if (imu.fit_ok) {
    const EllipsoidFit& fit = imu.fit;
    out += Printf("  direction uncertainty of the fit (1σ)  rms %.3f°, max %.3f°\n",
                  fit.direction_uncertainty.rms_deg, fit.direction_uncertainty.max_deg);
    out += Printf("  min/max points away from the fit by  rms %.2f°, max %.2f°\n",
                  imu.minmax_vs_fit.rms_deg, imu.minmax_vs_fit.max_deg);
    if (imu.firmware) {
      out += Printf("  firmware formula away from the fit by  rms %.2f°, max %.2f°",
                    imu.firmware->vs_fit.rms_deg, imu.firmware->vs_fit.max_deg);
      if (AsaFactorsDiffer(*imu.firmware)) {
        out +=
            Printf(" (corrected order: rms %.2f°, max %.2f°)",
                   imu.firmware->corrected_vs_fit.rms_deg, imu.firmware->corrected_vs_fit.max_deg);
      }
      out += "\n";
    }
    std::string details =
        "  fit: " + EllipsoidModelName(fit.model) + " model, " + RobustLossName(fit.loss) + " loss";
    if (fit.loss != RobustLoss::kNone) details += Printf(" (σ %.3g µT)", fit.loss_scale_ut);
    details += Printf(", %.0f iterations, conditioning %.2g, residual σ %.3g µT\n", fit.iterations,
                      fit.conditioning, fit.sigma_ut);
    out += details;
    if (imu.model_selection) {
      for (const ModelCandidate& c : imu.model_selection->candidates) {
        if (!c.reason.empty()) out += WrapText("auto: " + c.reason, "  ", "    ", 96);
      }
    }
  }
  if (imu.verdict) out += "\n" + GatesTable(*imu.verdict);
  if (imu.firmware) out += "\n" + FirmwareNotes(imu);
  if (imu.minmax_truth_error || imu.fit_truth_error) {
    TextTable truth;
    truth.AddRow({"against the truth", "offset µT", "shape %", "max dir °", "rms dir °"});
    if (imu.minmax_truth_error) ErrorRow(&truth, "min/max", *imu.minmax_truth_error);
    if (imu.fit_truth_error) ErrorRow(&truth, "fit", *imu.fit_truth_error);
    out += "\n" + truth.Render("  ");
  }
  if (!imu.warnings.empty()) {
    out += "\n  warnings\n";
    for (const std::string& warning : imu.warnings) out += WrapText(warning, "  - ", "    ", 96);
  }
  return out;
}

}  // namespace

std::string FormatTextReport(const std::string& source, const SensorChain& chain,
                             const std::vector<ImuCalibration>& imus) {
  std::string out = "ironfit " IRONFIT_VERSION "  " + source + "\n";
  out += "sensor: " + chain.Describe() + "\n";
  for (const ImuCalibration& imu : imus) out += "\n" + FormatImu(imu);
  return out;
}

}  // namespace ironfit
