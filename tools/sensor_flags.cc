#include "tools/sensor_flags.h"

#include <charconv>
#include <cmath>

#include "tools/command_line.h"

DEFINE_string(sensor, "generic",
              "generic: values already in a unit of field (see --input_scale); ak8963, lis2mdl: "
              "raw int16 counts");
DEFINE_string(asa, "128,128,128", "AK8963 fuse-ROM sensitivity adjustment values ASAX,ASAY,ASAZ");
DEFINE_int32(ak8963_bits, 16, "AK8963 output bit depth (CNTL1 BIT): 16 or 14");
DEFINE_double(sensitivity_ut, 0.0,
              "µT per LSB, overriding the datasheet value (AK8963 16-bit and LIS2MDL: 0.15)");
DEFINE_double(input_scale, 1.0, "generic sensor: µT per input unit (100 for gauss)");
DEFINE_double(field_ut, 0.0,
              "local field magnitude in µT: the radius of the reference sphere (synth: the "
              "field to simulate, default 48)");
DEFINE_string(columns, "", "the three field columns of the CSV header (default x,y,z or mx,my,mz)");
DEFINE_string(imu_column, "", "a column naming the sensor of each row; each is fitted on its own");
DEFINE_string(hofl_column, "",
              "AK8963 overflow column: 0/1, or the ST2 status byte if named st2 (default: a "
              "column named hofl or st2)");
DEFINE_string(truth, "", "fit: report errors against this synthetic truth file; synth: write it");

namespace ironfit {

Status ParseNumberList(const std::string& flag, const std::string& text, int count,
                       std::vector<double>* values) {
  const std::vector<std::string> items = SplitList(text);
  if (static_cast<int>(items.size()) != count) {
    return Status::BadInput("--" + flag + " needs " + std::to_string(count) +
                            " comma-separated numbers, not '" + text + "'");
  }
  values->clear();
  for (const std::string& item : items) {
    double value = 0.0;
    const char* end = item.data() + item.size();
    const auto [ptr, ec] = std::from_chars(item.data(), end, value);
    if (ec != std::errc() || ptr != end || !std::isfinite(value)) {
      return Status::BadInput("--" + flag + ": '" + item + "' is not a finite number");
    }
    values->push_back(value);
  }
  return Status::Ok();
}

Status SensorFromFlags(SensorChain* chain) {
  SensorOptions options;
  if (!ParseSensorModel(FLAGS_sensor, &options.model)) {
    return Status::BadInput("--sensor: '" + FLAGS_sensor + "' is not generic, ak8963 or lis2mdl");
  }
  std::vector<double> asa;
  Status status = ParseNumberList("asa", FLAGS_asa, 3, &asa);
  if (!status.ok()) return status;
  for (int i = 0; i < 3; ++i) {
    if (asa[i] != std::floor(asa[i]) || asa[i] < 0 || asa[i] > 255) {
      return Status::BadInput("--asa: fuse-ROM value " + SplitList(FLAGS_asa)[i] +
                              " is not a whole number 0..255");
    }
    options.asa[i] = static_cast<int>(asa[i]);
  }
  options.ak8963_bits = FLAGS_ak8963_bits;
  if (FLAGS_sensitivity_ut < 0.0) {
    return Status::BadInput("--sensitivity_ut must be a positive number of µT per LSB");
  }
  options.sensitivity_ut_per_lsb = FLAGS_sensitivity_ut;
  options.input_scale = FLAGS_input_scale;
  return SensorChain::Create(options, chain);
}

}  // namespace ironfit
