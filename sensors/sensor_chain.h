// The sensor chain: raw output values -> magnetic field in µT.
//
//   field_ut[i] = (raw[i] - centre) · adjustment[i] · sensitivity_ut_per_lsb
//
// with adjustment[i] = (ASA[i] + 128) / 256 for the AKM chips with a fuse ROM (AK8963 datasheet
// 8.3.11, AK8975 8.3.11) and 1 for every other sensor, and centre the zero-field count of an
// offset-binary output (MMC5983MA), 0 for two's complement. The chip's facts (sensitivity per
// range, register limits, clipping levels) come from its row in sensors/sensor_registry.h. For
// `generic` input the "raw" value is already a field in some unit and sensitivity_ut_per_lsb
// is the µT per input unit.
//
// Saturation is judged on the raw counts, before any adjustment, because it is the ADC's
// output register that clips, or holds the chip's overflow value (HMC5883L: -4096).
#ifndef IRONFIT_SENSORS_SENSOR_CHAIN_H_
#define IRONFIT_SENSORS_SENSOR_CHAIN_H_

#include <Eigen/Core>
#include <array>
#include <limits>
#include <string>

#include "common/status.h"
#include "sensors/sensor_registry.h"

namespace ironfit {

// A name or alias of the registry ("generic", "ak8963", "mpu9250", ...; case-insensitive);
// false for any other name.
bool ParseSensorModel(const std::string& name, SensorModel* model);
// The registry's name of the model: "ak8963".
std::string SensorModelName(SensorModel model);

// The AK8963 sensitivity adjustment factor, (ASA + 128) / 256, for a fuse-ROM value 0..255.
double AsaAdjustment(int asa);

struct SensorOptions {
  SensorModel model = SensorModel::kGeneric;
  // The alias the user named (e.g. "mpu9250"), for Describe; empty for the chip's own name.
  std::string alias;
  // Fuse-ROM values ASAX, ASAY, ASAZ (AK8963, AK8975); 128 means no adjustment.
  std::array<int, 3> asa = {128, 128, 128};
  // AK8963 output bit depth (CNTL1 BIT): 16 or 14.
  int ak8963_bits = 16;
  // µT per LSB; 0 selects the datasheet value for the range (sensors/sensor_registry.cc).
  double sensitivity_ut_per_lsb = 0.0;
  // Full scale in gauss for a chip with selectable ranges (--sensor_range); 0: the chip's
  // power-on default.
  double range_gauss = 0.0;
  // generic only: µT per input unit (100 for gauss, 0.001 for nT).
  double input_scale = 1.0;

  // Whether the options describe a real sensor; the message names the offending value.
  Status Check() const;
};

class SensorChain {
 public:
  // A generic chain with unit scale.
  SensorChain() = default;
  // Fails (kBadInput) when options.Check() does.
  static Status Create(const SensorOptions& options, SensorChain* chain);

  SensorModel model() const { return model_; }
  // The chip's row in the registry.
  const SensorSpec& spec() const { return SensorSpecFor(model_); }
  // The output setting in use (nullptr for generic input).
  const SensorRange* range() const;
  // Full scale in gauss of the setting in use; 0 for generic input.
  double range_gauss() const { return range() == nullptr ? 0.0 : range()->full_scale_gauss; }
  // The zero-field count (offset-binary output); 0 for two's complement and generic input.
  double centre_counts() const { return centre_counts_; }
  // True when the input values are integer output counts of the sensor's register.
  bool reads_counts() const { return model_ != SensorModel::kGeneric; }
  // Inclusive range of raw values the output register can hold; values outside it mean the
  // file was not written by this sensor in this mode. Infinite for generic input.
  double min_raw() const { return min_raw_; }
  double max_raw() const { return max_raw_; }
  // The register's clipping levels: a count at or beyond either is saturated.
  double saturation_low() const { return saturation_low_; }
  double saturation_high() const { return saturation_high_; }
  const std::array<int, 3>& asa() const { return asa_; }
  const Eigen::Vector3d& adjustment() const { return adjustment_; }
  double sensitivity_ut_per_lsb() const { return sensitivity_ut_per_lsb_; }
  int ak8963_bits() const { return ak8963_bits_; }

  // True when any axis reached the output limit (never for generic input). Inline: it runs
  // once per row.
  bool IsSaturated(const Eigen::Vector3d& raw) const {
    if (model_ == SensorModel::kGeneric) return false;
    return raw[0] >= saturation_high_ || raw[1] >= saturation_high_ || raw[2] >= saturation_high_ ||
           raw[0] <= saturation_low_ || raw[1] <= saturation_low_ || raw[2] <= saturation_low_;
  }
  Eigen::Vector3d ToMicrotesla(const Eigen::Vector3d& raw) const {
    return (raw.array() - centre_counts_).matrix().cwiseProduct(adjustment_) *
           sensitivity_ut_per_lsb_;
  }
  // The inverse of ToMicrotesla (not rounded to counts).
  Eigen::Vector3d ToRaw(const Eigen::Vector3d& field_ut) const {
    return (field_ut.cwiseQuotient(adjustment_) / sensitivity_ut_per_lsb_).array() + centre_counts_;
  }
  // One line for a report, e.g. "ak8963, 16-bit, 0.15 µT/LSB, ASA 176,178,165", or
  // "hmc5883l, ±1.3 G, 0.0917431 µT/LSB"; an alias is named: "ak8963 (the MPU-9250's
  // magnetometer), 16-bit, ...".
  std::string Describe() const;

 private:
  SensorModel model_ = SensorModel::kGeneric;
  std::string alias_description_;  // "the MPU-9250's magnetometer" when named by an alias.
  std::size_t range_index_ = 0;
  double centre_counts_ = 0.0;
  std::array<int, 3> asa_ = {128, 128, 128};
  int ak8963_bits_ = 16;
  Eigen::Vector3d adjustment_ = Eigen::Vector3d::Ones();
  double sensitivity_ut_per_lsb_ = 1.0;
  double min_raw_ = -std::numeric_limits<double>::infinity();
  double max_raw_ = std::numeric_limits<double>::infinity();
  double saturation_low_ = -std::numeric_limits<double>::infinity();
  double saturation_high_ = std::numeric_limits<double>::infinity();
};

}  // namespace ironfit

#endif  // IRONFIT_SENSORS_SENSOR_CHAIN_H_
