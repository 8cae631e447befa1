#include "pipeline/run_outputs.h"

#include <filesystem>
#include <regex>
#include <set>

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

// Whether `name` is one of the plots a run writes (AddPlots): imu<k>_<plot>.svg.
bool IsPlotName(const std::string& name) {
  static const std::regex plot(R"(imu[0-9]+_(raw|minmax|fit|residuals|coverage)\.svg)");
  return std::regex_match(name, plot);
}

// The plots staged into `dir`, and the plots of an earlier run there that this one has not
// (an IMU fewer) removed at the commit: DIR then holds this run's plots, and the user's other
// files as they were.
Status StagePlots(const std::string& dir, const RunOutputs& outputs, OutputSet* set) {
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error) {
    return Status::BadInput("--plots=" + dir + ": cannot make the directory: " + error.message());
  }
  std::set<std::string> names;
  for (const auto& [name, svg] : outputs.plots) {
    names.insert(name);
    const Status status = set->Stage((std::filesystem::path(dir) / name).string(), svg);
    if (!status.ok()) return status;
  }
  for (const auto& entry : std::filesystem::directory_iterator(dir, error)) {
    const std::string name = entry.path().filename().string();
    if (IsPlotName(name) && names.count(name) == 0) set->RemoveAtCommit(entry.path().string());
  }
  if (error) return Status::BadInput("--plots=" + dir + ": cannot list: " + error.message());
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
  // Every output staged before any is renamed, and the calibration JSON last, as the set's
  // commit marker: a new JSON means the whole set is new (common/atomic_file.h says what a
  // crash in the renames can leave).
  OutputSet set;
  if (status.ok() && request.plots) status = StagePlots(paths.plots_dir, outputs, &set);
  const std::pair<const std::string*, std::string> files[] = {
      {&paths.report, std::move(outputs.html_report)},
      {&paths.header, std::move(outputs.header)},
      {&paths.ardupilot, std::move(outputs.ardupilot_params)},
      {&paths.px4, std::move(outputs.px4_params)},
      {&paths.json, FormatJson(outputs.calibration)}};
  for (const auto& [path, text] : files) {
    if (status.ok() && !path->empty()) status = set.Stage(*path, text);
  }
  return status.ok() ? set.Commit() : status;  // On failure the set removes its temporaries.
}

}  // namespace ironfit
