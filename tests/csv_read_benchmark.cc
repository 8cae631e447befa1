// How long reading samples takes, against the floor: a bare one-pass parse of the same bytes
// with std::from_chars that keeps only the per-axis min and max.
//
//   build/tests/csv_read_benchmark [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include <charconv>
#include <cmath>
#include <cstring>
#include <random>
#include <sstream>
#include <string>

#include "io/samples_csv.h"

namespace {

// A samples file as a logger writes it: integer counts, comma separated; with_imu: a first
// column naming one of four IMUs ("imu-0".."imu-3"), which takes the reader's general path.
std::string MakeCsvText(int rows, bool with_imu) {
  std::mt19937 random(42);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::string text = with_imu ? "imu,x,y,z\n" : "x,y,z\n";
  for (int i = 0; i < rows; ++i) {
    double v[3] = {gauss(random), gauss(random), gauss(random)};
    const double norm = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (with_imu) text += "imu-" + std::to_string(i % 4) + ",";
    text += std::to_string(static_cast<int>(300 * v[0] / norm + 80)) + "," +
            std::to_string(static_cast<int>(280 * v[1] / norm - 90)) + "," +
            std::to_string(static_cast<int>(320 * v[2] / norm - 100)) + "\n";
  }
  return text;
}

const std::string& CsvText(int rows, bool with_imu = false) {
  static std::string text[2];
  static int made[2] = {0, 0};
  if (made[with_imu] != rows) {
    text[with_imu] = MakeCsvText(rows, with_imu);
    made[with_imu] = rows;
  }
  return text[with_imu];
}

// The floor: one pass, from_chars, min/max only, no validation, no storage.
void BM_BareParseFloor(benchmark::State& state) {
  const std::string& text = CsvText(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    double lo[3] = {1e300, 1e300, 1e300};
    double hi[3] = {-1e300, -1e300, -1e300};
    const char* p = text.data() + text.find('\n') + 1;
    const char* end = text.data() + text.size();
    while (p < end) {
      for (int k = 0; k < 3; ++k) {
        double v;
        p = std::from_chars(p, end, v).ptr + 1;  // Skips the separator or newline.
        lo[k] = std::min(lo[k], v);
        hi[k] = std::max(hi[k], v);
      }
    }
    benchmark::DoNotOptimize(lo);
    benchmark::DoNotOptimize(hi);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
  state.SetBytesProcessed(state.iterations() * static_cast<int64_t>(text.size()));
}

void RunReadBenchmark(benchmark::State& state, bool with_imu) {
  const std::string& text = CsvText(static_cast<int>(state.range(0)), with_imu);
  ironfit::SamplesCsvOptions options;
  if (with_imu) options.imu_column = "imu";
  options.integers_only = true;
  options.min_value = -32768;
  options.max_value = 32767;
  for (auto _ : state) {
    std::istringstream in(text);
    ironfit::SampleTable table;
    const ironfit::Status status = ironfit::ReadSamplesCsv(in, "bench", options, &table);
    if (!status.ok()) state.SkipWithError(status.message().c_str());
    benchmark::DoNotOptimize(table.values.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
  state.SetBytesProcessed(state.iterations() * static_cast<int64_t>(text.size()));
}

// Three plain field columns: the fast path.
void BM_ReadSamplesCsv(benchmark::State& state) { RunReadBenchmark(state, false); }
// An IMU column too: every row through the general path, which checks the id as text.
void BM_ReadSamplesCsvWithImuColumn(benchmark::State& state) { RunReadBenchmark(state, true); }

BENCHMARK(BM_BareParseFloor)->Arg(1000000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReadSamplesCsv)->Arg(1000000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReadSamplesCsvWithImuColumn)->Arg(1000000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
