#include "sensors/sensor_chain.h"

#include <cmath>
#include <sstream>

namespace ironfit {
namespace {

// What a unit of input (generic) or an LSB (counts) can be worth, µT: from 1 fT, beyond the
// best SQUID's resolution, to 1 T (generic: values in tesla) or 1 mT per LSB (full scale
// 33 T). Outside, the value is a typo or a wrong unit; beyond the upper end no reading would
// stay below 1e8 µT, and below the lower end the squares the fit takes underflow.
constexpr double kMinUtPerUnit = 1e-9;
constexpr double kMaxInputScale = 1e6;
constexpr double kMaxSensitivity = 1e3;

// The chips with a fuse-ROM adjustment, for messages: "ak8963 or ak8975".
std::string AsaChips() {
  std::string names;
  for (const SensorSpec& spec : SensorTable()) {
    if (spec.has_asa) names += (names.empty() ? "" : " or ") + std::string(spec.name);
  }
  return names;
}

// The chips --sensor_range applies to, for messages.
std::string RangeChips() {
  std::string names;
  for (const SensorSpec& spec : SensorTable()) {
    if (spec.ranges_by_gauss) names += (names.empty() ? "" : ", ") + std::string(spec.name);
  }
  return names;
}

// The index of the range whose full scale is `range_gauss` (0: the default); the message
// names the chip's ranges when there is none.
Status FindRange(const SensorSpec& spec, double range_gauss, std::size_t* index) {
  *index = spec.default_range;
  if (!(range_gauss >= 0.0) || !std::isfinite(range_gauss)) {
    return Status::BadInput("--sensor_range must be a full scale in gauss (0: the chip's default)");
  }
  if (range_gauss == 0.0) return Status::Ok();
  std::ostringstream given;
  given << range_gauss;
  if (!spec.ranges_by_gauss) {
    std::ostringstream message;
    message << "--sensor_range applies only to a chip with selectable ranges (" << RangeChips()
            << "); the " << spec.name;
    if (spec.ranges.empty()) {
      message << " input has no range";
    } else {
      message << " has one full scale, ±" << spec.ranges[spec.default_range].full_scale_gauss
              << " G";
    }
    return Status::BadInput(message.str());
  }
  for (std::size_t i = 0; i < spec.ranges.size(); ++i) {
    // The datasheets' figures as typed: a relative tolerance only absorbs the decimal text.
    if (std::abs(spec.ranges[i].full_scale_gauss - range_gauss) <= 1e-9 * range_gauss) {
      *index = i;
      return Status::Ok();
    }
  }
  return Status::BadInput("--sensor_range=" + given.str() + " is not a range of the " + spec.name +
                          ": its ranges are " + RangeList(spec) + " gauss");
}

Status CheckScales(const SensorOptions& options, const SensorSpec& spec) {
  const double sensitivity = options.sensitivity_ut_per_lsb;
  if (!(sensitivity >= 0.0) || !std::isfinite(sensitivity)) {
    return Status::BadInput("--sensitivity_ut must be a positive number of µT per LSB");
  }
  if (sensitivity != 0.0 && !(sensitivity >= kMinUtPerUnit && sensitivity <= kMaxSensitivity)) {
    std::ostringstream message;
    message << "--sensitivity_ut=" << sensitivity << " is no magnetometer's µT per LSB ("
            << kMinUtPerUnit << ".." << kMaxSensitivity << "; the AK8963's is 0.15)";
    return Status::BadInput(message.str());
  }
  if (!(options.input_scale > 0.0) || !std::isfinite(options.input_scale)) {
    return Status::BadInput("--input_scale must be a positive number of µT per input unit");
  }
  if (!(options.input_scale >= kMinUtPerUnit && options.input_scale <= kMaxInputScale)) {
    std::ostringstream message;
    message << "--input_scale=" << options.input_scale << " µT per input unit is no unit of field ("
            << kMinUtPerUnit << " for fT .. " << kMaxInputScale << " for T)";
    return Status::BadInput(message.str());
  }
  if (spec.model != SensorModel::kGeneric && options.input_scale != 1.0) {
    return Status::BadInput(std::string("--input_scale is for --sensor=generic (values in a unit "
                                        "of field); the ") +
                            spec.name +
                            "'s values are counts at the datasheet's µT per LSB (--sensitivity_ut "
                            "overrides it)");
  }
  if (spec.model == SensorModel::kGeneric && sensitivity > 0.0) {
    return Status::BadInput("--sensitivity_ut is for counts sensors; use --input_scale");
  }
  return Status::Ok();
}

}  // namespace

bool ParseSensorModel(const std::string& name, SensorModel* model) {
  const SensorSpec* spec = FindSensor(name);
  if (spec == nullptr) return false;
  *model = spec->model;
  return true;
}

std::string SensorModelName(SensorModel model) { return SensorSpecFor(model).name; }

double AsaAdjustment(int asa) { return (asa + 128) / 256.0; }

Status SensorOptions::Check() const {
  const SensorSpec& spec = SensorSpecFor(model);
  for (int i = 0; i < 3; ++i) {
    if (asa[i] < 0 || asa[i] > 255) {
      return Status::BadInput("--asa: fuse-ROM value " + std::to_string(asa[i]) +
                              " is outside 0..255");
    }
  }
  if (model == SensorModel::kAk8963 && ak8963_bits != 16 && ak8963_bits != 14) {
    return Status::BadInput("--ak8963_bits must be 16 or 14, not " + std::to_string(ak8963_bits));
  }
  if (model != SensorModel::kAk8963 && ak8963_bits != 16) {
    return Status::BadInput(std::string("--ak8963_bits applies only to --sensor=ak8963 (its CNTL1 "
                                        "BIT); the ") +
                            spec.name + " has no such setting");
  }
  Status status = CheckScales(*this, spec);
  if (!status.ok()) return status;
  if (!spec.has_asa && asa != std::array<int, 3>{128, 128, 128}) {
    return Status::BadInput("--asa applies only to --sensor=" + AsaChips() +
                            " (a fuse-ROM sensitivity adjustment), not to " + spec.name);
  }
  std::size_t range_index = 0;
  return FindRange(spec, range_gauss, &range_index);
}

const SensorRange* SensorChain::range() const {
  const SensorSpec& chip = spec();
  return chip.ranges.empty() ? nullptr : &chip.ranges[range_index_];
}

Status SensorChain::Create(const SensorOptions& options, SensorChain* chain) {
  Status status = options.Check();
  if (!status.ok()) return status;
  const SensorSpec& spec = SensorSpecFor(options.model);
  SensorChain result;
  result.model_ = options.model;
  result.asa_ = options.asa;
  result.ak8963_bits_ = options.ak8963_bits;
  for (const SensorAlias& alias : spec.aliases) {
    if (options.alias == alias.name) result.alias_description_ = alias.description;
  }
  if (options.model == SensorModel::kGeneric) {
    result.sensitivity_ut_per_lsb_ = options.input_scale;
    *chain = result;
    return Status::Ok();
  }
  status = FindRange(spec, options.range_gauss, &result.range_index_);
  if (!status.ok()) return status;
  // The AK8963's bit depth picks its setting (the full scale is the same).
  if (options.model == SensorModel::kAk8963 && options.ak8963_bits == 14) result.range_index_ = 1;
  const SensorRange& range = spec.ranges[result.range_index_];
  result.sensitivity_ut_per_lsb_ = range.ut_per_lsb;
  result.min_raw_ = range.min_raw;
  result.max_raw_ = range.max_raw;
  result.saturation_low_ = range.saturation_low;
  result.saturation_high_ = range.saturation_high;
  result.centre_counts_ = spec.centre_counts;
  if (spec.has_asa) {
    for (int i = 0; i < 3; ++i) result.adjustment_[i] = AsaAdjustment(options.asa[i]);
  }
  if (options.sensitivity_ut_per_lsb > 0.0) {
    result.sensitivity_ut_per_lsb_ = options.sensitivity_ut_per_lsb;
  }
  *chain = result;
  return Status::Ok();
}

std::string SensorChain::Describe() const {
  const SensorSpec& chip = spec();
  std::ostringstream out;
  out << chip.name;
  if (!alias_description_.empty()) out << " (" << alias_description_ << ")";
  if (model_ == SensorModel::kGeneric) {
    out << ", " << sensitivity_ut_per_lsb_ << " µT per input unit";
    return out.str();
  }
  if (model_ == SensorModel::kAk8963) out << ", " << ak8963_bits_ << "-bit";
  if (chip.ranges_by_gauss) out << ", ±" << range_gauss() << " G";
  out << ", " << sensitivity_ut_per_lsb_ << " µT/LSB";
  if (chip.has_asa) {
    out << ", ASA " << asa_[0] << "," << asa_[1] << "," << asa_[2] << " (×" << adjustment_[0]
        << ", ×" << adjustment_[1] << ", ×" << adjustment_[2] << ")";
  }
  return out.str();
}

}  // namespace ironfit
