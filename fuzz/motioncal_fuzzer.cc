// Fuzzes MotionCal's serial stream reader (io/motioncal.h) through the format dispatch
// (io/samples_reader.h) on any bytes, the options from the first byte: --format auto or
// motioncal (bit 0), --bad_rows stop or skip (bit 1).
//
// Beyond "no crash, no leak, no undefined behaviour" it checks that
//  - every outcome is a Status: ok, or kBadInput with a UTF-8 message naming the source;
//  - the bytes read whole (ReadSamplesBytes) and as a stream (ReadSamplesStream, as standard
//    input is read) give the same status, message and table;
//  - a MotionCal table keeps the reader's promises: as many accelerometer and gyroscope values
//    and line numbers as samples; values whole and within the 16-bit range, the accelerometer
//    in g (counts/8192) and the gyroscope in °/s (counts/16), so whole again when scaled back;
//    lines strictly increasing from 1; under stop nothing skipped, under skip at most
//    kListedSkippedRows listed, on increasing lines, each with a reason; and every line of the
//    text accounted for once: samples + skipped + other lines = lines in the text.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "fuzz/fuzz_checks.h"
#include "io/motioncal.h"
#include "io/samples_reader.h"

namespace ironfit {
namespace {

constexpr char kSource[] = "board.log";

SamplesCsvOptions OptionsFromByte(uint8_t byte) {
  SamplesCsvOptions options;
  options.format = (byte & 1) ? SamplesFormat::kMotionCal : SamplesFormat::kAuto;
  options.bad_rows = (byte & 2) ? BadRows::kSkip : BadRows::kStop;
  return options;
}

// Lines as the reader counts them: each LF ends one, and a last line without one is a line.
int64_t LinesIn(const std::string& text) {
  int64_t lines = 0;
  for (char c : text) lines += c == '\n';
  if (!text.empty() && text.back() != '\n') ++lines;
  return lines;
}

bool IsWholeCount(double value, double counts_per_unit) {
  const double counts = value * counts_per_unit;
  return counts == std::floor(counts) && counts >= -32768 && counts <= 32767;
}

void CheckMotionCalTable(const SampleTable& table, const SamplesCsvOptions& options,
                         const std::string& text) {
  const std::size_t n = table.values.size();
  FUZZ_CHECK(n > 0);
  FUZZ_CHECK(table.source == kSource);
  FUZZ_CHECK(table.declared_ut_per_value == kMotionCalUtPerCount);
  FUZZ_CHECK(table.accel_unit == "g" && table.gyro_unit == "°/s");
  FUZZ_CHECK(table.accel.size() == n && table.gyro.size() == n);
  FUZZ_CHECK(table.lines.empty() || table.lines.size() == n);
  FUZZ_CHECK(table.imu.empty() && table.overflow.empty());
  int64_t previous = 0;
  for (std::size_t i = 0; i < n; ++i) {
    FUZZ_CHECK(table.LineOf(i) > previous);
    previous = table.LineOf(i);
    for (int k = 0; k < 3; ++k) {
      FUZZ_CHECK(IsWholeCount(table.values[i][k], 1.0));
      FUZZ_CHECK(IsWholeCount(table.accel[i][k], 8192.0));
      FUZZ_CHECK(IsWholeCount(table.gyro[i][k], 16.0));
    }
  }
  if (options.bad_rows == BadRows::kStop) {
    FUZZ_CHECK(table.skipped_row_count == 0 && table.skipped_rows.empty());
  }
  FUZZ_CHECK(table.skipped_rows.size() ==
             std::min<std::size_t>(kListedSkippedRows, table.skipped_row_count));
  int64_t previous_skipped = 0;
  for (const SkippedRow& row : table.skipped_rows) {
    FUZZ_CHECK(row.line > previous_skipped);
    previous_skipped = row.line;
    FUZZ_CHECK(!row.reason.empty() && IsUtf8(row.reason));
  }
  FUZZ_CHECK(table.other_lines >= 0);
  FUZZ_CHECK(static_cast<int64_t>(n) + table.skipped_row_count + table.other_lines ==
             LinesIn(text));
}

bool SameTable(const SampleTable& a, const SampleTable& b) {
  if (a.values.size() != b.values.size()) return false;
  for (std::size_t i = 0; i < a.values.size(); ++i) {
    if (a.LineOf(i) != b.LineOf(i)) return false;
  }
  return a.format == b.format && a.values == b.values && a.accel == b.accel && a.gyro == b.gyro &&
         a.source == b.source && a.other_lines == b.other_lines &&
         a.skipped_row_count == b.skipped_row_count && a.columns == b.columns;
}

}  // namespace
}  // namespace ironfit

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  using namespace ironfit;
  if (size < 1) return 0;
  const SamplesCsvOptions options = OptionsFromByte(data[0]);
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);

  SampleTable table;
  const Status status = ReadSamplesBytes(text, kSource, options, &table);
  fuzz::CheckStatus(status);
  FUZZ_CHECK(status.ok() || status.code() == Status::Code::kBadInput);
  if (!status.ok()) FUZZ_CHECK(status.message().rfind(kSource, 0) == 0);

  std::istringstream stream(text);
  SampleTable from_stream;
  const Status stream_status = ReadSamplesStream(stream, kSource, options, &from_stream);
  FUZZ_CHECK(stream_status.code() == status.code());
  FUZZ_CHECK(stream_status.message() == status.message());
  if (!status.ok()) return 0;
  FUZZ_CHECK(SameTable(table, from_stream));
  const bool motioncal =
      options.format == SamplesFormat::kMotionCal ||
      DetectSamplesFormat(text.substr(0, kFormatProbeBytes)) == SamplesFormat::kMotionCal;
  FUZZ_CHECK(motioncal == (table.format == "motioncal"));
  if (motioncal) CheckMotionCalTable(table, options, text);
  return 0;
}
