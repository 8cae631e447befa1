// Reading magnetometer samples from CSV.
//
// A header line names the columns; the three field columns are chosen by name (--columns, or
// x,y,z, or one unambiguous set of common aliases such as mx,my,mz). Separators: comma,
// semicolon, tab or runs of spaces, detected from the header; with a separator other than the
// comma, a decimal comma is accepted. `#` comments, blank lines, CRLF, a UTF-8 byte-order mark
// and surrounding quotes are accepted; everything else that is not a number in a field column
// stops the read with an error naming file, line and column, as does an IMU id that is not
// text (control characters). The header and every data row must be well-formed UTF-8
// (common/utf8.h; comments may hold anything): names are written back as they are, into the
// report, the calibration file and apply's output, where they must match the file again. Lines
// that end in a bare CR are refused with a message that says so.
#ifndef IRONFIT_IO_SAMPLES_CSV_H_
#define IRONFIT_IO_SAMPLES_CSV_H_

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <iosfwd>
#include <limits>
#include <string>
#include <vector>

#include "common/status.h"

namespace ironfit {

struct SamplesCsvOptions {
  // The three field columns; empty: x,y,z or an unambiguous alias set.
  std::vector<std::string> columns;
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

struct SampleTable {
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
  int64_t header_line = 0;             // 1-based line of the header.
  char separator = ',';                // ',', ';', '\t', or ' ' for runs of spaces and tabs.

  int64_t LineOf(std::size_t row) const {
    return lines.empty() ? first_line + static_cast<int64_t>(row) : lines[row];
  }
};

// source_name is used in messages. On error the table is left unspecified.
Status ReadSamplesCsv(std::istream& in, const std::string& source_name,
                      const SamplesCsvOptions& options, SampleTable* table);
// The same, keeping the text read (for a writer that repeats the rows); an endless stream is
// read only up to its first line too long for a row.
Status ReadSamplesCsv(std::istream& in, const std::string& source_name,
                      const SamplesCsvOptions& options, std::string* text, SampleTable* table);
// "-" reads standard input.
Status ReadSamplesCsvFile(const std::string& path, const SamplesCsvOptions& options,
                          SampleTable* table);

}  // namespace ironfit

#endif  // IRONFIT_IO_SAMPLES_CSV_H_
