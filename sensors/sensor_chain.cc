#include "sensors/sensor_chain.h"

#include <cmath>
#include <sstream>

namespace ironfit {
namespace {

// Datasheet sensitivities, µT per LSB.
constexpr double kAk8963Sensitivity16Bit = 0.15;  // AK8963 datasheet, table 8.3.
constexpr double kAk8963Sensitivity14Bit = 0.6;
constexpr double kLis2mdlSensitivity = 0.15;  // LIS2MDL datasheet: 1.5 mgauss/LSB.

// Output limits. The AK8963 registers stop 8 counts (16-bit) or 2 counts (14-bit) short of the
// two's-complement extremes: a count at the limit is the clipped value, not a measurement.
constexpr double kAk8963Limit16Bit = 32760;
constexpr double kAk8963Limit14Bit = 8190;
constexpr double kInt16Min = -32768;
constexpr double kInt16Max = 32767;

// What a unit of input (generic) or an LSB (counts) can be worth, µT: from 1 fT, beyond the
// best SQUID's resolution, to 1 T (generic: values in tesla) or 1 mT per LSB (full scale
// 33 T). Outside, the value is a typo or a wrong unit; beyond the upper end no reading would
// stay below 1e8 µT, and below the lower end the squares the fit takes underflow.
constexpr double kMinUtPerUnit = 1e-9;
constexpr double kMaxInputScale = 1e6;
constexpr double kMaxSensitivity = 1e3;

}  // namespace

bool ParseSensorModel(const std::string& name, SensorModel* model) {
  if (name == "generic") {
    *model = SensorModel::kGeneric;
  } else if (name == "ak8963") {
    *model = SensorModel::kAk8963;
  } else if (name == "lis2mdl") {
    *model = SensorModel::kLis2mdl;
  } else {
    return false;
  }
  return true;
}

std::string SensorModelName(SensorModel model) {
  switch (model) {
    case SensorModel::kAk8963:
      return "ak8963";
    case SensorModel::kLis2mdl:
      return "lis2mdl";
    case SensorModel::kGeneric:
      break;
  }
  return "generic";
}

double AsaAdjustment(int asa) { return (asa + 128) / 256.0; }

Status SensorOptions::Check() const {
  for (int i = 0; i < 3; ++i) {
    if (asa[i] < 0 || asa[i] > 255) {
      return Status::BadInput("--asa: fuse-ROM value " + std::to_string(asa[i]) +
                              " is outside 0..255");
    }
  }
  if (model == SensorModel::kAk8963 && ak8963_bits != 16 && ak8963_bits != 14) {
    return Status::BadInput("--ak8963_bits must be 16 or 14, not " + std::to_string(ak8963_bits));
  }
  if (!(sensitivity_ut_per_lsb >= 0.0) || !std::isfinite(sensitivity_ut_per_lsb)) {
    return Status::BadInput("--sensitivity_ut must be a positive number of µT per LSB");
  }
  if (sensitivity_ut_per_lsb != 0.0 &&
      !(sensitivity_ut_per_lsb >= kMinUtPerUnit && sensitivity_ut_per_lsb <= kMaxSensitivity)) {
    std::ostringstream message;
    message << "--sensitivity_ut=" << sensitivity_ut_per_lsb << " is no magnetometer's µT per LSB ("
            << kMinUtPerUnit << ".." << kMaxSensitivity << "; the AK8963's is 0.15)";
    return Status::BadInput(message.str());
  }
  if (!(input_scale > 0.0) || !std::isfinite(input_scale)) {
    return Status::BadInput("--input_scale must be a positive number of µT per input unit");
  }
  if (!(input_scale >= kMinUtPerUnit && input_scale <= kMaxInputScale)) {
    std::ostringstream message;
    message << "--input_scale=" << input_scale << " µT per input unit is no unit of field ("
            << kMinUtPerUnit << " for fT .. " << kMaxInputScale << " for T)";
    return Status::BadInput(message.str());
  }
  if (model != SensorModel::kAk8963 && asa != std::array<int, 3>{128, 128, 128}) {
    return Status::BadInput("--asa applies only to --sensor=ak8963");
  }
  return Status::Ok();
}

Status SensorChain::Create(const SensorOptions& options, SensorChain* chain) {
  Status status = options.Check();
  if (!status.ok()) return status;
  SensorChain result;
  result.model_ = options.model;
  result.asa_ = options.asa;
  result.ak8963_bits_ = options.ak8963_bits;
  switch (options.model) {
    case SensorModel::kGeneric:
      result.sensitivity_ut_per_lsb_ = options.input_scale;
      break;
    case SensorModel::kAk8963: {
      const bool bits16 = options.ak8963_bits == 16;
      result.sensitivity_ut_per_lsb_ = bits16 ? kAk8963Sensitivity16Bit : kAk8963Sensitivity14Bit;
      result.saturation_high_ = bits16 ? kAk8963Limit16Bit : kAk8963Limit14Bit;
      result.saturation_low_ = -result.saturation_high_;
      // A 14-bit value is sign-extended into the 16-bit register.
      result.min_raw_ = bits16 ? kInt16Min : -8192;
      result.max_raw_ = bits16 ? kInt16Max : 8191;
      for (int i = 0; i < 3; ++i) result.adjustment_[i] = AsaAdjustment(options.asa[i]);
      break;
    }
    case SensorModel::kLis2mdl:
      result.sensitivity_ut_per_lsb_ = kLis2mdlSensitivity;
      // Full scale is exactly ±32768 LSB (±49.152 gauss): the register clips at its extremes.
      result.saturation_low_ = kInt16Min;
      result.saturation_high_ = kInt16Max;
      result.min_raw_ = kInt16Min;
      result.max_raw_ = kInt16Max;
      break;
  }
  if (options.sensitivity_ut_per_lsb > 0.0) {
    if (options.model == SensorModel::kGeneric) {
      return Status::BadInput("--sensitivity_ut is for counts sensors; use --input_scale");
    }
    result.sensitivity_ut_per_lsb_ = options.sensitivity_ut_per_lsb;
  }
  *chain = result;
  return Status::Ok();
}

std::string SensorChain::Describe() const {
  std::ostringstream out;
  out << SensorModelName(model_);
  if (model_ == SensorModel::kGeneric) {
    out << ", " << sensitivity_ut_per_lsb_ << " µT per input unit";
    return out.str();
  }
  if (model_ == SensorModel::kAk8963) out << ", " << ak8963_bits_ << "-bit";
  out << ", " << sensitivity_ut_per_lsb_ << " µT/LSB";
  if (model_ == SensorModel::kAk8963) {
    out << ", ASA " << asa_[0] << "," << asa_[1] << "," << asa_[2] << " (×" << adjustment_[0]
        << ", ×" << adjustment_[1] << ", ×" << adjustment_[2] << ")";
  }
  return out.str();
}

}  // namespace ironfit
