#include "tools/sensor_flags.h"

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

DECLARE_string(model);
DECLARE_string(loss);

namespace ironfit {

FitParameters FitParametersFromFlags() {
  FitParameters parameters;
  parameters.sensor = FLAGS_sensor;
  parameters.asa = FLAGS_asa;
  parameters.ak8963_bits = FLAGS_ak8963_bits;
  parameters.sensitivity_ut = FLAGS_sensitivity_ut;
  parameters.input_scale = FLAGS_input_scale;
  parameters.field_ut = FLAGS_field_ut;
  parameters.field_ut_given = !gflags::GetCommandLineFlagInfoOrDie("field_ut").is_default;
  parameters.columns = FLAGS_columns;
  parameters.imu_column = FLAGS_imu_column;
  parameters.hofl_column = FLAGS_hofl_column;
  parameters.model = FLAGS_model;
  parameters.loss = FLAGS_loss;
  parameters.truth = FLAGS_truth;
  return parameters;
}

Status SensorFromFlags(SensorChain* chain) {
  return SensorChainFor(FitParametersFromFlags(), chain);
}

}  // namespace ironfit
