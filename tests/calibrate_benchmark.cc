// Speed of one calibration as the service runs it for a request (pipeline/calibration_run.h
// CalibrateTable: the sensor chain, the min/max method, the robust stage, the least squares,
// the covariance, the residual and coverage summaries, the legacy firmware judgement and the
// gates) on AK8963 counts, from 200 to a million samples, beside its floor in the same run: the
// arithmetic of one Gauss–Newton iteration of the fit over the same samples (each sample's
// residual |S·(m − b)| − R and its gradient in the 9 parameters, summed into the normal
// equations), the least any iterative fit of them must do. docs/performance.md has the table:
//   build/tests/calibrate_benchmark --benchmark_min_time=1
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "common/parallel_for.h"
#include "pipeline/calibration_run.h"
#include "pipeline/fit_parameters.h"
#include "sensors/sensor_chain.h"
#include "solver/synthetic.h"

namespace ironfit {
namespace {

// A distorted sphere with 1 % spikes, as AK8963 counts (0.15 µT per count, ASA 128).
std::vector<Eigen::Vector3d> Counts(int samples) {
  SyntheticOptions options;
  options.samples = samples;
  options.distortion =
      DistortionFromAxes(Eigen::Vector3d(1.15, 1.0, 0.9), Eigen::Vector3d(20.0, -30.0, 45.0));
  options.outlier_fraction = 0.01;
  const SyntheticSamples synthetic = MakeSyntheticSamples(options);
  std::vector<Eigen::Vector3d> counts;
  counts.reserve(synthetic.field_ut.size());
  for (const Eigen::Vector3d& m_ut : synthetic.field_ut) {
    counts.push_back((m_ut / 0.15).array().round().matrix());
  }
  return counts;
}

FitSettings Ak8963Settings() {
  FitParameters parameters;
  parameters.sensor = "ak8963";
  FitSettings settings;
  const Status status = MakeFitSettings(parameters, QualityGates(), &settings);
  if (!status.ok()) std::abort();
  return settings;
}

void BM_CalibrateTable(benchmark::State& state) {
  SampleTable table;
  table.values = Counts(static_cast<int>(state.range(0)));
  table.first_line = 2;
  const FitSettings settings = Ak8963Settings();
  for (auto _ : state) {
    state.PauseTiming();
    SampleTable copy = table;  // CalibrateTable consumes its table.
    state.ResumeTiming();
    CalibrationRun run;
    const Status status = CalibrateTable(std::move(copy), settings, &run);
    if (!status.ok() || run.results.empty() || !run.results[0].fit_ok) {
      state.SkipWithError("not calibrated");
      break;
    }
    benchmark::DoNotOptimize(run.results[0].fit.calibration.offset_ut);
  }
}
BENCHMARK(BM_CalibrateTable)
    ->Arg(200)
    ->Arg(2000)
    ->Arg(20000)
    ->Arg(200000)
    ->Arg(1000000)
    ->Unit(benchmark::kMillisecond);

// The floor: one Gauss–Newton iteration's arithmetic in µT (b and the 6 entries of a
// symmetric S; the radius fixed), on one thread.
void BM_GaussNewtonIterationFloor(benchmark::State& state) {
  std::vector<Eigen::Vector3d> samples_ut = Counts(static_cast<int>(state.range(0)));
  for (Eigen::Vector3d& m : samples_ut) m *= 0.15;
  const Eigen::Vector3d b(25.0, -40.0, 12.0);
  const Eigen::Matrix3d s = Eigen::Matrix3d::Identity();
  const double radius_ut = 48.0;
  for (auto _ : state) {
    Eigen::Matrix<double, 9, 9> normal = Eigen::Matrix<double, 9, 9>::Zero();
    Eigen::Matrix<double, 9, 1> gradient = Eigen::Matrix<double, 9, 1>::Zero();
    for (const Eigen::Vector3d& m : samples_ut) {
      const Eigen::Vector3d d = m - b;
      const Eigen::Vector3d c = s * d;
      const double norm = c.norm();
      const Eigen::Vector3d u = c / norm;  // ∂|c|/∂c
      Eigen::Matrix<double, 9, 1> j;
      j.head<3>() = -(s.transpose() * u);  // ∂r/∂b
      j[3] = u.x() * d.x();                // ∂r/∂S, the symmetric entries
      j[4] = u.y() * d.y();
      j[5] = u.z() * d.z();
      j[6] = u.x() * d.y() + u.y() * d.x();
      j[7] = u.x() * d.z() + u.z() * d.x();
      j[8] = u.y() * d.z() + u.z() * d.y();
      const double r = norm - radius_ut;
      normal.selfadjointView<Eigen::Lower>().rankUpdate(j);
      gradient += r * j;
    }
    benchmark::DoNotOptimize(normal);
    benchmark::DoNotOptimize(gradient);
  }
}
BENCHMARK(BM_GaussNewtonIterationFloor)
    ->Arg(200)
    ->Arg(2000)
    ->Arg(20000)
    ->Arg(200000)
    ->Arg(1000000)
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace ironfit

BENCHMARK_MAIN();
