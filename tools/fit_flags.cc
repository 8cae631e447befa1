#include "tools/fit_flags.h"

#include "report/autopilot_params.h"
#include "report/firmware_header.h"
#include "tools/command_line.h"
#include "tools/sensor_flags.h"

DEFINE_string(model, "full", "soft-iron model: full, diagonal, sphere, or auto");
DEFINE_string(loss, "cauchy", "robust loss for samples far off the ellipsoid: cauchy, huber, none");
DEFINE_string(json, "", "write the calibration file here ('-': stdout, the report goes to stderr)");
DEFINE_string(header, "", "write a C header for firmware here (every sensor)");
DEFINE_string(report, "", "write a self-contained HTML report with plots here");
DEFINE_string(plots, "", "write each IMU's SVG plots into this directory (made if missing)");
DEFINE_string(ardupilot, "", "write ArduPilot compass parameters (.parm) here");
DEFINE_string(px4, "", "write PX4 magnetometer parameters (QGroundControl .params) here");
DEFINE_int32(compass_index, 0,
             "with --ardupilot/--px4: write compass N's parameters (1-3; PX4 1-4, as CAL_MAG<N-1>) "
             "for the only IMU, or for the N-th IMU of several; 0: one compass per IMU");

namespace ironfit {

Status FitSettingsFromFlags(FitSettings* settings, OutputTemplates* outputs) {
  if (FlagGiven("truth_output")) {
    return Status::BadInput(
        "--truth_output is where synth writes a truth file; fit reads one with --truth=PATH");
  }
  QualityGates gates;
  Status status = GatesFromFlags(&gates);
  if (status.ok()) status = MakeFitSettings(FitParametersFromFlags(), gates, settings);
  if (status.ok() && !FLAGS_header.empty()) {
    status = CheckFirmwareHeaderSensor(settings->chain);
  }
  if (status.ok()) {
    status = CheckCompassIndex(FLAGS_compass_index, !FLAGS_ardupilot.empty(), !FLAGS_px4.empty());
  }
  *outputs = {FLAGS_json, FLAGS_header, FLAGS_report, FLAGS_plots, FLAGS_ardupilot, FLAGS_px4};
  return status;
}

}  // namespace ironfit
