// The sensor chain: raw output values -> magnetic field in µT.
//
//   field_ut[i] = raw[i] · adjustment[i] · sensitivity_ut_per_lsb
//
// with adjustment[i] = (ASA[i] + 128) / 256 for the AK8963 (fuse-ROM sensitivity adjustment,
// AK8963 datasheet 8.3.11) and 1 for every other sensor. For `generic` input the "raw" value
// is already a field in some unit and sensitivity_ut_per_lsb is the µT per input unit.
//
// Saturation is judged on the raw counts, before any adjustment, because it is the ADC's
// output register that clips: AK8963 16-bit output spans -32760..32760 (0.15 µT/LSB, 4912 µT),
// 14-bit output -8190..8190 (0.6 µT/LSB); LIS2MDL is a plain int16 at 1.5 mG = 0.15 µT/LSB.
#ifndef IRONFIT_SENSORS_SENSOR_CHAIN_H_
#define IRONFIT_SENSORS_SENSOR_CHAIN_H_

#include <Eigen/Core>
#include <array>
#include <limits>
#include <string>

#include "common/status.h"

namespace ironfit {

enum class SensorModel { kGeneric, kAk8963, kLis2mdl };

// "generic", "ak8963", "lis2mdl"; false for any other name.
bool ParseSensorModel(const std::string& name, SensorModel* model);
std::string SensorModelName(SensorModel model);

// The AK8963 sensitivity adjustment factor, (ASA + 128) / 256, for a fuse-ROM value 0..255.
double AsaAdjustment(int asa);

struct SensorOptions {
  SensorModel model = SensorModel::kGeneric;
  // AK8963 fuse-ROM values ASAX, ASAY, ASAZ; 128 means no adjustment.
  std::array<int, 3> asa = {128, 128, 128};
  // AK8963 output bit depth (CNTL1 BIT): 16 or 14.
  int ak8963_bits = 16;
  // µT per LSB; 0 selects the datasheet value (0.15 for AK8963 16-bit and LIS2MDL, 0.6 for
  // AK8963 14-bit).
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
    return raw.cwiseProduct(adjustment_) * sensitivity_ut_per_lsb_;
  }
  // The inverse of ToMicrotesla (not rounded to counts).
  Eigen::Vector3d ToRaw(const Eigen::Vector3d& field_ut) const {
    return field_ut.cwiseQuotient(adjustment_) / sensitivity_ut_per_lsb_;
  }
  // One line for a report, e.g. "ak8963, 16-bit, 0.15 µT/LSB, ASA 176,178,165".
  std::string Describe() const;

 private:
  SensorModel model_ = SensorModel::kGeneric;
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
