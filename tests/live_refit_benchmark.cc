// Speed of `ironfit live`'s refit (pipeline/live_session.h: CalibrateTable on the kept samples,
// what the view shows after each) at 1,000 to 10,000 kept samples, beside its floor in the same
// run: one pass of the fit's arithmetic over the same samples (each sample's residual
// |S·(m − b)| − R, what every iteration of the fit evaluates at least once). The bound:
// a refit at 10,000 kept samples within 20 ms, so that the view keeps up with a 100 Hz sensor.
// Also the cost of one line (read, converted, tested against the kept samples) beside a bare
// parse of the same line. docs/performance.md has the table; run:
//   build/tests/live_refit_benchmark --benchmark_min_time=1
#include <benchmark/benchmark.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "pipeline/live_session.h"
#include "solver/synthetic.h"

namespace ironfit {
namespace {

// MotionCal Raw: lines of a distorted sphere in 0.1 µT, as a board prints them.
std::vector<std::string> RawLines(int samples) {
  SyntheticOptions options;
  options.samples = samples;
  options.distortion =
      DistortionFromAxes(Eigen::Vector3d(1.1, 1.0, 0.92), Eigen::Vector3d(20.0, -30.0, 45.0));
  options.noise_ut = 0.15;
  const SyntheticSamples synthetic = MakeSyntheticSamples(options);
  std::vector<std::string> lines;
  char line[128];
  for (const Eigen::Vector3d& m : synthetic.field_ut) {
    std::snprintf(line, sizeof(line), "Raw:0,0,8192,0,0,0,%d,%d,%d",
                  static_cast<int>(std::lround(m.x() * 10)),
                  static_cast<int>(std::lround(m.y() * 10)),
                  static_cast<int>(std::lround(m.z() * 10)));
    lines.push_back(line);
  }
  return lines;
}

LiveOptions KeepEverySample() {
  LiveOptions options;
  options.spacing_ut = 0.0;  // Every sample kept: the benchmark sets the count.
  options.min_fit_samples = 0;
  return options;
}

// A refit after one more sample arrived, at state.range(0) kept samples.
void BM_LiveRefit(benchmark::State& state) {
  const std::vector<std::string> lines = RawLines(static_cast<int>(state.range(0)) + 1);
  LiveSession session(KeepEverySample(), "benchmark");
  for (std::size_t k = 0; k + 1 < lines.size(); ++k) session.AddLine(lines[k]);
  double now_s = 0.0;
  for (auto _ : state) {
    state.PauseTiming();
    session.AddLine(lines.back());  // One new kept sample, so that Refit runs.
    state.ResumeTiming();
    benchmark::DoNotOptimize(session.Refit(now_s += 1.0));
  }
  if (session.run().results.empty() || !session.run().results[0].fit_ok) {
    state.SkipWithError("the refit did not calibrate");
  }
}
BENCHMARK(BM_LiveRefit)->Arg(1000)->Arg(3000)->Arg(10000)->Unit(benchmark::kMillisecond);

// The floor: one pass of the residual over the samples, in µT.
void BM_ResidualPassFloor(benchmark::State& state) {
  SyntheticOptions options;
  options.samples = static_cast<int>(state.range(0));
  const SyntheticSamples synthetic = MakeSyntheticSamples(options);
  const Calibration& truth = synthetic.truth;
  for (auto _ : state) {
    double sum = 0.0;
    for (const Eigen::Vector3d& m : synthetic.field_ut) {
      sum += (truth.soft_iron * (m - truth.offset_ut)).norm() - truth.radius_ut;
    }
    benchmark::DoNotOptimize(sum);
  }
}
BENCHMARK(BM_ResidualPassFloor)->Arg(1000)->Arg(3000)->Arg(10000)->Unit(benchmark::kMillisecond);

// One line through the session: read, converted to µT, tested against 10,000 kept samples.
void BM_LiveLine(benchmark::State& state) {
  const std::vector<std::string> lines = RawLines(20000);
  LiveOptions options;
  LiveSession session(options, "benchmark");
  for (std::size_t k = 0; k < 10000; ++k) session.AddLine(lines[k]);
  std::size_t next = 10000;
  for (auto _ : state) {
    session.AddLine(lines[next]);
    next = next + 1 < lines.size() ? next + 1 : 10000;
  }
}
BENCHMARK(BM_LiveLine);

// The floor of a line: its nine integers parsed by std::from_chars, nothing else.
void BM_BareLineParseFloor(benchmark::State& state) {
  const std::vector<std::string> lines = RawLines(1000);
  std::size_t next = 0;
  for (auto _ : state) {
    const std::string& line = lines[next];
    next = (next + 1) % lines.size();
    const char* at = line.data() + 4;
    const char* end = line.data() + line.size();
    int sum = 0;
    for (int field = 0; field < 9 && at < end; ++field) {
      int value = 0;
      at = std::from_chars(at, end, value).ptr + 1;
      sum += value;
    }
    benchmark::DoNotOptimize(sum);
  }
}
BENCHMARK(BM_BareLineParseFloor);

}  // namespace
}  // namespace ironfit

BENCHMARK_MAIN();
