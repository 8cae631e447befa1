// The public interface's calibration and its application (include/ironfit/ironfit.h): the
// command line's CalibrateTable behind Calibrate, the calibration file's correction behind Apply.
#include <limits>
#include <sstream>

#include "common/outcome.h"
#include "library/library_internal.h"
#include "pipeline/imu_samples.h"
#include "report/verdict.h"

namespace ironfit {
namespace api {
namespace {

// What `ironfit fit` would say of a run whose outcome is not kCalibrated: each IMU's reason
// (why it was not calibrated, or which gates failed), as its report and stderr say it.
std::string OutcomeMessage(const CalibrationRun& run) {
  std::string message;
  for (const ImuCalibration& imu : run.results) {
    std::string reason;
    if (!imu.status.ok()) {
      reason = imu.status.message();
    } else if (imu.verdict && !imu.verdict->pass) {
      for (const GateResult& gate : imu.verdict->gates) {
        if (!gate.passed) reason += (reason.empty() ? "fails " : ", ") + FormatFailedGate(gate);
      }
    }
    if (!reason.empty())
      message += (message.empty() ? "" : "; ") + ("IMU " + imu.imu + ": " + reason);
  }
  return message;
}

// Values given in memory (SamplesFromValues) meet the rule a file's rows meet when read with
// these options (pipeline/imu_samples.h CsvOptionsForSensor): whole counts within the
// register's range for a counts sensor, a field some magnetometer could measure otherwise; the
// message is the CSV reader's, with the row for the line.
ironfit::Status CheckValues(const SampleTable& table, const SamplesCsvOptions& rule) {
  if (table.format != "values") return ironfit::Status::Ok();  // Checked when read.
  for (std::size_t row = 0; row < table.values.size(); ++row) {
    for (int axis = 0; axis < 3; ++axis) {
      const double value = table.values[row][axis];
      if (MeetsValueRule(value, rule)) continue;
      std::ostringstream written;
      written << "'" << value << "'";
      return ironfit::Status::BadInput(table.source + ": value " + std::to_string(row) +
                                       " (from 0), " + "xyz"[axis] + ": " +
                                       ValueRuleProblem(value, written.str(), rule));
    }
  }
  return ironfit::Status::Ok();
}

}  // namespace

api::Status Calibrate(const Samples& samples, const Options& options, Result* result) {
  return Guarded([&]() -> api::Status {
    FitSettings settings;
    ironfit::Status status = SettingsFor(options, &settings);
    if (status.ok()) status = CheckValues(samples.impl().table, settings.csv);
    if (!status.ok()) return PublicStatus(status);
    Result calibrated;
    Result::Impl& impl = calibrated.impl();
    SampleTable table = samples.impl().table;  // CalibrateTable consumes its table.
    status = CalibrateTable(std::move(table), settings, &impl.run);
    if (!status.ok()) return PublicStatus(status);
    for (std::size_t k = 0; k < impl.run.results.size(); ++k) {
      impl.imus.push_back(PublicImuResult(impl.run.results[k], impl.run.imus[k]));
    }
    if (impl.run.outcome != Outcome::kCalibrated) {
      impl.outcome = {static_cast<Code>(ExitStatus(impl.run.outcome)), OutcomeMessage(impl.run)};
    }
    *result = std::move(calibrated);
    return {};
  });
}

api::Status Apply(const Result& calibration, const Samples& samples,
                  std::vector<Vector3>* calibrated_ut) {
  return Guarded([&]() -> api::Status {
    const CalibrationRun& run = calibration.impl().run;
    const SampleTable& table = samples.impl().table;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    std::vector<Vector3> applied(table.values.size(), Vector3{nan, nan, nan});
    // The rows converted to µT by the chain the calibration was made with, saturated ones left
    // out, per IMU (pipeline/imu_samples.h).
    for (const ImuSamples& imu : SplitByImu(table, run.chain)) {
      const ImuCalibration* fitted = nullptr;
      for (const ImuCalibration& result : run.results) {
        if (result.imu == imu.name && result.fit_ok) fitted = &result;
      }
      if (fitted == nullptr) continue;
      // Rotated after the soft iron, in `ironfit apply`'s order (pipeline/apply.cc), so that the
      // two give the same bits.
      const Eigen::Matrix3d rotation =
          fitted->alignment ? fitted->alignment->rotation : Eigen::Matrix3d::Identity();
      for (std::size_t i = 0; i < imu.field_ut.size(); ++i) {
        applied[imu.RowOf(i)] =
            PublicVector(rotation * fitted->fit.calibration.Apply(imu.field_ut[i]));
      }
    }
    *calibrated_ut = std::move(applied);
    return {};
  });
}

}  // namespace api
}  // namespace ironfit
