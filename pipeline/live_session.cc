#include "pipeline/live_session.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "pipeline/declared_units.h"
#include "solver/minmax.h"
#include "solver/quality_gates.h"

namespace ironfit {

namespace {

// Cube indices stay within ±2^20 (at 2 µT, ±2 T): far beyond any magnetometer, and three fit
// in one 64-bit key.
constexpr int64_t kCubeRange = int64_t{1} << 20;

int64_t CubeIndex(double field_ut, double spacing_ut) {
  const double index = std::floor(field_ut / spacing_ut);
  return static_cast<int64_t>(std::clamp(index, -kCubeRange + 2.0, kCubeRange - 2.0));
}

// The calibration the snapshot's coverage and points use: the fit, else the samples' min/max.
bool ViewCalibration(const CalibrationRun& run, const std::vector<Eigen::Vector3d>& field_ut,
                     Calibration* calibration) {
  if (!run.results.empty() && run.results[0].fit_ok) {
    *calibration = run.results[0].fit.calibration;
    return true;
  }
  MinMaxCalibration minmax;
  if (field_ut.empty() || !ComputeMinMax(field_ut, &minmax).ok()) return false;
  *calibration = minmax.AsCalibration();
  return true;
}

}  // namespace

Status LiveOptions::Check() const {
  if (!(spacing_ut >= 0.0 && spacing_ut < 1000.0)) {
    return Status::BadInput("--spacing_ut must be 0 (keep every sample) to 1000 µT");
  }
  if (!(settle_s >= 0.0 && settle_s < 3600.0)) {
    return Status::BadInput("--settle_s must be 0 to 3600 s");
  }
  return Status::Ok();
}

LiveSession::LiveSession(const LiveOptions& options, const std::string& source)
    : options_(options), source_(source), reader_(options.fit.csv) {}

LiveLineKind LiveSession::AddLine(std::string_view line) {
  ++counts_.received;
  const LiveLine read = reader_.Read(line);
  switch (read.kind) {
    case LiveLineKind::kHeader:
    case LiveLineKind::kOther:
      ++counts_.other;
      return read.kind;
    case LiveLineKind::kBad:
      ++counts_.bad;
      last_problem_ = read.problem;
      return read.kind;
    case LiveLineKind::kSample:
      break;
  }
  ++counts_.samples;
  if (!chain_known_) {  // The first sample tells the format, and so the unit (declared_units.h).
    SampleTable described;
    reader_.DescribeTable(&described);
    described.source = source_;
    status_ = ChainForTable(described, options_.fit, &chain_);
    chain_known_ = true;
  }
  if (!status_.ok()) return read.kind;
  const Eigen::Vector3d field_ut = chain_.ToMicrotesla(read.value);
  if (!field_ut.allFinite()) {
    ++counts_.bad;
    last_problem_ = "a field value that is not finite";
    return LiveLineKind::kBad;
  }
  if (options_.spacing_ut > 0.0 && !FarFromKept(field_ut)) {
    ++counts_.dropped_close;
    return read.kind;
  }
  Keep(read, field_ut);
  return read.kind;
}

int64_t LiveSession::CubeKey(const Eigen::Vector3d& field_ut, int dx, int dy, int dz) const {
  const double spacing = options_.spacing_ut;
  const int64_t x = CubeIndex(field_ut.x(), spacing) + dx + kCubeRange;
  const int64_t y = CubeIndex(field_ut.y(), spacing) + dy + kCubeRange;
  const int64_t z = CubeIndex(field_ut.z(), spacing) + dz + kCubeRange;
  return (x << 42) | (y << 21) | z;
}

bool LiveSession::FarFromKept(const Eigen::Vector3d& field_ut) const {
  const double spacing_squared = options_.spacing_ut * options_.spacing_ut;
  for (int dx = -1; dx <= 1; ++dx) {
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dz = -1; dz <= 1; ++dz) {
        const auto cube = cubes_.find(CubeKey(field_ut, dx, dy, dz));
        if (cube == cubes_.end()) continue;
        for (const uint32_t k : cube->second) {
          if ((field_ut_[k] - field_ut).squaredNorm() <= spacing_squared) return false;
        }
      }
    }
  }
  return true;
}

void LiveSession::Keep(const LiveLine& line, const Eigen::Vector3d& field_ut) {
  if (options_.spacing_ut > 0.0) {
    cubes_[CubeKey(field_ut, 0, 0, 0)].push_back(static_cast<uint32_t>(values_.size()));
  }
  values_.push_back(line.value);
  field_ut_.push_back(field_ut);
  lines_.push_back(counts_.received);
  all_have_imu_ = all_have_imu_ && line.has_imu;
  accel_.push_back(line.accel);
  gyro_.push_back(line.gyro);
  ++counts_.kept;
}

SampleTable LiveSession::KeptTable() const {
  SampleTable table;
  reader_.DescribeTable(&table);
  table.source = source_;
  table.values = values_;
  table.lines = lines_;
  table.first_line = lines_.empty() ? 0 : lines_[0];
  if (all_have_imu_ && !values_.empty()) {
    table.accel = accel_;
    table.gyro = gyro_;
  }
  table.other_lines = counts_.other;
  return table;
}

Status LiveSession::Finish(CalibrationRun* run) const {
  if (!status_.ok()) return status_;
  return CalibrateTable(KeptTable(), options_.fit, run);
}

FitSettings LiveSession::RefitSettings() const {
  FitSettings settings = options_.fit;
  settings.calibrate.fit.warm_start_samples =
      std::min(settings.calibrate.fit.warm_start_samples, options_.refit_robust_samples);
  settings.calibrate.firmware.reset();
  settings.calibrate.find_stuck_axis = false;
  return settings;
}

bool LiveSession::Refit(double now_s) {
  if (!status_.ok() || values_.size() == kept_at_last_refit_ ||
      values_.size() < options_.min_fit_samples) {
    return false;
  }
  kept_at_last_refit_ = values_.size();
  CalibrationRun run;
  const Status status = CalibrateTable(KeptTable(), RefitSettings(), &run);
  if (!status.ok()) {
    status_ = status;
    return false;
  }
  run_ = std::move(run);
  const bool pass = std::string(RunVerdict(run_)) == "pass";
  if (pass && !passing_) passing_since_s_ = now_s;
  passing_ = pass;
  return true;
}

double LiveSession::HeldSeconds(double now_s) const {
  return passing_ ? std::max(0.0, now_s - passing_since_s_) : 0.0;
}

bool LiveSession::Settled(double now_s) const {
  return passing_ && HeldSeconds(now_s) >= options_.settle_s;
}

void LiveSession::FillSnapshot(LiveSnapshot* snapshot) const {
  snapshot->format = reader_.format() == SamplesFormat::kMotionCal ? "MotionCal Raw:"
                     : reader_.format() == SamplesFormat::kCsv     ? "CSV"
                                                                   : "";
  snapshot->counts = counts_;
  snapshot->spacing_ut = options_.spacing_ut;
  snapshot->settle_needed_s = options_.settle_s;
  Calibration view;
  const bool calibrated = ViewCalibration(run_, field_ut_, &view);
  std::vector<Eigen::Vector3d> directions;
  directions.reserve(field_ut_.size());
  if (calibrated) {
    for (const Eigen::Vector3d& m : field_ut_) directions.push_back(view.Apply(m));
  }
  const Coverage100 coverage = ComputeCoverage(directions);
  snapshot->cells = coverage.counts;
  snapshot->coverage_fraction = coverage.fraction;
  snapshot->missing = coverage.missing;
  const std::size_t step = directions.size() / kLiveSnapshotPoints + 1;
  snapshot->points_ut.clear();
  for (std::size_t k = 0; k < directions.size(); k += step) {
    snapshot->points_ut.push_back(directions[k]);
  }
  snapshot->has_fit = !run_.results.empty() && run_.results[0].fit_ok;
  snapshot->gates.clear();
  if (!snapshot->has_fit) {
    snapshot->no_fit_reason =
        values_.size() < options_.min_fit_samples
            ? std::to_string(values_.size()) + " samples kept, " +
                  std::to_string(options_.min_fit_samples) + " needed for a fit"
            : (run_.results.empty() ? "not fitted yet" : run_.results[0].status.message());
    return;
  }
  const ImuCalibration& imu = run_.results[0];
  snapshot->no_fit_reason.clear();
  snapshot->rms_percent = imu.fit_residuals.rms_percent;
  snapshot->direction_uncertainty_deg = imu.fit.direction_uncertainty.max_deg;
  snapshot->field_ut = MeasuredFieldUt(imu.fit.calibration);
  snapshot->offset_ut = imu.fit.calibration.offset_ut;
  snapshot->soft_iron = imu.fit.calibration.soft_iron;
  if (imu.verdict) snapshot->gates = imu.verdict->gates;
}

}  // namespace ironfit
