// A sample table turned into one set of field samples per IMU by the sensor chain.
#ifndef IRONFIT_PIPELINE_IMU_SAMPLES_H_
#define IRONFIT_PIPELINE_IMU_SAMPLES_H_

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "io/samples_csv.h"
#include "sensors/sensor_chain.h"
#include "solver/firmware_judgement.h"

namespace ironfit {

struct ImuSamples {
  std::string name;                       // "0" when the file has no IMU column.
  std::vector<Eigen::Vector3d> field_ut;  // Unsaturated samples after the sensor chain.
  // The table row of each: table.values[rows[i]] is the sample as written in the file, and
  // table.LineOf(rows[i]) its line. Empty when sample i is row i (no IMU column, nothing left
  // out): see RowOf.
  std::vector<uint32_t> rows;
  std::size_t read = 0;  // Rows of this IMU, saturated ones included.
  std::size_t saturated = 0;

  std::size_t RowOf(std::size_t sample) const { return rows.empty() ? sample : rows[sample]; }
};

// What a samples file of this sensor must hold: whole counts within the register's range for a
// counts sensor (with a message naming it), and the AK8963's overflow column if present.
// Column choices are left as they are.
SamplesCsvOptions CsvOptionsForSensor(const SensorChain& chain, SamplesCsvOptions options = {});

// How the legacy firmware formula sees this sensor's counts, for CalibrateOptions::firmware:
// the two counts sensors it names (AK8963 as MPU9250, LIS2MDL); none for generic input.
std::optional<FirmwareOptions> FirmwareOptionsForSensor(const SensorChain& chain);

// Saturated rows (at the output limit or with the overflow flag set) are counted, not kept.
std::vector<ImuSamples> SplitByImu(const SampleTable& table, const SensorChain& chain);
// The same, but a table without an IMU column gives its values up to the one IMU, converted in
// place: no second array of all samples (table.values is left empty). The values as written
// are chain.ToRaw(field_ut[i]), exactly so for whole counts once rounded.
std::vector<ImuSamples> SplitByImu(SampleTable&& table, const SensorChain& chain);

}  // namespace ironfit

#endif  // IRONFIT_PIPELINE_IMU_SAMPLES_H_
