#include "pipeline/run_outputs.h"

#include <filesystem>

#include "common/atomic_file.h"
#include "io/calibration_json.h"
#include "io/json_format.h"
#include "report/autopilot_params.h"
#include "report/firmware_header.h"
#include "report/html_report.h"
#include "report/svg_plots.h"

namespace ironfit {
namespace {

void AddPlots(const CalibrationRun& run, RunOutputs* outputs) {
  for (std::size_t k = 0; k < run.results.size(); ++k) {
    const ImuCalibration& result = run.results[k];
    const ImuPlots plots = MakeImuPlots(result, run.imus[k].field_ut, "IMU " + result.imu);
    const std::pair<const char*, const std::string*> files[] = {{"raw", &plots.raw},
                                                                {"minmax", &plots.minmax},
                                                                {"fit", &plots.fit},
                                                                {"residuals", &plots.residuals},
                                                                {"coverage", &plots.coverage}};
    for (const auto& [name, svg] : files) {
      if (svg->empty()) continue;
      outputs->plots.emplace_back("imu" + std::to_string(k) + "_" + name + ".svg", *svg);
    }
  }
}

Status WritePlots(const std::string& dir, const RunOutputs& outputs) {
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error) {
    return Status::BadInput("--plots=" + dir + ": cannot make the directory: " + error.message());
  }
  for (const auto& [name, svg] : outputs.plots) {
    const Status status = WriteFileAtomically((std::filesystem::path(dir) / name).string(), svg);
    if (!status.ok()) return status;
  }
  return Status::Ok();
}

// The .parm and .params files asked for; on failure none of them.
Status FormatAutopilotOutputs(const CalibrationRun& run, const OutputRequest& request,
                              RunOutputs* outputs) {
  AutopilotParamsOptions options;
  options.compass_index = request.compass_index;
  options.source = request.source;
  options.date = request.date;
  options.device_ids = run.device_ids;
  Status status;
  if (request.ardupilot) {
    status = FormatArdupilotParams(run.results, options, &outputs->ardupilot_params);
  }
  if (status.ok() && request.px4) {
    status = FormatPx4Params(run.results, options, &outputs->px4_params);
  }
  if (!status.ok()) {
    outputs->ardupilot_params.clear();
    outputs->px4_params.clear();
  }
  return status;
}

}  // namespace

Status FormatRunOutputs(const CalibrationRun& run, const OutputRequest& request,
                        RunOutputs* outputs) {
  *outputs = RunOutputs();
  const SensorChain& chain = run.chain;
  outputs->calibration = CalibrationToJson(chain, run.results, run.input);
  if (request.header) {
    const Status status =
        FormatFirmwareHeader(request.source, chain, run.results, request.date, &outputs->header);
    if (!status.ok()) {
      outputs->header.clear();
      return status;
    }
  }
  if (request.html_report) {
    std::vector<const std::vector<Eigen::Vector3d>*> samples;
    for (const ImuSamples& imu : run.imus) samples.push_back(&imu.field_ut);
    outputs->html_report =
        FormatHtmlReport(request.source, chain, run.results, samples, request.date, run.input);
  }
  if (request.plots) AddPlots(run, outputs);
  return FormatAutopilotOutputs(run, request, outputs);
}

Status WriteRunOutputs(const CalibrationRun& run, const OutputPaths& paths, const std::string& date,
                       int compass_index) {
  OutputRequest request;
  request.header = !paths.header.empty();
  request.html_report = !paths.report.empty();
  request.plots = !paths.plots_dir.empty();
  request.ardupilot = !paths.ardupilot.empty();
  request.px4 = !paths.px4.empty();
  request.compass_index = compass_index;
  request.source = run.source;
  request.date = date;
  RunOutputs outputs;
  Status status = FormatRunOutputs(run, request, &outputs);
  const std::pair<const std::string*, std::string> files[] = {
      {&paths.json, FormatJson(outputs.calibration)},
      {&paths.header, std::move(outputs.header)},
      {&paths.report, std::move(outputs.html_report)},
      {&paths.ardupilot, std::move(outputs.ardupilot_params)},
      {&paths.px4, std::move(outputs.px4_params)}};
  for (const auto& [path, text] : files) {
    if (status.ok() && !path->empty()) status = WriteFileAtomically(*path, text);
  }
  if (status.ok() && request.plots) status = WritePlots(paths.plots_dir, outputs);
  return status;
}

}  // namespace ironfit
