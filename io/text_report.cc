#include "io/text_report.h"

#include "io/text_table.h"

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

std::string FormatImu(const ImuCalibration& imu) {
  std::string out = "IMU " + imu.imu + ": " + std::to_string(imu.samples.read) + " samples read, " +
                    std::to_string(imu.samples.used) + " used, " +
                    std::to_string(imu.samples.saturated) + " saturated\n";
  if (!imu.status.ok()) {
    out += "  not calibrated: " + imu.status.message() + "\n";
  } else {
    const MinMaxCalibration& minmax = imu.minmax;
    const Eigen::Vector3d diagonal = minmax.AsCalibration().soft_iron.diagonal();
    TextTable parameters;
    parameters.AddRow({"min/max (seed method)", "x", "y", "z"});
    parameters.AddRow(VectorRow("offset µT", minmax.offset_ut, 3));
    parameters.AddRow(VectorRow("scale µT (half range)", minmax.scale_ut, 3));
    parameters.AddRow(VectorRow("soft iron (average/scale)", diagonal, 5));
    out += "\n" + parameters.Render("  ");
    out += "  radius (average of scales)  " + FormatFixed(minmax.average_ut, 3) + " µT\n";

    TextTable residuals;
    residuals.AddRow(
        {"residual |cal| − radius", "rms µT", "mean µT", "stddev µT", "max µT", "p95 µT", "rms %"});
    residuals.AddRow(StatsRow("raw, offset removed", imu.raw_residuals));
    residuals.AddRow(StatsRow("min/max", imu.minmax_residuals));
    out += "\n" + residuals.Render("  ");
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
