// Fuzzes the PX4 ULog reader (io/ulog_reader.h, io/ulog_samples.h) on any bytes. The first byte
// chooses the options: bits 0-1 the topic ("" for the default choice, sensor_mag,
// sensor_combined, vehicle_magnetometer), bit 2 --bad_rows=skip; the rest is the log.
//
// Beyond "no crash, no leak, no undefined behaviour, no read out of bounds" it checks that
//  - every outcome is a Status: ok, or kBadInput with a UTF-8 message naming the source;
//  - ReadUlog alone accepts every log whose samples are read, with at least as many data
//    messages as samples;
//  - a table keeps its promises: format "ulog", 100 µT per value, three named columns, at least
//    one sample, every value finite and within 1e8 µT; one IMU index per sample, naming
//    distinct UTF-8 IMUs in order of first appearance; lines from 1, strictly increasing;
//    accelerometer and gyroscope one for one with the samples or absent;
//  - reading through --format detection (ReadSamplesBytes) gives the same table.
// The seeds in fuzz/corpus/ulog_fuzzer/ are written by tests/ulog_writer.h (the disabled test
// UlogCorpus.DISABLED_WriteFuzzCorpus in tests/ulog_test.cc).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "common/limits.h"
#include "fuzz/fuzz_checks.h"
#include "io/samples_reader.h"
#include "io/ulog_reader.h"
#include "io/ulog_samples.h"

namespace ironfit {
namespace {

constexpr char kSource[] = "fuzz.ulg";

SamplesCsvOptions OptionsFromByte(uint8_t byte) {
  static const char* const kTopics[4] = {"", "sensor_mag", "sensor_combined",
                                         "vehicle_magnetometer"};
  SamplesCsvOptions options;
  options.topic = kTopics[byte & 3];
  options.bad_rows = (byte & 4) != 0 ? BadRows::kSkip : BadRows::kStop;
  return options;
}

void CheckTable(const SampleTable& table) {
  const std::size_t n = table.values.size();
  FUZZ_CHECK(n > 0);
  FUZZ_CHECK(table.format == "ulog");
  FUZZ_CHECK(table.declared_ut_per_value == 100.0);
  FUZZ_CHECK(table.source == kSource);
  for (const std::string& column : table.columns) FUZZ_CHECK(!column.empty() && IsUtf8(column));
  for (const Eigen::Vector3d& v : table.values) {
    for (int k = 0; k < 3; ++k)
      FUZZ_CHECK(std::isfinite(v[k]) && std::abs(v[k]) * 100 <= kMaxFieldUt);
  }
  FUZZ_CHECK(table.imu.size() == n);
  uint32_t next_new = 0;
  for (uint32_t k : table.imu) {
    FUZZ_CHECK(k <= next_new && k < table.imu_names.size());
    if (k == next_new) ++next_new;
  }
  FUZZ_CHECK(next_new == table.imu_names.size());
  for (std::size_t a = 0; a < table.imu_names.size(); ++a) {
    FUZZ_CHECK(!table.imu_names[a].empty() && IsUtf8(table.imu_names[a]));
    for (std::size_t b = a + 1; b < table.imu_names.size(); ++b) {
      FUZZ_CHECK(table.imu_names[a] != table.imu_names[b]);
    }
  }
  FUZZ_CHECK(table.lines.empty() || table.lines.size() == n);
  int64_t previous = 0;
  for (std::size_t i = 0; i < n; ++i) {
    FUZZ_CHECK(table.LineOf(i) > previous);
    previous = table.LineOf(i);
  }
  FUZZ_CHECK(table.accel.empty() || table.accel.size() == n);
  FUZZ_CHECK(table.gyro.empty() || table.gyro.size() == n);
  FUZZ_CHECK(table.skipped_rows.size() <= kListedSkippedRows);
  FUZZ_CHECK(table.skipped_row_count >= static_cast<int64_t>(table.skipped_rows.size()));
}

bool SameTable(const SampleTable& a, const SampleTable& b) {
  if (a.values.size() != b.values.size() || a.imu != b.imu || a.imu_names != b.imu_names) {
    return false;
  }
  for (std::size_t i = 0; i < a.values.size(); ++i) {
    if (std::memcmp(a.values[i].data(), b.values[i].data(), sizeof(double) * 3) != 0) return false;
    if (a.LineOf(i) != b.LineOf(i)) return false;
  }
  return a.columns == b.columns;
}

}  // namespace
}  // namespace ironfit

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  using namespace ironfit;
  if (size < 1) return 0;
  const SamplesCsvOptions options = OptionsFromByte(data[0]);
  // A copy of exactly the log's bytes, so that the sanitizers see any read past its end.
  const std::string bytes(reinterpret_cast<const char*>(data + 1), size - 1);

  SampleTable table;
  const Status status = ReadUlogSamples(bytes, kSource, options, &table);
  fuzz::CheckStatus(status);
  FUZZ_CHECK(status.ok() || status.code() == Status::Code::kBadInput);
  UlogLog log;
  const Status log_status = ReadUlog(bytes, kSource, &log);
  fuzz::CheckStatus(log_status);
  if (!status.ok()) {
    FUZZ_CHECK(status.message().compare(0, std::strlen(kSource), kSource) == 0);
    return 0;
  }
  FUZZ_CHECK(log_status.ok());
  FUZZ_CHECK(log.counts.data >= static_cast<int64_t>(table.values.size()));
  CheckTable(table);
  if (LooksLikeUlog(bytes)) {
    SampleTable detected;
    FUZZ_CHECK(ReadSamplesBytes(bytes, kSource, options, &detected).ok());
    FUZZ_CHECK(SameTable(table, detected));
  }
  return 0;
}
