// Fuzzes the whole `ironfit fit` pipeline in-process on small inputs, as tools/fit_command.cc
// runs it: CSV bytes -> SampleTable -> SplitByImu -> CalibrateImu for each IMU -> the text
// report, the calibration JSON, the HTML report with its SVG plots and, for a counts sensor,
// the firmware header. The first byte chooses the sensor (generic; AK8963 16-bit; AK8963
// 14-bit with ASA 176,178,165; LIS2MDL), whether a column "imu" names each row's IMU, and
// the fit (default: full model, cauchy loss; or --model=auto, --loss=none, --field_ut=48).
// Run with -max_len=4096 or so: a fit of a few hundred samples takes milliseconds.
//
// Beyond "no crash, no leak, no undefined behaviour, no exception" it checks that
//  - both SplitByImu overloads (the copying one and the one converting in place) agree;
//  - every IMU's outcome is a Status (kBadInput or kUndetermined with a message when not ok),
//    ok exactly when the fit succeeded, with sample counts that add up, and every number a
//    user reads finite: min/max, the fit (soft iron symmetric positive definite, radius > 0),
//    their residual statistics and standard errors, coverage within [0, 1];
//  - every message is UTF-8; the text report holds no control bytes (it goes to a terminal)
//    and is valid UTF-8;
//  - the JSON text holds every string of the document byte for byte (nothing replaced or
//    escaped), and `ironfit apply` can read it (ParseCalibrationFile), getting back each IMU
//    name and column name as read and each fit exactly; reading the samples again with those
//    names, as apply does, finds the same columns and IMUs;
//  - the HTML report, with every SVG plot inline, is valid UTF-8 without control bytes (XML
//    allows neither), and the firmware header is printable ASCII (it is C source).
#include <glog/logging.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "fuzz/fuzz_checks.h"
#include "io/calibration_file.h"
#include "io/calibration_json.h"
#include "io/json_format.h"
#include "io/samples_csv.h"
#include "pipeline/imu_samples.h"
#include "report/firmware_header.h"
#include "report/html_report.h"
#include "report/text_report.h"
#include "solver/imu_calibration.h"

namespace ironfit {
namespace {

struct Settings {
  SensorChain chain;
  SamplesCsvOptions csv;
  CalibrateOptions calibrate;
};

Settings SettingsFromByte(uint8_t byte) {
  Settings settings;
  const SensorOptions sensor = fuzz::SensorFromBits(byte & 3);
  FUZZ_CHECK(SensorChain::Create(sensor, &settings.chain).ok());
  SamplesCsvOptions csv;
  if (byte & 4) csv.imu_column = "imu";
  settings.csv = CsvOptionsForSensor(settings.chain, csv);
  switch ((byte >> 3) & 3) {
    case 0:
    case 1:
      break;  // The defaults, twice as often as the others.
    case 2:
      settings.calibrate.auto_model = true;
      break;
    case 3:
      settings.calibrate.fit.loss = RobustLoss::kNone;
      break;
  }
  if (byte & 32) settings.calibrate.fit.field_ut = 48.0;
  settings.calibrate.firmware = FirmwareOptionsForSensor(settings.chain);
  return settings;
}

void CheckStats(const ResidualStats& s) {
  FUZZ_CHECK(std::isfinite(s.rms_ut) && s.rms_ut >= 0.0);
  FUZZ_CHECK(std::isfinite(s.mean_ut));
  FUZZ_CHECK(std::isfinite(s.stddev_ut) && s.stddev_ut >= 0.0);
  FUZZ_CHECK(std::isfinite(s.max_abs_ut) && s.max_abs_ut >= 0.0);
  FUZZ_CHECK(std::isfinite(s.p95_abs_ut) && s.p95_abs_ut >= 0.0);
  FUZZ_CHECK(s.p95_abs_ut <= s.max_abs_ut);
  FUZZ_CHECK(std::isfinite(s.rms_percent));
}

void CheckCoverage(const Coverage100& c) {
  FUZZ_CHECK(c.fraction >= 0.0 && c.fraction <= 1.0);
  for (int count : c.counts) FUZZ_CHECK(count >= 0);
}

void CheckSymmetricPositiveDefinite(const Eigen::Matrix3d& m) {
  FUZZ_CHECK(m.allFinite());
  const double size = m.cwiseAbs().maxCoeff();
  FUZZ_CHECK((m - m.transpose()).cwiseAbs().maxCoeff() <= 1e-9 * size);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(m, Eigen::EigenvaluesOnly);
  FUZZ_CHECK(eigen.eigenvalues().minCoeff() > 0.0);
}

void CheckImu(const ImuCalibration& r, const ImuSamples& samples) {
  fuzz::CheckStatus(r.status);
  FUZZ_CHECK(r.imu == samples.name);
  FUZZ_CHECK(r.status.ok() == r.fit_ok);
  FUZZ_CHECK(!r.fit_ok || r.minmax_ok);
  FUZZ_CHECK(r.samples.read == samples.read);
  FUZZ_CHECK(r.samples.saturated == samples.saturated);
  FUZZ_CHECK(samples.field_ut.size() + samples.saturated == samples.read);
  if (r.minmax_ok) {
    FUZZ_CHECK(r.minmax.offset_ut.allFinite() && r.minmax.scale_ut.allFinite());
    FUZZ_CHECK((r.minmax.scale_ut.array() > 0.0).all());
    FUZZ_CHECK(std::isfinite(r.minmax.average_ut) && r.minmax.average_ut > 0.0);
    CheckStats(r.raw_residuals);
    CheckStats(r.minmax_residuals);
    CheckCoverage(r.minmax_coverage);
    CheckCoverage(r.coverage);
  }
  if (r.firmware) {
    CheckStats(r.firmware->residuals);
    CheckStats(r.firmware->corrected_residuals);
    FUZZ_CHECK(std::isfinite(r.firmware->vs_fit.max_deg));
    FUZZ_CHECK(std::isfinite(r.firmware->corrected_vs_fit.max_deg));
  }
  if (!r.fit_ok) return;
  const EllipsoidFit& fit = r.fit;
  FUZZ_CHECK(r.samples.used + r.samples.outliers == samples.field_ut.size());
  FUZZ_CHECK(fit.calibration.offset_ut.allFinite());
  CheckSymmetricPositiveDefinite(fit.calibration.soft_iron);
  FUZZ_CHECK(std::isfinite(fit.calibration.radius_ut) && fit.calibration.radius_ut > 0.0);
  FUZZ_CHECK(fit.offset_stddev_ut.allFinite() && fit.soft_iron_stddev.allFinite());
  FUZZ_CHECK(std::isfinite(fit.radius_stddev_ut) && std::isfinite(fit.sigma_ut));
  FUZZ_CHECK(std::isfinite(fit.direction_uncertainty.max_deg));
  FUZZ_CHECK(std::isfinite(r.minmax_vs_fit.max_deg) && std::isfinite(r.minmax_vs_fit.rms_deg));
  CheckStats(r.fit_residuals);
}

void CheckSplitsAgree(const std::vector<ImuSamples>& a, const std::vector<ImuSamples>& b) {
  FUZZ_CHECK(a.size() == b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    FUZZ_CHECK(a[k].name == b[k].name);
    FUZZ_CHECK(a[k].read == b[k].read && a[k].saturated == b[k].saturated);
    FUZZ_CHECK(a[k].field_ut.size() == b[k].field_ut.size());
    for (std::size_t i = 0; i < a[k].field_ut.size(); ++i) {
      FUZZ_CHECK(a[k].field_ut[i] == b[k].field_ut[i]);
      FUZZ_CHECK(a[k].RowOf(i) == b[k].RowOf(i));
    }
  }
}

// What `ironfit apply` reads back from the file `fit --json` wrote: every name as it was read,
// byte for byte, and each fit exactly.
CalibrationFile CheckJson(const SensorChain& chain, const std::vector<ImuCalibration>& results,
                          const CalibrationInput& input) {
  const nlohmann::ordered_json document = CalibrationToJson(chain, results, input);
  const std::string text = FormatJson(document);
  FUZZ_CHECK(!text.empty() && text.back() == '\n');
  fuzz::CheckJsonHoldsTheDocument(document, text);

  CalibrationFile file;
  const Status status = ParseCalibrationFile(text, "fuzz.json", &file);
  if (!status.ok()) {
    std::fprintf(stderr, "apply refuses fit's JSON: %s\n", status.message().c_str());
  }
  FUZZ_CHECK(status.ok());
  FUZZ_CHECK(file.input.columns == input.columns);
  FUZZ_CHECK(file.input.imu_column == input.imu_column);
  FUZZ_CHECK(file.input.overflow_column == input.overflow_column);
  FUZZ_CHECK(file.imus.size() == results.size());
  for (std::size_t k = 0; k < results.size(); ++k) {
    const ImuCalibration& r = results[k];
    const CalibrationFileImu& entry = file.imus[k];
    FUZZ_CHECK(entry.imu == r.imu);
    FUZZ_CHECK(entry.error.empty() == r.status.ok());
    if (!r.fit_ok) continue;
    // dump() writes doubles to round-trip exactly.
    FUZZ_CHECK(entry.fit.offset_ut == r.fit.calibration.offset_ut);
    FUZZ_CHECK(entry.fit.soft_iron == r.fit.calibration.soft_iron);
    FUZZ_CHECK(entry.fit.radius_ut == r.fit.calibration.radius_ut);
  }
  return file;
}

// `apply` of that file to the very samples it came from reads them with the file's column
// names, as tools/apply_command.cc does: the same columns, and every IMU found.
void CheckApplyReadsTheSameFile(const std::string& csv, SamplesCsvOptions csv_options,
                                const CalibrationFile& file, const SampleTable& table) {
  csv_options.columns.assign(file.input.columns.begin(), file.input.columns.end());
  csv_options.imu_column = file.input.imu_column;
  csv_options.overflow_column = file.input.overflow_column;
  std::istringstream stream(csv);
  SampleTable again;
  const Status status = ReadSamplesCsv(stream, "fuzz.csv", csv_options, &again);
  FUZZ_CHECK(status.ok());
  FUZZ_CHECK(again.columns == table.columns);
  FUZZ_CHECK(again.values.size() == table.values.size());
  FUZZ_CHECK(again.imu_names == table.imu_names);
  for (const std::string& imu : again.imu_names) FUZZ_CHECK(file.Find(imu) != nullptr);
}

void CheckMarkup(const std::string& markup) { fuzz::CheckTerminalText(markup); }

}  // namespace
}  // namespace ironfit

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // Ceres and the stage timers log through glog; Ceres reports as errors what ironfit turns
  // into a Status (a near rank-deficient covariance), so only fatal messages are shown.
  FLAGS_minloglevel = google::GLOG_FATAL;
  FLAGS_logtostderr = true;
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  using namespace ironfit;
  if (size < 1) return 0;
  const Settings settings = SettingsFromByte(data[0]);
  const std::string csv(reinterpret_cast<const char*>(data + 1), size - 1);
  std::istringstream stream(csv);
  const std::string source = "fuzz.csv";
  SampleTable table;
  const Status read = ReadSamplesCsv(stream, source, settings.csv, &table);
  fuzz::CheckStatus(read);
  if (!read.ok()) return 0;

  CalibrationInput input;
  input.source = table.source;
  input.columns = table.columns;
  input.imu_column = settings.csv.imu_column;
  input.overflow_column = table.overflow_column;
  const SampleTable read_table = table;  // SplitByImu takes the table.
  const std::vector<ImuSamples> copied =
      SplitByImu(static_cast<const SampleTable&>(table), settings.chain);
  const std::vector<ImuSamples> imus = SplitByImu(std::move(table), settings.chain);
  CheckSplitsAgree(copied, imus);

  std::vector<ImuCalibration> results;
  for (const ImuSamples& imu : imus) {
    SampleCounts counts;
    counts.read = imu.read;
    counts.saturated = imu.saturated;
    results.push_back(CalibrateImu(imu.name, imu.field_ut, counts, settings.calibrate));
    CheckImu(results.back(), imu);
  }

  const std::string report = FormatTextReport(source, settings.chain, results);
  FUZZ_CHECK(!report.empty());
  fuzz::CheckTerminalText(report);

  const CalibrationFile file = CheckJson(settings.chain, results, input);
  CheckApplyReadsTheSameFile(csv, settings.csv, file, read_table);

  std::vector<const std::vector<Eigen::Vector3d>*> samples;
  for (const ImuSamples& imu : imus) samples.push_back(&imu.field_ut);
  // The page inlines every plot of MakeImuPlots (what --plots writes), so one check covers
  // both; making the plots twice would cost a fifth of the run.
  CheckMarkup(FormatHtmlReport(source, settings.chain, results, samples, "2025-01-01 00:00 UTC"));

  // Every sensor has a header (a generic one takes µT), and it is C source: printable ASCII.
  std::string header;
  const Status status =
      FormatFirmwareHeader(source, settings.chain, results, "2025-01-01 00:00:00 UTC", &header);
  FUZZ_CHECK(status.ok());
  for (const char c : header) {
    FUZZ_CHECK(c == '\n' || (c >= 0x20 && c < 0x7F));
  }
  return 0;
}
