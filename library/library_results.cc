// The public interface's results (include/ironfit/ironfit.h): each IMU's calibration in the
// public types, and the run's report, calibration file and outputs as `ironfit fit` makes them.
#include <ctime>

#include "io/json_format.h"
#include "library/library_internal.h"
#include "pipeline/run_outputs.h"
#include "report/firmware_header.h"
#include "report/text_report.h"
#include "solver/residual_stats.h"

namespace ironfit {
namespace api {
namespace {

MinMax PublicMinMax(const ImuCalibration& calibration) {
  MinMax minmax;
  minmax.ok = calibration.minmax_ok;
  if (!minmax.ok) return minmax;
  minmax.offset_ut = PublicVector(calibration.minmax.offset_ut);
  minmax.scale_ut = PublicVector(calibration.minmax.scale_ut);
  minmax.average_ut = calibration.minmax.average_ut;
  minmax.min_ut = PublicVector(calibration.minmax.min_ut);
  minmax.max_ut = PublicVector(calibration.minmax.max_ut);
  minmax.rms_ut = calibration.minmax_residuals.rms_ut;
  return minmax;
}

void SetFit(const ImuCalibration& calibration, const ImuSamples& samples, ImuResult* result) {
  const EllipsoidFit& fit = calibration.fit;
  result->model = EllipsoidModelName(fit.model);
  result->offset_ut = PublicVector(fit.calibration.offset_ut);
  result->soft_iron = PublicMatrix(fit.calibration.soft_iron);
  result->radius_ut = fit.calibration.radius_ut;
  result->offset_stddev_ut = PublicVector(fit.offset_stddev_ut);
  result->soft_iron_stddev = PublicMatrix(fit.soft_iron_stddev);
  result->radius_stddev_ut = fit.radius_stddev_ut;
  result->rms_ut = calibration.fit_residuals.rms_ut;
  result->rms_percent = calibration.fit_residuals.rms_percent;
  result->residuals_ut = SphereResiduals(samples.field_ut, fit.calibration);
  result->outlier.assign(samples.field_ut.size(), false);
  for (std::size_t i = 0; i < fit.outlier.size() && i < result->outlier.size(); ++i) {
    result->outlier[i] = fit.outlier[i] != 0;
  }
  result->correction = PublicMatrix(FullCorrection(calibration));
  if (calibration.alignment) {
    result->aligned = true;
    result->rotation = PublicMatrix(calibration.alignment->rotation);
    result->dip_deg = calibration.alignment->dip_deg;
  }
}

}  // namespace

ImuResult PublicImuResult(const ImuCalibration& calibration, const ImuSamples& samples) {
  ImuResult result;
  result.imu = calibration.imu;
  result.status = PublicStatus(calibration.status);
  result.samples_read = calibration.samples.read;
  result.samples_saturated = calibration.samples.saturated;
  result.samples_used = calibration.samples.used;
  result.outliers = calibration.samples.outliers;
  result.minmax = PublicMinMax(calibration);
  // The calibration file's "coverage": of the fit's directions, or of the offset-removed
  // samples when only min/max could be made (solver/imu_calibration.cc).
  if (calibration.minmax_ok) result.coverage = calibration.coverage.fraction;
  result.fit_ok = calibration.fit_ok;
  if (result.fit_ok) SetFit(calibration, samples, &result);
  if (calibration.verdict) {
    result.verdict = calibration.verdict->pass ? "pass" : "fail";
    for (const GateResult& gate : calibration.verdict->gates) {
      result.gates.push_back({gate.gate, gate.value, gate.limit, gate.passed});
    }
  }
  result.warnings = calibration.warnings;
  return result;
}

Result::Result() : impl_(std::make_unique<Impl>()) {}
Result::~Result() = default;
Result::Result(const Result& other) : impl_(std::make_unique<Impl>(*other.impl_)) {}
Result& Result::operator=(const Result& other) {
  if (this != &other) *impl_ = *other.impl_;
  return *this;
}
Result::Result(Result&& other) noexcept : impl_(std::make_unique<Impl>()) {
  impl_.swap(other.impl_);
}
Result& Result::operator=(Result&& other) noexcept {
  impl_.swap(other.impl_);
  return *this;
}

const std::vector<ImuResult>& Result::imus() const { return impl_->imus; }
std::string Result::verdict() const { return RunVerdict(impl_->run); }
const api::Status& Result::outcome() const { return impl_->outcome; }

// "" when the text cannot be made (memory): the interface lets no exception through.
std::string Result::ToText() const {
  std::string text;
  (void)Guarded([&]() -> api::Status {
    const CalibrationRun& run = impl_->run;
    text = FormatTextReport(run.source, run.chain, run.results, run.input);
    return {};
  });
  return text;
}

std::string Result::ToJson() const {
  std::string text;
  (void)Guarded([&]() -> api::Status {
    RunOutputs outputs;
    // Only an asked-for header or autopilot file can fail; the calibration file is always made.
    (void)FormatRunOutputs(impl_->run, OutputRequest{}, &outputs);
    text = FormatJson(outputs.calibration);
    return {};
  });
  return text;
}

api::Status Result::Write(const OutputFiles& files) const {
  return Guarded([&]() -> api::Status {
    if (impl_->run.results.empty()) {
      return {Code::kUndetermined, "no calibration to write: Calibrate has not made this result"};
    }
    OutputPaths paths;
    paths.json = files.json;
    paths.header = files.header;
    paths.report = files.report;
    paths.plots_dir = files.plots_dir;
    paths.ardupilot = files.ardupilot;
    paths.px4 = files.px4;
    return PublicStatus(WriteRunOutputs(impl_->run, paths, FormatUtcDate(std::time(nullptr))));
  });
}

}  // namespace api
}  // namespace ironfit
