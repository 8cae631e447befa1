#include "tools/fit_command.h"

#include <gflags/gflags.h>
#include <glog/logging.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>
#include <tuple>

#include "common/atomic_file.h"
#include "io/calibration_json.h"
#include "io/json_format.h"
#include "io/samples_csv.h"
#include "io/truth_json.h"
#include "pipeline/calibration_run.h"
#include "pipeline/imu_samples.h"
#include "report/firmware_header.h"
#include "report/html_report.h"
#include "report/svg_plots.h"
#include "report/text_report.h"
#include "solver/imu_calibration.h"
#include "solver/quality_gates.h"
#include "tools/command_line.h"
#include "tools/sensor_flags.h"

DEFINE_string(model, "full", "soft-iron model: full, diagonal, sphere, or auto");
DEFINE_string(loss, "cauchy", "robust loss for samples far off the ellipsoid: cauchy, huber, none");
DEFINE_string(json, "", "write the calibration file here ('-': stdout, the report goes to stderr)");
DEFINE_string(header, "", "write a C header for firmware here (counts sensors)");
DEFINE_string(report, "", "write a self-contained HTML report with plots here");
DEFINE_double(max_rms_percent, ironfit::QualityGates().max_rms_percent,
              "quality gate: largest fit residual rms, % of the radius (0: off)");
DEFINE_double(min_coverage, ironfit::QualityGates().min_coverage,
              "quality gate: smallest fraction of the 100 direction cells hit (0: off)");
DEFINE_double(max_direction_error_deg, ironfit::QualityGates().max_direction_error_deg,
              "quality gate: largest 1σ direction uncertainty of the fit, degrees (0: off)");
DEFINE_string(field_range_ut, "20,70", "quality gate: the measured field's range in µT (0,0: off)");
DEFINE_double(max_offset_ut, ironfit::QualityGates().max_offset_ut,
              "quality gate: largest |hard-iron offset| in µT (0: off)");
DEFINE_string(plots, "", "write each IMU's SVG plots into this directory (made if missing)");

namespace ironfit {
namespace {

// A line on a terminal's stderr that says what a long run is doing, overwritten in place and
// erased when done; nothing when stderr is a file or a pipe, so logs and tests stay clean.
class ProgressLine {
 public:
  ProgressLine() : enabled_(isatty(STDERR_FILENO)) {}
  ~ProgressLine() { Clear(); }
  void Show(const std::string& what) {
    if (!enabled_) return;
    std::cerr << "\r\033[Kironfit: " << what << "…" << std::flush;
    shown_ = true;
  }
  void Clear() {
    if (!shown_) return;
    std::cerr << "\r\033[K" << std::flush;
    shown_ = false;
  }

 private:
  bool enabled_;
  bool shown_ = false;
};

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

Status GatesFromFlags(QualityGates* gates) {
  gates->max_rms_percent = FLAGS_max_rms_percent;
  gates->min_coverage = FLAGS_min_coverage;
  gates->max_direction_error_deg = FLAGS_max_direction_error_deg;
  gates->max_offset_ut = FLAGS_max_offset_ut;
  std::vector<double> range;
  Status status = ParseNumberList("field_range_ut", FLAGS_field_range_ut, 2, &range);
  if (!status.ok()) return status;
  gates->min_field_ut = range[0];
  gates->max_field_ut = range[1];
  return gates->Check();
}

const char* FitUsage() {
  return "  --sensor=generic|ak8963|lis2mdl   how to read the values (default generic)\n"
         "  --asa=X,Y,Z          AK8963 fuse-ROM sensitivity adjustment (0..255 each)\n"
         "  --ak8963_bits=16|14  AK8963 output bit depth (default 16)\n"
         "  --sensitivity_ut=S   µT per LSB instead of the datasheet's 0.15\n"
         "  --input_scale=U      generic: µT per input unit (100 for gauss)\n"
         "  --columns=X,Y,Z      field columns (default x,y,z, or mx,my,mz, mag_x,...)\n"
         "  --imu_column=NAME    a column naming each row's sensor; each is fitted on its own\n"
         "  --hofl_column=NAME   AK8963 overflow flag column (default: hofl or st2 if present)\n"
         "  --field_ut=F         local field in µT (radius of the reference sphere)\n"
         "  --model=M            full (default), diagonal, sphere, or auto\n"
         "  --loss=L             cauchy (default), huber, or none\n"
         "  --truth=PATH         synthetic truth file: also report errors against it\n"
         "  --json=PATH          write the calibration file ('-': stdout)\n"
         "  --header=PATH        write a C header for firmware (ak8963, lis2mdl)\n"
         "  --report=PATH        write a self-contained HTML report with plots\n"
         "  --plots=DIR          write each IMU's SVG plots (imu0_raw.svg, ...) into DIR\n"
         "  quality gates (exit 4 when one fails; 0 turns a gate off):\n"
         "  --max_rms_percent=3  --min_coverage=0.5  --max_direction_error_deg=0.5\n"
         "  --field_range_ut=20,70  --max_offset_ut=400\n"
         "  several files, or a directory of .csv files: one summary line each; output\n"
         "  paths then name a directory or contain {name} (the input's name)\n";
}

namespace {

// Where one output of one input goes. A value naming an existing directory, or any value with
// several inputs, must say where each goes: "{name}" in the value is replaced by the input's
// file name without extension; a directory gets NAME.extension inside it.
Status OutputPath(const std::string& flag, const std::string& value, const std::string& input,
                  const std::string& extension, bool batch, std::string* path) {
  *path = "";
  if (value.empty()) return Status::Ok();
  const std::filesystem::path input_path(input);
  const std::string name = input == "-" ? "stdin" : input_path.stem().string();
  std::error_code error;
  if (value != "-" && std::filesystem::is_directory(value, error)) {
    *path = (std::filesystem::path(value) / (name + extension)).string();
    return Status::Ok();
  }
  const std::size_t token = value.find("{name}");
  if (token != std::string::npos) {
    *path = value;
    path->replace(token, 6, name);
    return Status::Ok();
  }
  if (batch) {
    return Status::BadInput("--" + flag + "=" + value +
                            ": with several input files, give a directory or a path with "
                            "{name} (e.g. out/{name}" +
                            extension + ")");
  }
  *path = value;
  return Status::Ok();
}

// The input files: the arguments, with a directory standing for the .csv files in it.
Status ExpandInputs(const std::vector<std::string>& arguments, std::vector<std::string>* files) {
  for (const std::string& argument : arguments) {
    std::error_code error;
    if (argument == "-" || !std::filesystem::is_directory(argument, error)) {
      files->push_back(argument);
      continue;
    }
    std::vector<std::string> found;
    for (const auto& entry : std::filesystem::directory_iterator(argument, error)) {
      if (entry.is_regular_file() && entry.path().extension() == ".csv") {
        found.push_back(entry.path().string());
      }
    }
    if (error) return Status::BadInput(argument + ": cannot list: " + error.message());
    if (found.empty()) return Status::BadInput(argument + ": no .csv files in this directory");
    std::sort(found.begin(), found.end());
    files->insert(files->end(), found.begin(), found.end());
  }
  return Status::Ok();
}

struct FitCommandSettings {
  FitSettings fit;
  bool batch = false;
};

struct FileOutcome {
  int exit_status = 0;
  std::string summary;  // One line, for batches.
};

// "IMU 0: fit rms 1.219 µT (2.41 %), min/max 2.386 µT, coverage 79 %, 0 outliers".
std::string ImuSummary(const ImuCalibration& imu) {
  char buffer[320];
  if (imu.fit_ok) {
    std::snprintf(buffer, sizeof(buffer),
                  "IMU %s: fit rms %.3f µT (%.2f %%), min/max %.3f µT, coverage %.0f %%, %zu "
                  "outliers",
                  imu.imu.c_str(), imu.fit_residuals.rms_ut, imu.fit_residuals.rms_percent,
                  imu.minmax_residuals.rms_ut, 100.0 * imu.coverage.fraction, imu.samples.outliers);
  } else {
    std::snprintf(buffer, sizeof(buffer), "IMU %s: not calibrated (exit %d): %s", imu.imu.c_str(),
                  imu.status.exit_status(), imu.status.message().c_str());
  }
  return buffer;
}

// Each IMU's SVG plots as DIR/imu<k>_<plot>.svg: by index, not by the IMU's name, so that a
// name from the file cannot make a path.
Status WritePlots(const std::string& dir, const std::vector<ImuCalibration>& results,
                  const std::vector<ImuSamples>& imus) {
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error)
    return Status::BadInput("--plots=" + dir + ": cannot make the directory: " + error.message());
  for (std::size_t k = 0; k < results.size(); ++k) {
    const ImuPlots plots = MakeImuPlots(results[k], imus[k].field_ut, "IMU " + results[k].imu);
    const std::pair<const char*, const std::string*> files[] = {{"raw", &plots.raw},
                                                                {"minmax", &plots.minmax},
                                                                {"fit", &plots.fit},
                                                                {"residuals", &plots.residuals},
                                                                {"coverage", &plots.coverage}};
    for (const auto& [name, svg] : files) {
      if (svg->empty()) continue;
      const std::string path =
          (std::filesystem::path(dir) / ("imu" + std::to_string(k) + "_" + name + ".svg")).string();
      Status status = WriteFileAtomically(path, *svg);
      if (!status.ok()) return status;
    }
  }
  return Status::Ok();
}

// Reads, calibrates and writes the outputs of one input file.
FileOutcome FitFile(const std::string& file, const FitCommandSettings& settings,
                    ProgressLine* progress, const std::string& what) {
  FileOutcome outcome;
  const auto fail = [&](const Status& status) {
    if (!settings.batch) ReportFailure(status);
    outcome.exit_status = WorseExitStatus(outcome.exit_status, status.exit_status());
    outcome.summary =
        file + ": error (exit " + std::to_string(status.exit_status()) + "): " + status.message();
    return outcome;
  };
  std::string json_path, header_path, report_path;
  Status status = OutputPath("json", FLAGS_json, file, ".json", settings.batch, &json_path);
  if (status.ok()) {
    status = OutputPath("header", FLAGS_header, file, ".h", settings.batch, &header_path);
  }
  if (status.ok()) {
    status = OutputPath("report", FLAGS_report, file, ".html", settings.batch, &report_path);
  }
  std::string plots_dir;
  if (status.ok() && !FLAGS_plots.empty()) {
    // A directory per input in a batch: DIR/NAME, or the {name} path.
    status = OutputPath("plots", FLAGS_plots, file, "", settings.batch, &plots_dir);
  }
  if (!status.ok()) return fail(status);
  // Input files are never written: an output that names an input (by any path) is refused.
  for (const std::string* output : {&json_path, &header_path, &report_path}) {
    if (SameFile(*output, file) || (!FLAGS_truth.empty() && SameFile(*output, FLAGS_truth))) {
      return fail(Status::BadInput(*output + " is an input file; inputs are never written"));
    }
  }

  const SensorChain& chain = settings.fit.chain;
  const auto start = std::chrono::steady_clock::now();
  progress->Show(what + "reading " + file);
  SampleTable table;
  status = ReadSamplesCsvFile(file, settings.fit.csv, &table);
  progress->Clear();
  if (!status.ok()) return fail(status);
  LOG(INFO) << "read " << table.values.size() << " samples from " << table.source << " in "
            << SecondsSince(start) << " s";

  CalibrationRun run;
  CalibrateTable(std::move(table), settings.fit, &run,
                 [&](const ImuSamples& imu, std::size_t index, std::size_t count) {
                   progress->Show(what + "fitting IMU " + imu.name + " (" +
                                  std::to_string(index + 1) + " of " + std::to_string(count) +
                                  ", " + std::to_string(imu.field_ut.size()) + " samples)");
                 });
  progress->Clear();
  outcome.exit_status = WorseExitStatus(outcome.exit_status, run.exit_status);
  LOG(INFO) << "calibrated " << run.results.size() << " IMU(s) in " << SecondsSince(start) << " s";
  const std::string& source = run.source;
  const std::vector<ImuCalibration>& results = run.results;
  const std::vector<ImuSamples>& imus = run.imus;
  const CalibrationInput& input = run.input;

  if (!settings.batch) {
    std::ostream& report_stream = json_path == "-" ? std::cerr : std::cout;
    report_stream << FormatTextReport(source, chain, results) << std::flush;
  }
  if (!json_path.empty()) {
    status = WriteFileAtomically(json_path, FormatJson(CalibrationToJson(chain, results, input)));
    if (!status.ok()) return fail(status);
  }
  const std::string date = FormatUtcDate(std::time(nullptr));
  if (!header_path.empty()) {
    std::string header;
    status = FormatFirmwareHeader(source, chain, results, date, &header);
    if (status.ok()) status = WriteFileAtomically(header_path, header);
    if (!status.ok()) return fail(status);
  }
  if (!report_path.empty()) {
    std::vector<const std::vector<Eigen::Vector3d>*> samples;
    for (const ImuSamples& imu : imus) samples.push_back(&imu.field_ut);
    status =
        WriteFileAtomically(report_path, FormatHtmlReport(source, chain, results, samples, date));
    if (!status.ok()) return fail(status);
  }
  if (!plots_dir.empty()) {
    status = WritePlots(plots_dir, results, imus);
    if (!status.ok()) return fail(status);
  }
  for (const ImuCalibration& imu : results) {
    if (!imu.status.ok() && !settings.batch) {
      std::cerr << "ironfit: IMU " << imu.imu << ": " << imu.status.message() << "\n";
    }
  }
  outcome.summary = file + ": " +
                    (outcome.exit_status == 0                       ? "ok"
                     : outcome.exit_status == kGateFailedExitStatus ? "fails a quality gate"
                                                                    : "failed") +
                    " - ";
  for (std::size_t k = 0; k < results.size(); ++k) {
    outcome.summary += (k > 0 ? "; " : "") + ImuSummary(results[k]);
  }
  return outcome;
}

}  // namespace

int RunFitCommand(const std::vector<std::string>& arguments) {
  if (arguments.empty()) {
    return ReportFailure(Status::BadInput("fit needs a samples file (or - for stdin)"));
  }
  FitCommandSettings settings;
  QualityGates gates;
  Status status = GatesFromFlags(&gates);
  if (status.ok()) status = MakeFitSettings(FitParametersFromFlags(), gates, &settings.fit);
  if (!status.ok()) return ReportFailure(status);
  if (!FLAGS_header.empty()) {
    status = CheckFirmwareHeaderSensor(settings.fit.chain);
    if (!status.ok()) return ReportFailure(status);
  }
  std::vector<std::string> files;
  status = ExpandInputs(arguments, &files);
  if (!status.ok()) return ReportFailure(status);
  settings.batch = files.size() > 1 || arguments.size() > 1 ||
                   (arguments[0] != "-" && std::filesystem::is_directory(arguments[0]));
  if (settings.batch && FLAGS_json == "-") {
    return ReportFailure(
        Status::BadInput("--json=- writes one file to stdout; with several "
                         "input files give a directory or a path with {name}"));
  }
  // Output paths that cannot serve every file are a usage error before any file is read.
  for (const auto& [flag, value, extension] :
       {std::tuple<const char*, std::string, const char*>{"json", FLAGS_json, ".json"},
        {"header", FLAGS_header, ".h"},
        {"report", FLAGS_report, ".html"},
        {"plots", FLAGS_plots, ""}}) {
    std::string path;
    status = OutputPath(flag, value, files[0], extension, settings.batch, &path);
    if (!status.ok()) return ReportFailure(status);
  }
  if (!settings.batch) {
    ProgressLine progress;
    return FitFile(files[0], settings, &progress, "").exit_status;
  }
  // A batch: one line per file on stdout, and every file tried whatever the others did.
  ProgressLine progress;
  int exit_status = 0;
  std::size_t failed = 0;
  for (std::size_t i = 0; i < files.size(); ++i) {
    const std::string what =
        "file " + std::to_string(i + 1) + " of " + std::to_string(files.size()) + ": ";
    const FileOutcome outcome = FitFile(files[i], settings, &progress, what);
    exit_status = WorseExitStatus(exit_status, outcome.exit_status);
    failed += outcome.exit_status != 0;
    std::cout << outcome.summary << "\n" << std::flush;
  }
  std::cout << files.size() << " files, " << failed << " failed\n";
  return exit_status;
}

}  // namespace ironfit
