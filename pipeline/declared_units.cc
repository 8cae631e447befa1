#include "pipeline/declared_units.h"

#include <fmt/format.h>

#include <cmath>
#include <string>

namespace ironfit {
namespace {

// "is a MotionCal stream, whose magnetometer values are in 0.1 µT": what the file says of its
// unit, after its name.
std::string DeclaredUnit(const SampleTable& table) {
  const double ut = table.declared_ut_per_value;
  if (table.format == "motioncal") {
    return fmt::format("is a MotionCal stream, whose magnetometer values are in {:g} µT", ut);
  }
  if (table.format == "ulog") {
    return fmt::format("is a PX4 ULog, whose magnetometer values are in gauss ({:g} µT)", ut);
  }
  return fmt::format("names its field columns in µT ({:g} µT per value)", ut);
}

// Whether every axis of `chain` turns a value into `ut_per_value` µT. Relative 1e-9: the flags
// are decimal texts of the same number (0.1 as written), not measurements.
bool SameScale(const SensorChain& chain, double ut_per_value) {
  const Eigen::Vector3d ut = chain.adjustment() * chain.sensitivity_ut_per_lsb();
  return (ut.array() - ut_per_value).abs().maxCoeff() <= 1e-9 * ut_per_value;
}

}  // namespace

Status ChainForTable(const SampleTable& table, const FitSettings& settings, SensorChain* chain) {
  const double declared = table.declared_ut_per_value;
  if (!(declared > 0.0) ||
      (!settings.sensor_flags.empty() && SameScale(settings.chain, declared))) {
    *chain = settings.chain;
    return Status::Ok();
  }
  if (settings.sensor_flags.empty()) {
    SensorOptions options;
    options.input_scale = declared;
    const Status status = SensorChain::Create(options, chain);
    if (!status.ok()) return Status::BadInput(table.source + ": " + status.message());
    return Status::Ok();
  }
  std::string flags;
  for (const std::string& flag : settings.sensor_flags) flags += (flags.empty() ? "" : " ") + flag;
  const bool one = settings.sensor_flags.size() == 1;
  return Status::BadInput(fmt::format(
      "{} {}: {} {} not apply (leave {} out and ironfit reads the values in {:g} µT)", table.source,
      DeclaredUnit(table), flags, one ? "does" : "do", one ? "it" : "them", declared));
}

}  // namespace ironfit
