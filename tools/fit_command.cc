// `ironfit fit`: read samples, calibrate each IMU, print the report, write the outputs.
#include <gflags/gflags.h>
#include <unistd.h>

#include <cstdio>
#include <ctime>
#include <iostream>

#include "common/outcome.h"
#include "pipeline/calibration_run.h"
#include "pipeline/output_paths.h"
#include "pipeline/run_outputs.h"
#include "report/autopilot_params.h"
#include "report/firmware_header.h"
#include "report/text_report.h"
#include "tools/command_line.h"
#include "tools/commands.h"
#include "tools/fit_flags.h"
#include "tools/sensor_flags.h"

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

struct FitCommandSettings {
  FitSettings fit;
  OutputTemplates outputs;
  bool batch = false;
};

struct FileResult {
  Outcome outcome = Outcome::kCalibrated;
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
                  ExitStatus(OutcomeOf(imu.status)), imu.status.message().c_str());
  }
  return buffer;
}

const char* OutcomeWords(Outcome outcome) {
  return outcome == Outcome::kCalibrated   ? "ok"
         : outcome == Outcome::kGateFailed ? "fails a quality gate"
                                           : "failed";
}

// Calibrates one input file, prints its report (one file) and writes its outputs.
FileResult FitFile(const std::string& file, const FitCommandSettings& settings,
                   ProgressLine* progress, const std::string& what) {
  FileResult result;
  const auto fail = [&](const Status& status) {
    if (!settings.batch) ReportFailure(status);
    result.outcome = Worse(result.outcome, OutcomeOf(status));
    result.summary = file + ": error (exit " + std::to_string(ExitStatus(OutcomeOf(status))) +
                     "): " + status.message();
    return result;
  };
  OutputPaths paths;
  Status status = ResolveOutputPaths(settings.outputs, file, FLAGS_truth, settings.batch, &paths);
  if (!status.ok()) return fail(status);
  CalibrationRun run;
  status = ReadAndCalibrateFile(
      file, settings.fit,
      [&](const std::string& doing) {
        doing.empty() ? progress->Clear() : progress->Show(what + doing);
      },
      &run);
  if (!status.ok()) return fail(status);
  result.outcome = run.outcome;
  if (!settings.batch) {
    std::ostream& report_stream = paths.json == "-" ? std::cerr : std::cout;
    report_stream << FormatTextReport(run.source, run.chain, run.results, run.input) << std::flush;
  }
  status = WriteRunOutputs(run, paths, FormatUtcDate(std::time(nullptr)), FLAGS_compass_index);
  if (!status.ok()) return fail(status);
  for (const ImuCalibration& imu : run.results) {
    if (!imu.status.ok() && !settings.batch) {
      std::cerr << "ironfit: IMU " << imu.imu << ": " << imu.status.message() << "\n";
    }
  }
  result.summary = file + ": " + OutcomeWords(result.outcome) + " - ";
  for (std::size_t k = 0; k < run.results.size(); ++k) {
    result.summary += (k > 0 ? "; " : "") + ImuSummary(run.results[k]);
  }
  return result;
}

// The checks of the flags, before any sample is read: a typo does not wait for a long fit.
Status SettingsFromFlags(FitCommandSettings* settings) {
  return FitSettingsFromFlags(&settings->fit, &settings->outputs);
}

}  // namespace

int RunFitCommand(const std::vector<std::string>& arguments) {
  if (arguments.empty()) {
    return ReportFailure(Status::BadInput("fit needs a samples file (or - for stdin)"));
  }
  FitCommandSettings settings;
  std::vector<std::string> files;
  Status status = SettingsFromFlags(&settings);
  if (status.ok()) status = ExpandInputs(arguments, &files);
  if (status.ok()) {
    settings.batch = IsBatch(arguments, files);
    status = CheckOutputTemplates(settings.outputs, files[0], settings.batch);
  }
  if (!status.ok()) return ReportFailure(status);
  ProgressLine progress;
  if (!settings.batch) return ExitStatus(FitFile(files[0], settings, &progress, "").outcome);
  // A batch: one line per file on stdout, and every file tried whatever the others did.
  Outcome outcome = Outcome::kCalibrated;
  std::size_t failed = 0;
  for (std::size_t i = 0; i < files.size(); ++i) {
    const std::string what =
        "file " + std::to_string(i + 1) + " of " + std::to_string(files.size()) + ": ";
    const FileResult result = FitFile(files[i], settings, &progress, what);
    outcome = Worse(outcome, result.outcome);
    failed += result.outcome != Outcome::kCalibrated;
    std::cout << result.summary << "\n" << std::flush;
  }
  std::cout << files.size() << " files, " << failed << " failed\n";
  return ExitStatus(outcome);
}

}  // namespace ironfit
