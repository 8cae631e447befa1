// Every output of a calibration run, made once for the command line and the service alike: the
// calibration file (docs/calibration-format.md), the firmware header, the HTML report and the
// SVG plots. `ironfit fit` writes the ones asked for to files; `ironfit serve` stores the
// calibration and the header.
#ifndef IRONFIT_PIPELINE_RUN_OUTPUTS_H_
#define IRONFIT_PIPELINE_RUN_OUTPUTS_H_

#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "common/status.h"
#include "pipeline/calibration_run.h"
#include "pipeline/output_paths.h"

namespace ironfit {

// Which outputs to make besides the calibration file, and how they name the run.
struct OutputRequest {
  bool header = false;
  bool html_report = false;
  bool plots = false;
  bool ardupilot = false;  // The .parm and .params files (report/autopilot_params.h).
  bool px4 = false;
  // Which IMU is which compass: AutopilotParamsOptions::compass_index.
  int compass_index = 0;
  std::string source;  // How the header and the report name the samples: a path, "device SN".
  std::string date;    // When they were made (FormatUtcDate).
};

struct RunOutputs {
  nlohmann::ordered_json calibration;  // The calibration file's document.
  std::string header;                  // The C header for firmware, when asked for.
  std::string html_report;             // When asked for.
  std::string ardupilot_params;        // When asked for.
  std::string px4_params;              // When asked for.
  // Each IMU's plots as (file name, SVG): imu<k>_<plot>.svg, by index, not by the IMU's name,
  // so that a name from the file cannot make a path.
  std::vector<std::pair<std::string, std::string>> plots;
};

// The calibration file always; fails only when an asked-for header cannot be made (a generic
// sensor, no IMU: report/firmware_header.h) or an asked-for autopilot file (an IMU without a
// fit, a calibration the autopilot would reject: report/autopilot_params.h), with the
// calibration made and that output empty.
// Every output describes run.chain, the chain the samples were read with.
Status FormatRunOutputs(const CalibrationRun& run, const OutputRequest& request,
                        RunOutputs* outputs);

// What `ironfit fit` writes for one input: each output that `paths` names, replaced together
// as one OutputSet (common/atomic_file.h): all written to temporaries, then renamed with the
// calibration JSON last; on any failure none is replaced. json "-" goes to stdout. --plots=DIR
// leaves DIR holding this run's plots: an earlier run's imu<k>_<plot>.svg that this run has
// not is removed, other files are left. `date` and `compass_index` as in OutputRequest.
Status WriteRunOutputs(const CalibrationRun& run, const OutputPaths& paths, const std::string& date,
                       int compass_index = 0);

}  // namespace ironfit

#endif  // IRONFIT_PIPELINE_RUN_OUTPUTS_H_
