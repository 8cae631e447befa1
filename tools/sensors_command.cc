// `ironfit sensors`: the sensor registry (sensors/sensor_registry.h) as a table, one line per
// range: the names --sensor takes, the full scales --sensor_range takes with µT per count, the
// default, the output register's limits and how the chip shows an overflow.
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "common/outcome.h"
#include "report/text_table.h"
#include "sensors/sensor_registry.h"
#include "tools/command_line.h"
#include "tools/commands.h"

namespace ironfit {
namespace {

using Row = std::vector<std::string>;

std::string Number(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.6g", value);
  return text;
}

std::string Counts(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.0f", value);
  return text;
}

std::string Aliases(const SensorSpec& spec) {
  std::string names;
  for (const SensorAlias& alias : spec.aliases) {
    names += (names.empty() ? "" : ", ") + std::string(alias.name);
  }
  return names.empty() ? "-" : names;
}

void AddChip(const SensorSpec& spec, std::vector<Row>* rows) {
  if (spec.ranges.empty()) {
    rows->push_back(
        {spec.name, Aliases(spec), "-", "--input_scale", "", "any number", spec.overflow});
    return;
  }
  for (std::size_t i = 0; i < spec.ranges.size(); ++i) {
    const SensorRange& range = spec.ranges[i];
    std::string scale = "±" + Number(range.full_scale_gauss) + " G";
    if (range.label[0] != '\0') scale += std::string(" ") + range.label;
    std::string output = Counts(range.min_raw) + ".." + Counts(range.max_raw);
    if (spec.centre_counts != 0) output += ", zero " + Counts(spec.centre_counts);
    const bool first = i == 0;
    rows->push_back({first ? spec.name : "", first ? Aliases(spec) : "", scale,
                     Number(range.ut_per_lsb),
                     i == spec.default_range && spec.ranges.size() > 1 ? "yes" : "", output,
                     first ? spec.overflow : ""});
  }
}

// Left-aligned columns two spaces apart, widths in characters ("±" and "µ" are one wide).
// TextTable right-aligns all but the first column, which suits numbers, not these names.
std::string Render(const std::vector<Row>& rows) {
  std::vector<std::size_t> widths(rows.front().size(), 0);
  for (const Row& row : rows) {
    for (std::size_t c = 0; c < row.size(); ++c) {
      widths[c] = std::max(widths[c], DisplayWidth(row[c]));
    }
  }
  std::string text;
  for (const Row& row : rows) {
    std::string line;
    for (std::size_t c = 0; c < row.size(); ++c) {
      line += row[c];
      if (c + 1 < row.size()) line += std::string(widths[c] - DisplayWidth(row[c]) + 2, ' ');
    }
    while (!line.empty() && line.back() == ' ') line.pop_back();
    text += line + "\n";
  }
  return text;
}

}  // namespace

int RunSensorsCommand(const std::vector<std::string>& arguments) {
  if (!arguments.empty()) return ReportFailure(Status::BadInput("sensors takes no arguments"));
  std::vector<Row> rows = {
      {"name", "aliases", "range", "µT/LSB", "default", "output counts", "overflow"}};
  for (const SensorSpec& spec : SensorTable()) AddChip(spec, &rows);
  std::cout << Render(rows)
            << "\n--sensor=NAME takes a name or an alias; --sensor_range=G (gauss) one of a "
               "chip's ranges\n(default: the line marked yes); --ak8963_bits=14 the AK8963's "
               "14-bit output.\nCounts at an output limit or with the overflow flag set are "
               "counted as saturated,\nnot fitted. hmc5883l: the registers hold X, Z, Y; ironfit "
               "takes the columns by name\n(x, y, z or --columns).\n";
  return ExitStatus(Outcome::kCalibrated);
}

}  // namespace ironfit
