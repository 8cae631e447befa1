// Where the CPU of one POST /v1/calibrations goes, stage by stage, for the body the service
// benchmark sends (2,000 AK8963 samples, tests/service_load.h): reading the CSV, the
// calibration, the outputs (the calibration document and the firmware header), the two JSON
// texts (the stored compact one and the answered indented one) and the samples' compression.
// The whole POST path without HTTP and SQLite is the sum; tests/service_benchmark.sh measures
// the server itself.
//   build/tests/request_stages_benchmark
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <ctime>
#include <string>
#include <vector>

#include "io/json_format.h"
#include "io/samples_reader.h"
#include "pipeline/calibration_run.h"
#include "pipeline/fit_parameters.h"
#include "pipeline/run_outputs.h"
#include "report/firmware_header.h"
#include "service/store_sql.h"
#include "tests/service_load.h"

namespace ironfit {
namespace {

FitSettings LoadSettings() {
  FitParameters parameters;
  parameters.sensor = "ak8963";
  parameters.asa = "176,178,165";
  FitSettings settings;
  if (!MakeFitSettings(parameters, QualityGates(), &settings).ok()) std::abort();
  return settings;
}

const std::string& Body() {
  static const std::string body = LoadBodies(2000, 1)[0];
  return body;
}

SampleTable ReadBody(const FitSettings& settings) {
  SampleTable table;
  if (!ReadSamplesBytes(Body(), "request body", settings.csv, &table).ok()) std::abort();
  return table;
}

CalibrationRun CalibrateBody(const FitSettings& settings) {
  CalibrationRun run;
  if (!CalibrateTable(ReadBody(settings), settings, &run).ok()) std::abort();
  return run;
}

OutputRequest ServiceOutputs(bool header) {
  OutputRequest request;
  request.header = header;
  request.source = "device bench-1";
  request.date = "2026-12-24";
  return request;
}

void BM_ReadCsv(benchmark::State& state) {
  const FitSettings settings = LoadSettings();
  for (auto _ : state) benchmark::DoNotOptimize(ReadBody(settings).values.data());
}
BENCHMARK(BM_ReadCsv)->Unit(benchmark::kMicrosecond);

void BM_Calibrate(benchmark::State& state) {
  const FitSettings settings = LoadSettings();
  const SampleTable table = ReadBody(settings);
  for (auto _ : state) {
    state.PauseTiming();
    SampleTable copy = table;
    state.ResumeTiming();
    CalibrationRun run;
    if (!CalibrateTable(std::move(copy), settings, &run).ok()) std::abort();
    benchmark::DoNotOptimize(run.results.data());
  }
}
BENCHMARK(BM_Calibrate)->Unit(benchmark::kMicrosecond);

void BM_CalibrationDocument(benchmark::State& state) {
  const CalibrationRun run = CalibrateBody(LoadSettings());
  for (auto _ : state) {
    RunOutputs outputs;
    FormatRunOutputs(run, ServiceOutputs(false), &outputs).ok();
    benchmark::DoNotOptimize(outputs.calibration.size());
  }
}
BENCHMARK(BM_CalibrationDocument)->Unit(benchmark::kMicrosecond);

void BM_DocumentAndHeader(benchmark::State& state) {
  const CalibrationRun run = CalibrateBody(LoadSettings());
  for (auto _ : state) {
    RunOutputs outputs;
    FormatRunOutputs(run, ServiceOutputs(true), &outputs).ok();
    benchmark::DoNotOptimize(outputs.header.data());
  }
}
BENCHMARK(BM_DocumentAndHeader)->Unit(benchmark::kMicrosecond);

void BM_FirmwareHeader(benchmark::State& state) {
  const CalibrationRun run = CalibrateBody(LoadSettings());
  std::string header;
  for (auto _ : state) {
    if (!FormatFirmwareHeader("device bench-1", run.chain, run.results, "2026-12-24", &header)
             .ok()) {
      std::abort();
    }
    benchmark::DoNotOptimize(header.data());
  }
}
BENCHMARK(BM_FirmwareHeader)->Unit(benchmark::kMicrosecond);

void BM_CompactJson(benchmark::State& state) {
  RunOutputs outputs;
  FormatRunOutputs(CalibrateBody(LoadSettings()), ServiceOutputs(false), &outputs).ok();
  for (auto _ : state) benchmark::DoNotOptimize(DumpJson(outputs.calibration).data());
}
BENCHMARK(BM_CompactJson)->Unit(benchmark::kMicrosecond);

void BM_IndentedJson(benchmark::State& state) {
  RunOutputs outputs;
  FormatRunOutputs(CalibrateBody(LoadSettings()), ServiceOutputs(false), &outputs).ok();
  for (auto _ : state) benchmark::DoNotOptimize(FormatJson(outputs.calibration).data());
}
BENCHMARK(BM_IndentedJson)->Unit(benchmark::kMicrosecond);

void BM_CompressSamples(benchmark::State& state) {
  std::string compressed;
  for (auto _ : state) {
    if (!store_sql::Deflate("bench.db", Body(), &compressed).ok()) std::abort();
    benchmark::DoNotOptimize(compressed.data());
  }
}
BENCHMARK(BM_CompressSamples)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace ironfit

BENCHMARK_MAIN();
