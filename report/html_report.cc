#include "report/html_report.h"

#include <algorithm>
#include <cstdio>

#include "report/svg_plots.h"
#include "report/text_table.h"

namespace ironfit {
namespace {

// One style sheet for the whole page; system fonts only, so nothing is fetched.
constexpr char kStyle[] = R"css(
:root { --ink: #1f2933; --muted: #616e7c; --line: #e4e7eb; --head: #cbd2d9;
  --accent: #2766a8; --orange: #c2610c; --warn-bg: #fff8e1; --warn-edge: #f0b429;
  --err-bg: #fdecea; --err: #b3261e; }
* { box-sizing: border-box; }
body { margin: 0; background: #f4f6f8; color: var(--ink);
  font: 15px/1.5 system-ui, -apple-system, "Segoe UI", Roboto, "Helvetica Neue", Arial,
  sans-serif; }
main { max-width: 1200px; margin: 0 auto; padding: 28px 24px 40px; }
h1 { font-size: 26px; font-weight: 650; margin: 0 0 6px; letter-spacing: -0.01em; }
h2 { font-size: 20px; font-weight: 650; margin: 0 0 14px; }
h3 { font-size: 15px; font-weight: 650; margin: 22px 0 8px; }
code, .mono { font-family: ui-monospace, "DejaVu Sans Mono", Menlo, Consolas, monospace;
  font-size: 0.9em; }
.file { background: #e4e9ef; border-radius: 4px; padding: 1px 6px; word-break: break-all; }
.meta { color: var(--muted); margin: 0; }
.meta span + span::before { content: "\00B7"; margin: 0 8px; color: #9aa5b1; }
section.imu { background: #fff; border: 1px solid var(--line); border-radius: 10px;
  padding: 22px 26px 26px; margin-top: 22px; box-shadow: 0 1px 3px rgba(31, 41, 51, 0.06); }
.badge { display: inline-block; vertical-align: 3px; margin-left: 8px; font-size: 12px;
  font-weight: 600; padding: 2px 9px; border-radius: 999px; }
.badge.ok { background: #e3f4e8; color: #1e6b34; }
.badge.fail { background: var(--err-bg); color: var(--err); }
.counts { display: grid; grid-template-columns: repeat(4, 1fr); gap: 12px; margin: 0 0 18px; }
.count { border: 1px solid var(--line); border-radius: 8px; padding: 8px 14px; }
.count .n { display: block; font-size: 22px; font-weight: 600;
  font-variant-numeric: tabular-nums; }
.count .what { color: var(--muted); font-size: 13px; }
.columns { display: grid; grid-template-columns: minmax(0, 0.9fr) minmax(0, 1.1fr); gap: 28px;
  align-items: start; }
table { border-collapse: collapse; width: 100%; font-size: 14px;
  font-variant-numeric: tabular-nums; }
caption { text-align: left; font-weight: 650; padding: 0 0 6px; }
th, td { padding: 4px 8px; border-bottom: 1px solid var(--line); }
thead th { color: var(--muted); font-size: 12.5px; font-weight: 600; text-align: right;
  vertical-align: bottom; border-bottom: 2px solid var(--head); white-space: nowrap; }
thead th:first-child, tbody th { text-align: left; padding-left: 0; }
tbody th { font-weight: 500; white-space: nowrap; }
td { text-align: right; white-space: nowrap; }
td.sd { color: var(--muted); }
tr.fit td { font-weight: 600; }
.unit { color: var(--muted); font-weight: 400; }
.note { color: var(--muted); font-size: 13px; margin: 8px 0 0; }
p.note + table { margin-top: 20px; }
.box { border-radius: 8px; padding: 12px 16px; margin: 0 0 18px; }
.box h3 { margin: 0 0 6px; }
.box ul { margin: 0; padding-left: 20px; }
.box li + li { margin-top: 4px; }
.warnings { background: var(--warn-bg); border-left: 4px solid var(--warn-edge); }
.error { background: var(--err-bg); border-left: 4px solid var(--err); }
.error .exit { color: var(--err); font-weight: 600; }
dl.details { display: grid; grid-template-columns: max-content 1fr; gap: 2px 14px; margin: 0;
  font-size: 14px; }
dl.details dt { color: var(--muted); }
dl.details dd { margin: 0; font-variant-numeric: tabular-nums; }
figure { margin: 22px 0 0; }
figure svg { display: block; width: 100%; height: auto; border: 1px solid var(--line);
  border-radius: 6px; }
figcaption { color: var(--muted); font-size: 13px; margin-top: 6px; }
.pair { display: grid; grid-template-columns: minmax(0, 1fr) minmax(0, 1fr); gap: 18px; }
footer { color: var(--muted); font-size: 13px; margin-top: 26px; }
@media (max-width: 900px) { .columns, .pair { grid-template-columns: 1fr; } }
)css";

std::string Esc(const std::string& text) { return XmlEscape(text); }

std::string Printf(const char* format, double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), format, value);
  return buffer;
}

// A number cell; the text report's decimals (FormatFixed) so that both print the same digits.
std::string Td(double value, int decimals, const char* css_class = nullptr) {
  return std::string("<td") + (css_class ? std::string(" class=\"") + css_class + "\"" : "") + ">" +
         Esc(FormatFixed(value, decimals)) + "</td>";
}
std::string Unit(const std::string& unit) { return " <span class=\"unit\">" + unit + "</span>"; }

std::string Counts(const SampleCounts& counts) {
  const std::pair<std::size_t, const char*> items[4] = {{counts.read, "samples read"},
                                                        {counts.used, "used"},
                                                        {counts.saturated, "saturated, left out"},
                                                        {counts.outliers, "outliers, left out"}};
  std::string out = "<div class=\"counts\">";
  for (const auto& [n, what] : items) {
    out += "<div class=\"count\"><span class=\"n\">" + std::to_string(n) +
           "</span><span class=\"what\">" + what + "</span></div>";
  }
  return out + "</div>\n";
}

std::string ExitMeaning(const Status& status) {
  switch (status.code()) {
    case Status::Code::kBadInput:
      return "exit status 2: bad input (check the sensor, its flags and the file)";
    case Status::Code::kUndetermined:
      return "exit status 3: the data cannot determine the calibration";
    case Status::Code::kUnavailable:
      return "exit status 1: the service could not finish";
    case Status::Code::kOk:
      break;
  }
  return "exit status 0";
}

std::string ErrorBox(const ImuCalibration& imu) {
  return "<div class=\"box error\"><h3>Not calibrated</h3><p>" + Esc(imu.status.message()) +
         "</p><p class=\"exit\">" + Esc(ExitMeaning(imu.status)) +
         (imu.minmax_ok ? "; min/max below is for reference only." : ".") + "</p></div>\n";
}

// The problem before the first ": " in bold; after it, what to do.
std::string WarningsBox(const std::vector<std::string>& warnings) {
  if (warnings.empty()) return "";
  std::string out =
      "<div class=\"box warnings\"><h3>Warnings: check these before trusting the "
      "numbers</h3><ul>";
  for (const std::string& w : warnings) {
    const std::size_t colon = w.find(": ");
    out += colon == std::string::npos ? "<li>" + Esc(w) + "</li>"
                                      : "<li><strong>" + Esc(w.substr(0, colon)) +
                                            "</strong>: " + Esc(w.substr(colon + 2)) + "</li>";
  }
  return out + "</ul></div>\n";
}

// min/max, the firmware formula (without its cast) and the fit side by side, as the text
// report's parameter table with the firmware column added.
std::string ParameterTable(const ImuCalibration& imu) {
  const Calibration mm = imu.minmax.AsCalibration();
  const Calibration* firmware = imu.firmware ? &imu.firmware->as_calibration : nullptr;
  const Calibration* fit = imu.fit_ok ? &imu.fit.calibration : nullptr;
  std::string out =
      "<table class=\"params\"><caption>Calibration parameters</caption><thead><tr>"
      "<th>parameter</th><th>min/max</th>";
  if (firmware) out += "<th>firmware formula</th>";
  if (fit) out += "<th>fit (" + Esc(EllipsoidModelName(imu.fit.model)) + ")</th><th>±1σ</th>";
  out += "</tr></thead><tbody>\n";
  const auto row = [&](const std::string& label, double m, double f, double v, double sd,
                       int decimals) {
    out += "<tr><th>" + label + "</th>" + Td(m, decimals);
    if (firmware) out += Td(f, decimals);
    if (fit) out += Td(v, decimals, "fit") + Td(sd, decimals, "sd");
    out += "</tr>\n";
  };
  static const char* const kAxis[3] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i) {
    row(std::string("offset ") + kAxis[i] + Unit("µT"), mm.offset_ut[i],
        firmware ? firmware->offset_ut[i] : 0.0, fit ? fit->offset_ut[i] : 0.0,
        imu.fit.offset_stddev_ut[i], 3);
  }
  for (int r = 0; r < 3; ++r) {
    for (int c = r; c < 3; ++c) {
      row(std::string("soft iron ") + kAxis[r] + kAxis[c], mm.soft_iron(r, c),
          firmware ? firmware->soft_iron(r, c) : 0.0, fit ? fit->soft_iron(r, c) : 0.0,
          imu.fit.soft_iron_stddev(r, c), 5);
    }
  }
  row("radius" + Unit("µT"), mm.radius_ut, firmware ? firmware->radius_ut : 0.0,
      fit ? fit->radius_ut : 0.0, imu.fit.radius_stddev_ut, 3);
  out += "</tbody></table>\n";
  if (!fit) {
    out +=
        "<p class=\"note\">min/max (the seed's method): scale (half range) " +
        Esc(FormatFixed(imu.minmax.scale_ut[0], 3) + ", " + FormatFixed(imu.minmax.scale_ut[1], 3) +
            ", " + FormatFixed(imu.minmax.scale_ut[2], 3)) +
        " µT, average " + Esc(FormatFixed(imu.minmax.average_ut, 3)) + " µT.</p>\n";
  }
  return out;
}

std::string StatsRow(const std::string& label, const ResidualStats& s, bool fit = false) {
  return std::string("<tr") + (fit ? " class=\"fit\"" : "") + "><th>" + label + "</th>" +
         Td(s.rms_ut, 3) + Td(s.mean_ut, 3) + Td(s.stddev_ut, 3) + Td(s.max_abs_ut, 3) +
         Td(s.p95_abs_ut, 3) + Td(s.rms_percent, 2) + "</tr>\n";
}

std::string ResidualTable(const ImuCalibration& imu) {
  std::string out =
      "<table class=\"residuals\"><caption>Residuals |calibrated| − radius</caption><thead><tr>"
      "<th>method</th><th>rms" +
      Unit("µT") + "</th><th>mean" + Unit("µT") + "</th><th>stddev" + Unit("µT") + "</th><th>max" +
      Unit("µT") + "</th><th>p95" + Unit("µT") + "</th><th>rms" + Unit("%") +
      "</th></tr></thead><tbody>\n";
  out += StatsRow("raw, offset removed", imu.raw_residuals);
  out += StatsRow("min/max", imu.minmax_residuals);
  if (imu.firmware) {
    out += StatsRow("firmware formula", imu.firmware->residuals);
    if (AsaFactorsDiffer(*imu.firmware)) {
      out += StatsRow("firmware, corrected", imu.firmware->corrected_residuals);
    }
  }
  if (imu.fit_ok) out += StatsRow("fit", imu.fit_residuals, true);
  return out + "</tbody></table>\n<p class=\"note\">" +
         (imu.fit_ok ? "Over the same samples: those the fit used (saturated samples and "
                       "outliers left out)."
                     : "Over all unsaturated samples: there is no fit.") +
         "</p>\n";
}

std::string DirectionRow(const std::string& label, const DirectionDifference& d, int decimals) {
  return "<tr><th>" + label + "</th>" + Td(d.rms_deg, decimals) + Td(d.max_deg, decimals) +
         "</tr>\n";
}

// The quality gates with their values and limits (solver/quality_gates.h).
std::string GatesTable(const Verdict& verdict) {
  std::string out = std::string("<table class=\"directions\"><caption>Quality gates: ") +
                    (verdict.pass ? "pass" : "FAIL (exit 4)") +
                    "</caption><thead><tr><th>gate</th><th>value</th><th>limit</th><th></th>"
                    "</tr></thead><tbody>\n";
  for (const GateResult& g : verdict.gates) {
    const int decimals = g.gate == "min_coverage" ? 2 : 3;
    out += "<tr><th>" + Esc(g.gate) + "</th>" + Td(g.value, decimals) + Td(g.limit, decimals) +
           "<td>" + (g.passed ? "ok" : "<strong>FAIL</strong>") + "</td></tr>\n";
  }
  return out + "</tbody></table>\n";
}

std::string DirectionTable(const ImuCalibration& imu) {
  std::string out =
      "<table class=\"directions\"><caption>Direction error</caption><thead><tr>"
      "<th>over all field directions</th><th>rms" +
      Unit("°") + "</th><th>max" + Unit("°") + "</th></tr></thead><tbody>\n";
  out += DirectionRow("fit's own uncertainty (1σ)", imu.fit.direction_uncertainty, 3);
  out += DirectionRow("min/max points away from the fit by", imu.minmax_vs_fit, 2);
  if (imu.firmware) {
    out += DirectionRow("firmware formula away from the fit by", imu.firmware->vs_fit, 2);
    if (AsaFactorsDiffer(*imu.firmware)) {
      out += DirectionRow("firmware, corrected order, away by", imu.firmware->corrected_vs_fit, 2);
    }
  }
  return out + "</tbody></table>\n";
}

std::string Percent(double fraction) { return Printf("%.0f %%", 100.0 * fraction); }

std::string FitDetails(const ImuCalibration& imu) {
  const EllipsoidFit& fit = imu.fit;
  std::string loss = Esc(RobustLossName(fit.loss));
  if (fit.loss != RobustLoss::kNone) loss += Printf(" (σ %.3g µT)", fit.loss_scale_ut);
  std::string out = "<h3>Fit</h3><dl class=\"details\">";
  out += "<dt>model</dt><dd>" + Esc(EllipsoidModelName(fit.model)) + "</dd>";
  out += "<dt>loss</dt><dd>" + loss + "</dd>";
  out += "<dt>iterations</dt><dd>" + std::to_string(fit.iterations) + "</dd>";
  out += "<dt>conditioning</dt><dd>" + Printf("%.2g", fit.conditioning) + "</dd>";
  out += "<dt>residual σ</dt><dd>" + Printf("%.3g µT", fit.sigma_ut) + "</dd>";
  out += "</dl>\n";
  if (imu.model_selection) {
    out += "<ul class=\"note\">";
    for (const ModelCandidate& c : imu.model_selection->candidates) {
      if (!c.reason.empty()) out += "<li>auto: " + Esc(c.reason) + "</li>";
    }
    out += "</ul>\n";
  }
  return out;
}

std::string CoverageLine(const ImuCalibration& imu) {
  std::string out = "<p><strong>Coverage</strong> (100 equal-area cells): min/max " +
                    Esc(Percent(imu.minmax_coverage.fraction));
  if (imu.fit_ok) out += ", fit " + Esc(Percent(imu.coverage.fraction));
  return out + "</p>\n";
}

// The seed's firmware constants as the firmware holds them, and what its order costs.
std::string FirmwareSection(const ImuCalibration& imu) {
  const FirmwareJudgement& f = *imu.firmware;
  const FirmwareConstants& c = f.constants;
  const bool mpu = f.variant == FirmwareVariant::kMpu9250;
  std::string out = "<h3>Firmware formula (seed notes, " +
                    std::string(mpu ? "MPU9250" : "LIS2MDL") +
                    ")</h3>\n<div class=\"columns\"><div><table "
                    "class=\"firmware\"><thead><tr><th>constant</th><th>x</th>"
                    "<th>y</th><th>z</th></tr></thead><tbody>\n";
  const auto row = [&](const std::string& label, const std::array<float, 3>& v, int decimals) {
    out += "<tr><th>" + label + "</th>" + Td(v[0], decimals) + Td(v[1], decimals) +
           Td(v[2], decimals) + "</tr>\n";
  };
  row("offset" + Unit("counts"), c.offset, 1);
  row("scale" + Unit("counts"), c.scale, 1);
  row("factor", c.factor, 5);
  if (!mpu) {
    out += "<tr><th>OFFSET_X/Y/Z_REG" + Unit("counts") + "</th>";
    for (const int16_t r : f.offset_registers) out += "<td>" + std::to_string(r) + "</td>";
    out += "</tr>\n";
  }
  out += "<tr><th>axis radius after the formula" + Unit("µT") + "</th>" +
         Td(f.axis_radius_ut[0], 2) + Td(f.axis_radius_ut[1], 2) + Td(f.axis_radius_ut[2], 2) +
         "</tr>\n</tbody></table></div>\n";
  out += "<div><p class=\"note\">avg " + Esc(FormatFixed(c.avg, 3)) + " counts, sensitivity " +
         Esc(Printf("%.4g", c.sensitivity)) + " µT/LSB, radius aimed at " +
         Esc(FormatFixed(f.radius_ut, 3)) + " µT.";
  if (mpu && !AsaFactorsDiffer(f)) {
    out +=
        " The three ASA factors are equal, so multiplying by them after the per-axis "
        "normalisation costs nothing here; unequal factors would re-distort the sphere by "
        "their spread.";
  } else if (mpu) {
    const double spread =
        100.0 * (f.axis_radius_ut.maxCoeff() - f.axis_radius_ut.minCoeff()) / f.radius_ut;
    out +=
        " The ASA factor multiplies after each axis was normalised by its own raw range, "
        "which re-distorts the sphere by " +
        Esc(Printf("%.1f %%", spread)) +
        "; the corrected order uses one avg_adjusted = " + Esc(FormatFixed(f.avg_adjusted, 3)) +
        " instead.";
  } else {
    out += " Offset 0: the chip subtracts the offset registers itself.";
  }
  out += " The (int16) cast truncates each axis to whole µT, shifting |B| by " +
         Esc(Printf("%.2f", f.corrected_residuals.mean_ut - imu.minmax_residuals.mean_ut)) +
         " µT on average here.</p></div></div>\n";
  return out;
}

std::string TruthTable(const ImuCalibration& imu) {
  if (!imu.minmax_truth_error && !imu.fit_truth_error) return "";
  std::string out =
      "<h3>Against the truth</h3><table class=\"truth\"><thead><tr><th>method</th>"
      "<th>offset" +
      Unit("µT") + "</th><th>shape" + Unit("%") + "</th><th>max dir" + Unit("°") +
      "</th><th>rms dir" + Unit("°") + "</th></tr></thead><tbody>\n";
  const auto row = [&](const char* label, const CalibrationError& e) {
    out += std::string("<tr><th>") + label + "</th>" + Td(e.offset_error_ut.norm(), 4) +
           Td(100.0 * e.shape_error, 4) + Td(e.direction.max_deg, 4) + Td(e.direction.rms_deg, 4) +
           "</tr>\n";
  };
  if (imu.minmax_truth_error) row("min/max", *imu.minmax_truth_error);
  if (imu.fit_truth_error) row("fit", *imu.fit_truth_error);
  return out + "</tbody></table>\n";
}

std::string Figure(const std::string& svg, const std::string& caption) {
  if (svg.empty()) return "";
  return "<figure>" + svg + "<figcaption>" + Esc(caption) + "</figcaption></figure>\n";
}

std::string Plots(const ImuCalibration& imu, const std::vector<Eigen::Vector3d>* samples) {
  if (!samples) return "<p class=\"note\">No plots: the samples were not given.</p>\n";
  const ImuPlots plots = MakeImuPlots(imu, *samples, "IMU " + imu.imu);
  std::string out = "<h3>The samples in 2-D</h3>\n";
  out += Figure(plots.raw,
                "As recorded. Hard iron moves the cloud off the origin; soft iron squashes and "
                "tilts it into an ellipse.");
  out += Figure(plots.minmax, "After the min/max correction.");
  out += Figure(plots.fit, "After the fit: the projection of a sphere fills its circle.");
  if (!plots.residuals.empty() || !plots.coverage.empty()) {
    out += "<div class=\"pair\">" +
           Figure(plots.residuals, "A narrow peak at 0 is a good calibration.") +
           Figure(plots.coverage, "Red cells: orientations never visited.") + "</div>\n";
  }
  return out;
}

// index makes the section's id: IMU names come from the file and may hold spaces.
std::string FormatImu(std::size_t index, const ImuCalibration& imu,
                      const std::vector<Eigen::Vector3d>* samples) {
  std::string out = "<section class=\"imu\" id=\"imu-" + std::to_string(index) + "\">\n<h2>IMU " +
                    Esc(imu.imu) +
                    (imu.status.ok() ? "<span class=\"badge ok\">calibrated</span>"
                                     : "<span class=\"badge fail\">not calibrated</span>") +
                    "</h2>\n";
  out += Counts(imu.samples);
  if (!imu.status.ok()) out += ErrorBox(imu);
  out += WarningsBox(imu.warnings);
  if (imu.minmax_ok) {
    out += "<div class=\"columns\"><div>" + ParameterTable(imu);
    if (imu.fit_ok) out += FitDetails(imu);
    out += "</div><div>" + ResidualTable(imu);
    if (imu.fit_ok) out += DirectionTable(imu);
    if (imu.verdict) out += GatesTable(*imu.verdict);
    out += CoverageLine(imu) + "</div></div>\n";
    if (imu.firmware) out += FirmwareSection(imu);
    out += TruthTable(imu);
  }
  out += Plots(imu, samples);
  return out + "</section>\n";
}

}  // namespace

std::string FormatHtmlReport(const std::string& source, const SensorChain& chain,
                             const std::vector<ImuCalibration>& results,
                             const std::vector<const std::vector<Eigen::Vector3d>*>& samples_ut,
                             const std::string& generated_at) {
  std::string out =
      "<!DOCTYPE html>\n<html xmlns=\"http://www.w3.org/1999/xhtml\" lang=\"en\">\n<head>\n"
      "<meta charset=\"utf-8\"/>\n"
      "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\"/>\n"
      "<title>ironfit: " +
      Esc(source) + "</title>\n<style>" + kStyle + "</style>\n</head>\n<body>\n<main>\n";
  out += "<header><h1>Magnetometer calibration <span class=\"file mono\">" + Esc(source) +
         "</span></h1>\n<p class=\"meta\"><span>sensor: " + Esc(chain.Describe()) +
         "</span><span>" + std::to_string(results.size()) +
         (results.size() == 1 ? " IMU" : " IMUs") +
         "</span><span>ironfit " IRONFIT_VERSION "</span>";
  if (!generated_at.empty()) out += "<span>" + Esc(generated_at) + "</span>";
  out += "</p></header>\n";
  if (results.empty()) out += "<p class=\"note\">No IMU in the file.</p>\n";
  for (std::size_t k = 0; k < results.size(); ++k) {
    out += FormatImu(k, results[k], k < samples_ut.size() ? samples_ut[k] : nullptr);
  }
  out +=
      "<footer>calibrated = soft_iron · (m − offset); residual = |calibrated| − radius. "
      "Made by ironfit " IRONFIT_VERSION ".</footer>\n</main>\n</body>\n</html>\n";
  return out;
}

}  // namespace ironfit
