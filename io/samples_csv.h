// Reading magnetometer samples from CSV (docs/cli.md, "Input: the samples CSV").
//
// Columns. A header line names the columns; the three field columns are chosen by name
// (--columns, or x,y,z, or one unambiguous set of common aliases such as mx,my,mz or phyphox's
// "Magnetic field x"), compared regardless of case, of spaces around the name given, and of a
// unit in parentheses or brackets after the header's name ("x (µT)" is found as x). A unit the
// three field names agree on (µT, uT, mT, nT, G, gauss, mG) sets
// SampleTable::declared_ut_per_value. A first line of numbers means no header: it is the first
// row, columns are numbered from 1 (and named "1", "2", ... in the table), three columns are
// x, y, z, and with more --columns must say which, by number. Every flag that names a column
// (--columns, --accel_columns, --imu_column, --hofl_column) takes a name or a number from 1; a
// header name that is itself a number is matched as a name first.
//
// Text. Separators: comma, semicolon, tab or runs of spaces, detected from the header (for a
// first line of numbers, semicolon and tab before comma); with a separator other than the
// comma, a decimal comma is accepted. Fields may be quoted as RFC 4180 says (`"c,d"` is one
// field, `"a""b"` is a"b; a quoted field does not span lines); only rows holding a quote take
// that slower path. `#` comments, blank lines, CRLF and a UTF-8 byte-order mark are accepted.
// The header and every data row must be well-formed UTF-8 (common/utf8.h; comments may hold
// anything): names are written back as they are, into the report, the calibration file and
// apply's output, where they must match the file again. Lines that end in a bare CR are
// refused with a message that says so.
//
// Bad rows. A row that is not a number in a field or accelerometer column, an IMU id that is
// not text, a bad overflow flag, another number of fields: under BadRows::kStop (the default)
// the read stops with a message naming file, line and column; under kSkip the row is left out,
// counted and listed (SampleTable::skipped_rows). Problems of the file rather than of a row
// (the header, more than 256 IMU ids) stop the read either way.
//
// The last line without a line end is the row a logger was writing when it was unplugged, or
// that it is still writing. It is a bad row (with "looks cut off" and, under stop, the advice
// of --bad_rows=skip) when it does not parse, or when its last field has fewer decimals than
// the last field of every one of the up to 16 rows before it ("4.0095" after rows of
// "4.009552"). A whole last row without a line end, as hand-made files have, is read; the rule
// refuses such a row only when it has fewer decimals than all the rows before it, and cannot
// see a cut in a file whose numbers have varying decimals (the shortest that round-trip) when
// the cut leaves as many as the fewest, nor in whole counts.
//
// Also: --accel_columns reads three more number columns into SampleTable::accel; without
// --imu_column a column named like a sensor id (I, instance, imu, id, sensor, device_id) with
// 2..16 different values is named in SampleTable::suspected_imu_column.
#ifndef IRONFIT_IO_SAMPLES_CSV_H_
#define IRONFIT_IO_SAMPLES_CSV_H_

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <iosfwd>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "common/status.h"

namespace ironfit {

// Which reader reads a samples file (--format); kAuto decides by content (io/samples_reader.h).
enum class SamplesFormat { kAuto, kCsv, kMotionCal, kUlog };

// What a reader does with a row it cannot read (--bad_rows): stop with the row's message, or
// skip it, counted and listed (SampleTable::skipped_rows).
enum class BadRows { kStop, kSkip };

struct SamplesCsvOptions {
  SamplesFormat format = SamplesFormat::kAuto;
  BadRows bad_rows = BadRows::kStop;
  // The three field columns; empty: x,y,z or an unambiguous alias set.
  std::vector<std::string> columns;
  // Three accelerometer columns kept with the samples (SampleTable::accel); empty: none.
  std::vector<std::string> accel_columns;
  // ULog: the topic that holds the field ("sensor_mag", "sensor_combined"); empty: the first
  // of those the log has.
  std::string topic;
  // A column naming the sensor a row belongs to; empty: all rows are one IMU.
  std::string imu_column;
  // A column with the AK8963 overflow flag: "hofl" (0/1) or "st2" (the status byte, HOFL =
  // bit 3). Empty with find_overflow_column: a column named hofl or st2 is used if present.
  std::string overflow_column;
  bool find_overflow_column = false;
  // Raw counts: each field value must be an integer within [min_value, max_value].
  bool integers_only = false;
  double min_value = -std::numeric_limits<double>::infinity();
  double max_value = std::numeric_limits<double>::infinity();
  // For messages about the range, e.g. "the AK8963's 16-bit output".
  std::string range_description;

  Status Check() const;
};

// A row a reader skipped under BadRows::kSkip.
struct SkippedRow {
  int64_t line = 0;    // 1-based.
  std::string reason;  // The message stop would have given, without "file:line: ".
};

// SampleTable::skipped_rows lists at most this many; skipped_row_count counts them all.
inline constexpr std::size_t kListedSkippedRows = 5;

struct SampleTable {
  // The reader that read the file: "csv", "motioncal" or "ulog".
  std::string format = "csv";
  // µT per value as written, when the format itself says so (MotionCal: 0.1, ULog's gauss:
  // 100, a CSV header naming "(µT)": 1); 0 when only the sensor flags can say.
  double declared_ut_per_value = 0.0;
  // File name as given ("-" reads as "stdin"), with control characters and bytes that are not
  // UTF-8 shown as \xNN (PrintableUtf8): it goes into reports and the JSON file, which must be
  // UTF-8, and a file system's names are bytes.
  std::string source;
  std::array<std::string, 3> columns;   // Header names of the field columns used, as written.
  std::vector<Eigen::Vector3d> values;  // Field values as written in the file.
  // 1-based line of each sample; empty when the samples are consecutive lines from
  // first_line on (no comment or blank line among them), the common case, which spares 8 bytes
  // a sample. Use LineOf.
  std::vector<int64_t> lines;
  int64_t first_line = 0;
  std::vector<uint32_t> imu;           // Index into imu_names; empty without an IMU column.
  std::vector<std::string> imu_names;  // In order of first appearance.
  std::vector<uint8_t> overflow;       // 1 where the overflow flag is set; empty without one.
  std::string overflow_column;         // The overflow column used, if any.
  // Per imu_names entry: the sensor's device id where the format has one (ULog sensor_mag
  // device_id), −1 where not; empty for formats without.
  std::vector<int64_t> imu_device_ids;
  // Accelerometer and gyroscope values of each sample, when the file has them (MotionCal, ULog,
  // --accel_columns); empty otherwise. accel_unit and gyro_unit say in what: "g", "m/s²",
  // "°/s", "rad/s", or "" for a CSV column's unknown unit.
  std::vector<Eigen::Vector3d> accel;
  std::vector<Eigen::Vector3d> gyro;
  std::string accel_unit;
  std::string gyro_unit;
  // Rows skipped under BadRows::kSkip: all counted, the first kListedSkippedRows listed.
  int64_t skipped_row_count = 0;
  std::vector<SkippedRow> skipped_rows;
  // Lines that are not samples and not errors in their format, skipped and counted (MotionCal's
  // Cal1:, Cal2: and text lines).
  int64_t other_lines = 0;
  // Without --imu_column: a column whose name and values look like a sensor id (I, instance,
  // imu, id, sensor, device_id with 2..16 distinct values), for a warning; "" when none.
  std::string suspected_imu_column;
  std::size_t suspected_imu_values = 0;
  int64_t header_line = 0;  // 1-based line of the header; 0 without one.
  char separator = ',';     // ',', ';', '\t', or ' ' for runs of spaces and tabs.

  int64_t LineOf(std::size_t row) const {
    return lines.empty() ? first_line + static_cast<int64_t>(row) : lines[row];
  }
};

// Whether a field value meets the rule `options` hold for the sensor (CsvOptionsForSensor): a
// whole count within the register's range, or a field some magnetometer could measure. Inline:
// the reader tests every value of every row.
inline bool MeetsValueRule(double value, const SamplesCsvOptions& options) {
  return !(options.integers_only && value != std::floor(value)) && value >= options.min_value &&
         value <= options.max_value;
}
// What is wrong with a value that does not meet it, after `quoted`, the value as written:
// "'230.5' is not a whole count (…)", "'40000' is outside -32768..32767, …".
std::string ValueRuleProblem(double value, const std::string& quoted,
                             const SamplesCsvOptions& options);

// source_name is used in messages. On error the table is left unspecified.
Status ReadSamplesCsv(std::istream& in, const std::string& source_name,
                      const SamplesCsvOptions& options, SampleTable* table);
// The same, keeping the text read (for a writer that repeats the rows); an endless stream is
// read only up to its first line too long for a row.
Status ReadSamplesCsv(std::istream& in, const std::string& source_name,
                      const SamplesCsvOptions& options, std::string* text, SampleTable* table);
// The same, of a text already in memory (io/samples_reader.h reads files and streams).
Status ReadSamplesCsvText(std::string_view text, const std::string& source_name,
                          const SamplesCsvOptions& options, SampleTable* table);
// "-" reads standard input. ReadSamplesFile (io/samples_reader.h) with the format CSV.
Status ReadSamplesCsvFile(const std::string& path, const SamplesCsvOptions& options,
                          SampleTable* table);

}  // namespace ironfit

#endif  // IRONFIT_IO_SAMPLES_CSV_H_
