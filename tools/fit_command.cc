#include "tools/fit_command.h"

#include <gflags/gflags.h>
#include <glog/logging.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <optional>
#include <sstream>

#include "io/atomic_file.h"
#include "io/calibration_json.h"
#include "io/imu_samples.h"
#include "io/json_format.h"
#include "io/samples_csv.h"
#include "io/text_report.h"
#include "io/truth_json.h"
#include "solver/imu_calibration.h"
#include "tools/command_line.h"
#include "tools/sensor_flags.h"

DEFINE_string(columns, "", "the three field columns of the CSV header (default x,y,z or mx,my,mz)");
DEFINE_string(imu_column, "", "a column naming the sensor of each row; each is fitted on its own");
DEFINE_string(hofl_column, "",
              "AK8963 overflow column: 0/1, or the ST2 status byte if named st2 (default: a "
              "column named hofl or st2)");
DEFINE_string(model, "full", "soft-iron model: full, diagonal, sphere, or auto");
DEFINE_string(loss, "cauchy", "robust loss for samples far off the ellipsoid: cauchy, huber, none");
DEFINE_string(json, "", "write the calibration file here ('-': stdout, the report goes to stderr)");

namespace ironfit {
namespace {

SamplesCsvOptions CsvOptionsFor(const SensorChain& chain) {
  SamplesCsvOptions options;
  options.columns = SplitList(FLAGS_columns);
  options.imu_column = FLAGS_imu_column;
  options.overflow_column = FLAGS_hofl_column;
  return CsvOptionsForSensor(chain, options);
}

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

// The seed's firmware formula exists for the two counts sensors it names.
std::optional<FirmwareOptions> FirmwareOptionsFor(const SensorChain& chain) {
  if (!chain.reads_counts()) return std::nullopt;
  FirmwareOptions options;
  options.variant = chain.model() == SensorModel::kLis2mdl ? FirmwareVariant::kLis2mdl
                                                           : FirmwareVariant::kMpu9250;
  options.asa = chain.asa();
  options.sensitivity = static_cast<float>(chain.sensitivity_ut_per_lsb());
  options.ut_per_count = chain.adjustment() * chain.sensitivity_ut_per_lsb();
  return options;
}

}  // namespace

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
         "  --json=PATH          write the calibration file ('-': stdout)\n";
}

// The calibration options the flags ask for; checked before any file is read, so that a typo
// does not wait for a million rows.
Status CalibrateOptionsFromFlags(CalibrateOptions* options) {
  if (!(FLAGS_field_ut >= 0.0) || !std::isfinite(FLAGS_field_ut)) {
    return Status::BadInput("--field_ut must be a positive field in µT");
  }
  options->fit.field_ut = FLAGS_field_ut;
  if (FLAGS_model == "auto") {
    options->auto_model = true;
  } else if (!ParseEllipsoidModel(FLAGS_model, &options->fit.model)) {
    return Status::BadInput("--model: '" + FLAGS_model + "' is not full, diagonal, sphere or auto");
  }
  if (!ParseRobustLoss(FLAGS_loss, &options->fit.loss)) {
    return Status::BadInput("--loss: '" + FLAGS_loss + "' is not cauchy, huber or none");
  }
  if (!FLAGS_truth.empty()) {
    Calibration truth;
    Status status = ReadTruthFile(FLAGS_truth, &truth);
    if (!status.ok()) return status;
    options->truth = truth;
  }
  return Status::Ok();
}

int RunFitCommand(const std::vector<std::string>& files) {
  if (files.size() != 1) {
    return ReportFailure(Status::BadInput(files.empty()
                                              ? "fit needs a samples file (or - for stdin)"
                                              : "fit takes one samples file"));
  }
  SensorChain chain;
  Status status = SensorFromFlags(&chain);
  if (!status.ok()) return ReportFailure(status);
  CalibrateOptions calibrate_options;
  status = CalibrateOptionsFromFlags(&calibrate_options);
  if (!status.ok()) return ReportFailure(status);
  calibrate_options.firmware = FirmwareOptionsFor(chain);

  const auto start = std::chrono::steady_clock::now();
  ProgressLine progress;
  progress.Show("reading " + files[0]);
  SampleTable table;
  status = ReadSamplesCsvFile(files[0], CsvOptionsFor(chain), &table);
  progress.Clear();
  if (!status.ok()) return ReportFailure(status);
  LOG(INFO) << "read " << table.values.size() << " samples from " << table.source << " in "
            << SecondsSince(start) << " s";

  std::vector<ImuCalibration> results;
  int exit_status = 0;
  const std::string source = table.source;
  const CalibrationInput input = {table.source, table.columns, FLAGS_imu_column,
                                  table.overflow_column};
  const std::vector<ImuSamples> imus = SplitByImu(std::move(table), chain);
  VLOG(1) << "split into " << imus.size() << " IMU(s) at " << SecondsSince(start) << " s";
  for (const ImuSamples& imu : imus) {
    progress.Show("fitting IMU " + imu.name + " (" + std::to_string(results.size() + 1) + " of " +
                  std::to_string(imus.size()) + ", " + std::to_string(imu.field_ut.size()) +
                  " samples)");
    SampleCounts counts;
    counts.read = imu.read;
    counts.saturated = imu.saturated;
    results.push_back(CalibrateImu(imu.name, imu.field_ut, counts, calibrate_options));
    exit_status = std::max(exit_status, results.back().status.exit_status());
    VLOG(1) << "IMU " << imu.name << " calibrated at " << SecondsSince(start) << " s";
  }
  progress.Clear();
  LOG(INFO) << "calibrated " << results.size() << " IMU(s) in " << SecondsSince(start) << " s";

  const bool json_to_stdout = FLAGS_json == "-";
  std::ostream& report_stream = json_to_stdout ? std::cerr : std::cout;
  report_stream << FormatTextReport(source, chain, results) << std::flush;

  if (!FLAGS_json.empty()) {
    status = WriteFileAtomically(FLAGS_json, FormatJson(CalibrationToJson(chain, results, input)));
    if (!status.ok()) return ReportFailure(status);
  }
  for (const ImuCalibration& imu : results) {
    if (!imu.status.ok()) {
      std::cerr << "ironfit: IMU " << imu.imu << ": " << imu.status.message() << "\n";
    }
  }
  return exit_status;
}

}  // namespace ironfit
