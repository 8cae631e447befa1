// The sensor registry: one table of datasheet facts per magnetometer chip, from which the sensor
// chain (sensors/sensor_chain.h), the CSV reader's range check, `ironfit sensors` and the
// calibration file take what they know of a chip. Adding a chip is one SensorModel value and one
// row in sensor_registry.cc (with its datasheet citation), and its tests
// (tests/sensor_registry_test.cc): see docs/development.md, "Adding a sensor".
#ifndef IRONFIT_SENSORS_SENSOR_REGISTRY_H_
#define IRONFIT_SENSORS_SENSOR_REGISTRY_H_

#include <cstddef>
#include <string>
#include <vector>

namespace ironfit {

// Every row of the table has one value; kGeneric is input already in a unit of field.
enum class SensorModel {
  kGeneric,
  kAk8963,
  kLis2mdl,
  kAk8975,
  kAk09916,
  kLis3mdl,
  kLsm9ds1,
  kHmc5883l,
  kQmc5883l,
  kMmc5983ma,
  kMmc5983ma16,
  kIst8310,
  kBmm150,
  kBno055,
  kRm3100,
  kRm3100Cc100,
  kRm3100Cc300,
};

// One output setting of a chip: a full scale and what its counts mean there.
struct SensorRange {
  const char* label;        // "" or what selects it when the full scale does not: "14-bit".
  double full_scale_gauss;  // ± this field in gauss (the datasheet's measurement range).
  double ut_per_lsb;        // µT per count (100 µT = 1 G).
  // The output register as a file holds it: values outside mean another chip or mode.
  double min_raw;
  double max_raw;
  // A count at or below saturation_low, or at or above saturation_high, is clipped.
  double saturation_low;
  double saturation_high;
};

// How a chip flags an overflow in a column of its own, beside the three axes.
enum class OverflowColumn {
  kNone,
  kHofl,  // AKM ST2 HOFL: a hofl column (0/1) or the st2 byte (bit 3).
  kOvl,   // QMC5883L status register 06H OVL (bit 1): an ovl column (0/1).
};

struct SensorAlias {
  const char* name;         // "mpu9250".
  const char* description;  // "the MPU-9250's magnetometer", for Describe.
};

struct SensorSpec {
  SensorModel model;
  const char* name;  // What --sensor takes and the calibration file records: "ak8963".
  std::vector<SensorAlias> aliases;
  const char* chip;                 // As the datasheet names it: "AK8963".
  std::vector<SensorRange> ranges;  // Empty for generic.
  std::size_t default_range;        // Index into ranges: the setting used unless one is chosen.
  bool ranges_by_gauss;             // --sensor_range chooses among ranges.
  double centre_counts;   // The zero-field count: 0, or the middle code of offset-binary output.
  double overflow_value;  // A count an axis holds on overflow, or 0 for none.
  OverflowColumn overflow_column;
  bool has_asa;            // Per-axis fuse-ROM sensitivity adjustment (ASA + 128) / 256.
  const char* axis_order;  // What the registers hold in order, and what ironfit expects.
  const char* overflow;    // How overflow shows, for `ironfit sensors`.
  const char* source;      // The datasheet and section the numbers come from.
};

// All rows, generic first, in the order `ironfit sensors` prints them.
const std::vector<SensorSpec>& SensorTable();
// The row of a model (every model has one).
const SensorSpec& SensorSpecFor(SensorModel model);
// A chip by its name or an alias (case-insensitive); nullptr when none. *alias is set to the
// alias named, or nullptr when the name itself was.
const SensorSpec* FindSensor(const std::string& name, const SensorAlias** alias = nullptr);
// "generic, ak8963 (mpu9250), ...": every name, aliases in brackets, for messages.
std::string KnownSensorNames();
// The known name or alias nearest to an unknown one, if it is a likely typo; "" otherwise.
std::string SuggestSensorName(const std::string& name);
// "0.88, 1.3, 1.9" (gauss), the ranges --sensor_range takes for a chip.
std::string RangeList(const SensorSpec& spec);

}  // namespace ironfit

#endif  // IRONFIT_SENSORS_SENSOR_REGISTRY_H_
