// Fuzzes the samples CSV reader (io/samples_csv.h) on any bytes, with the reader's options
// taken from the first byte: the value range of a counts sensor (none, AK8963 16-bit and 14-bit,
// LIS2MDL, as `ironfit fit --sensor` asks for them), an IMU column, an overflow column, and the
// field columns by name. Each input is read twice: as the byte says (bad rows stop the read),
// and again with bad rows skipped, accelerometer columns by name or number (from the same
// byte) and the field columns by number where the byte names them "X,Y,Z". What the text
// holds picks the other paths: a first line of numbers (no header), quotes, units in names, a
// last line without a line end.
//
// Beyond "no crash, no leak, no undefined behaviour" it checks that
//  - every outcome is a Status: ok, or kBadInput with a message naming the source (a bad file
//    must never abort or throw), which is UTF-8 whatever the file held;
//  - a table read without error keeps the header's promises: at least one sample, every value
//    finite, within the options' range and whole when counts are asked for; line numbers after
//    the header (or from 1 without one, the columns then named by number) and strictly
//    increasing; one IMU index per row when there is an IMU column,
//    each naming a distinct, non-empty IMU in order of first appearance, at most 256 of them;
//    one 0/1 overflow flag per row when there is an overflow column; the field, IMU and
//    overflow columns all different; one finite accelerometer value per row when asked for;
//    a declared unit among those known; a suspected IMU column only without --imu_column,
//    with 2..16 values; skipped rows only when skipping, listed at most 5, in increasing lines
//    after the header and on no sample's line;
//  - every name the table holds (columns, IMU ids, the source) is UTF-8, and the columns found
//    find the same columns again: reading the bytes with the table's column names, as `apply`
//    does with the names in the calibration file, gives the same table;
//  - the stream reader (ReadSamplesCsv) and the file reader (ReadSamplesCsvFile, which reads
//    the file whole, io/file_bytes.h) agree exactly, status and table;
//  - a file read whole when bad rows stop the read gives the same table when they are skipped,
//    with none skipped.
#include <sys/mman.h>  // memfd_create
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "fuzz/fuzz_checks.h"
#include "io/samples_csv.h"
#include "io/samples_reader.h"
#include "pipeline/imu_samples.h"
#include "sensors/sensor_chain.h"

namespace ironfit {
namespace {

// The reader's options, two bits at a time from the option byte.
SamplesCsvOptions OptionsFromByte(uint8_t byte) {
  const SensorOptions sensor = fuzz::SensorFromBits(byte & 3);
  SensorChain chain;
  FUZZ_CHECK(SensorChain::Create(sensor, &chain).ok());
  SamplesCsvOptions options = CsvOptionsForSensor(chain);
  // "ID" tests that columns are matched without regard to case; "x" that the IMU column cannot
  // also be a field column.
  static const char* const kImuColumns[4] = {"", "imu", "ID", "x"};
  options.imu_column = kImuColumns[(byte >> 2) & 3];
  // Left to the sensor (the AK8963 looks for hofl or st2), or named; "imu" may collide with
  // the IMU column.
  static const char* const kOverflowColumns[4] = {"", "hofl", "st2", "imu"};
  options.overflow_column = kOverflowColumns[(byte >> 4) & 3];
  switch ((byte >> 6) & 3) {
    case 0:
      break;  // x,y,z or an alias set.
    case 1:
      options.columns = {"x", "y", "z"};
      break;
    case 2:
      options.columns = {"mz", "mx", "my"};  // Out of header order.
      break;
    case 3:
      options.columns = {"X", "Y", "Z"};
      break;
  }
  return options;
}

// The second reading's options: bad rows skipped, accelerometer columns, field columns by
// number (spaces around them) instead of "X,Y,Z".
SamplesCsvOptions SkippingOptions(uint8_t byte, SamplesCsvOptions options) {
  options.bad_rows = BadRows::kSkip;
  static const std::vector<std::string> kAccel[4] = {
      {}, {"ax", "ay", "az"}, {"4", "5", "6"}, {" AX ", "2", "az"}};
  options.accel_columns = kAccel[((byte >> 2) ^ (byte >> 6)) & 3];
  if (((byte >> 6) & 3) == 3) options.columns = {" 1", "2 ", "3"};
  return options;
}

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

void CheckTable(const SampleTable& table, const SamplesCsvOptions& options,
                const std::string& source) {
  const std::size_t n = table.values.size();
  FUZZ_CHECK(n > 0);
  FUZZ_CHECK(table.source == source);
  FUZZ_CHECK(table.separator == ',' || table.separator == ';' || table.separator == '\t' ||
             table.separator == ' ');
  for (const Eigen::Vector3d& v : table.values) {
    for (int k = 0; k < 3; ++k) {
      FUZZ_CHECK(std::isfinite(v[k]));
      FUZZ_CHECK(v[k] >= options.min_value && v[k] <= options.max_value);
      if (options.integers_only) FUZZ_CHECK(v[k] == std::floor(v[k]));
    }
  }
  // Lines: after the header (from 1 without one), strictly increasing.
  FUZZ_CHECK(table.header_line >= 0);
  if (table.header_line == 0) {
    for (int k = 0; k < 3; ++k) {
      FUZZ_CHECK(!table.columns[k].empty() &&
                 std::all_of(table.columns[k].begin(), table.columns[k].end(),
                             [](char c) { return c >= '0' && c <= '9'; }));
    }
  }
  FUZZ_CHECK(table.lines.empty() || table.lines.size() == n);
  int64_t previous = table.header_line;
  for (std::size_t i = 0; i < n; ++i) {
    FUZZ_CHECK(table.LineOf(i) > previous);
    previous = table.LineOf(i);
  }
  // Three different columns, by the reader's case-insensitive names.
  for (int k = 0; k < 3; ++k) FUZZ_CHECK(!table.columns[k].empty());
  FUZZ_CHECK(Lower(table.columns[0]) != Lower(table.columns[1]));
  FUZZ_CHECK(Lower(table.columns[0]) != Lower(table.columns[2]));
  FUZZ_CHECK(Lower(table.columns[1]) != Lower(table.columns[2]));
  // IMUs in order of first appearance: a row's index is at most one past the highest so far.
  if (options.imu_column.empty()) {
    FUZZ_CHECK(table.imu.empty());
    FUZZ_CHECK(table.imu_names.empty());
  } else {
    FUZZ_CHECK(table.imu.size() == n);
    FUZZ_CHECK(!table.imu_names.empty() && table.imu_names.size() <= 256);
    uint32_t next_new = 0;
    for (uint32_t k : table.imu) {
      FUZZ_CHECK(k < table.imu_names.size());
      FUZZ_CHECK(k <= next_new);
      if (k == next_new) ++next_new;
    }
    FUZZ_CHECK(next_new == table.imu_names.size());
    for (std::size_t a = 0; a < table.imu_names.size(); ++a) {
      FUZZ_CHECK(!table.imu_names[a].empty());
      for (std::size_t b = a + 1; b < table.imu_names.size(); ++b) {
        FUZZ_CHECK(table.imu_names[a] != table.imu_names[b]);
      }
    }
  }
  if (table.overflow_column.empty()) {
    FUZZ_CHECK(table.overflow.empty());
    FUZZ_CHECK(options.overflow_column.empty());
  } else {
    FUZZ_CHECK(table.overflow.size() == n);
    for (uint8_t flag : table.overflow) FUZZ_CHECK(flag == 0 || flag == 1);
    // A column is one thing: the flag is neither a field nor the IMU id.
    const std::string overflow = Lower(table.overflow_column);
    for (int k = 0; k < 3; ++k) FUZZ_CHECK(overflow != Lower(table.columns[k]));
    FUZZ_CHECK(overflow != Lower(options.imu_column));
  }
}

// What the new fields hold: accelerometer values, the declared unit, the suspected IMU column
// and the skipped rows.
void CheckNewFields(const SampleTable& table, const SamplesCsvOptions& options) {
  const std::size_t n = table.values.size();
  if (options.accel_columns.empty()) {
    FUZZ_CHECK(table.accel.empty());
  } else {
    FUZZ_CHECK(table.accel.size() == n);
    for (const Eigen::Vector3d& a : table.accel) FUZZ_CHECK(a.allFinite());
  }
  const double unit = table.declared_ut_per_value;
  FUZZ_CHECK(unit == 0 || unit == 1 || unit == 1000 || unit == 0.001 || unit == 100 || unit == 0.1);
  if (!table.suspected_imu_column.empty()) {
    FUZZ_CHECK(options.imu_column.empty());
    FUZZ_CHECK(table.suspected_imu_values >= 2 && table.suspected_imu_values <= 16);
  }
  FUZZ_CHECK(table.skipped_rows.size() <= kListedSkippedRows);
  FUZZ_CHECK(table.skipped_row_count >= static_cast<int64_t>(table.skipped_rows.size()));
  if (options.bad_rows == BadRows::kStop) FUZZ_CHECK(table.skipped_row_count == 0);
  if (table.skipped_row_count > 0) {
    FUZZ_CHECK(table.skipped_rows.size() ==
               std::min<std::size_t>(kListedSkippedRows, table.skipped_row_count));
  }
  int64_t previous = table.header_line;
  for (const SkippedRow& row : table.skipped_rows) {
    FUZZ_CHECK(row.line > previous && !row.reason.empty() && IsUtf8(row.reason));
    previous = row.line;
    for (std::size_t i = 0; i < n; ++i) FUZZ_CHECK(table.LineOf(i) != row.line);
  }
}

void CheckNamesAreText(const SampleTable& table) {
  FUZZ_CHECK(IsUtf8(table.source));
  for (const std::string& column : table.columns) FUZZ_CHECK(IsUtf8(column));
  for (const std::string& imu : table.imu_names) FUZZ_CHECK(IsUtf8(imu));
  FUZZ_CHECK(IsUtf8(table.overflow_column));
}

bool SameTable(const SampleTable& a, const SampleTable& b) {
  if (a.values.size() != b.values.size()) return false;
  for (std::size_t i = 0; i < a.values.size(); ++i) {
    // Bitwise: the same text must give the same doubles (and -0 stays -0).
    if (std::memcmp(a.values[i].data(), b.values[i].data(), sizeof(double) * 3) != 0) return false;
    if (a.LineOf(i) != b.LineOf(i)) return false;
  }
  return a.source == b.source && a.columns == b.columns && a.imu == b.imu &&
         a.imu_names == b.imu_names && a.overflow == b.overflow &&
         a.overflow_column == b.overflow_column && a.header_line == b.header_line &&
         a.separator == b.separator;
}

// The names the table reports, given back as the options (what `apply` reads a file with),
// find the same columns: the same table.
void CheckNamesFindTheSameColumns(const std::string& text, SamplesCsvOptions options,
                                  const SampleTable& table) {
  options.columns.assign(table.columns.begin(), table.columns.end());
  options.overflow_column = table.overflow_column;
  std::istringstream stream(text);
  SampleTable again;
  const Status status = ReadSamplesCsv(stream, table.source, options, &again);
  FUZZ_CHECK(status.ok());
  FUZZ_CHECK(SameTable(table, again));
}

// The text as a file of exactly its size, read by ReadSamplesCsvFile: a memfd, so that no
// directory is touched, named by its /proc path, which open() accepts.
Status ReadAsFile(const std::string& text, const SamplesCsvOptions& options, std::string* path,
                  SampleTable* table) {
  const int fd = memfd_create("samples.csv", MFD_CLOEXEC);
  FUZZ_CHECK(fd >= 0);
  std::size_t written = 0;
  while (written < text.size()) {
    const ssize_t n = write(fd, text.data() + written, text.size() - written);
    FUZZ_CHECK(n > 0);
    written += static_cast<std::size_t>(n);
  }
  *path = "/proc/self/fd/" + std::to_string(fd);
  const Status status = ReadSamplesCsvFile(*path, options, table);
  close(fd);
  return status;
}

// The second reading (SkippingOptions); `stopped` is the first reading's table when it read.
void ReadSkipping(const std::string& text, uint8_t byte, const SamplesCsvOptions& stop_options,
                  const std::string& path, const SampleTable* stopped) {
  const SamplesCsvOptions options = SkippingOptions(byte, stop_options);
  SampleTable table;
  const Status status = ReadSamplesCsvText(text, path, options, &table);
  fuzz::CheckStatus(status);
  FUZZ_CHECK(status.ok() || status.code() == Status::Code::kBadInput);
  if (!status.ok()) {
    FUZZ_CHECK(status.message().compare(0, path.size(), path) == 0);
    // What read with bad rows stopping reads with them skipped, if it asks the same columns.
    FUZZ_CHECK(stopped == nullptr || options.columns != stop_options.columns ||
               !options.accel_columns.empty());
    return;
  }
  CheckTable(table, options, path);
  CheckNewFields(table, options);
  CheckNamesAreText(table);
  if (stopped != nullptr && options.columns == stop_options.columns &&
      options.accel_columns.empty()) {
    FUZZ_CHECK(table.skipped_row_count == 0);
    FUZZ_CHECK(SameTable(*stopped, table));
  }
}

}  // namespace
}  // namespace ironfit

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  using namespace ironfit;
  if (size < 1) return 0;
  const SamplesCsvOptions options = OptionsFromByte(data[0]);
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);

  std::string path;
  SampleTable from_file;
  const Status file_status = ReadAsFile(text, options, &path, &from_file);

  // The same bytes as a stream, under the same name so that messages compare.
  // Through the stream reader of io/samples_reader.h, as the file is read: both then add the
  // same hints (a CSV that looks like a MotionCal stream says so).
  std::istringstream stream(text);
  SampleTable table;
  SamplesCsvOptions as_csv = options;
  as_csv.format = SamplesFormat::kCsv;
  const Status status = ReadSamplesStream(stream, path, as_csv, &table);
  fuzz::CheckStatus(status);
  FUZZ_CHECK(status.ok() || status.code() == Status::Code::kBadInput);
  FUZZ_CHECK(status.code() == file_status.code());
  FUZZ_CHECK(status.message() == file_status.message());
  if (!status.ok()) {
    FUZZ_CHECK(status.message().compare(0, path.size(), path) == 0);
    ReadSkipping(text, data[0], options, path, nullptr);
    return 0;
  }
  CheckTable(table, options, path);
  CheckNewFields(table, options);
  CheckNamesAreText(table);
  FUZZ_CHECK(SameTable(table, from_file));
  CheckNamesFindTheSameColumns(text, options, table);
  ReadSkipping(text, data[0], options, path, &table);
  return 0;
}
