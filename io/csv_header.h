// The samples CSV reader's header (io/samples_csv.h): finding the header line (or a first line
// of numbers: no header, columns numbered from 1), and resolving from it and the options which
// columns hold the field, the accelerometer, the IMU id and the overflow flag, the unit the
// field columns' names declare, and a column that looks like a sensor id.
#ifndef IRONFIT_IO_CSV_HEADER_H_
#define IRONFIT_IO_CSV_HEADER_H_

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "common/status.h"
#include "io/samples_csv.h"

namespace ironfit {
namespace csv {

// "source:line: message", the form of every message about a line of the file.
inline Status LineError(const std::string& source, int64_t line, const std::string& message) {
  return Status::BadInput(source + ":" + std::to_string(line) + ": " + message);
}

struct CsvHeader {
  int64_t line = 0;        // 1-based; without a header, the line of the first row.
  std::size_t offset = 0;  // Where that line starts in the text.
  // false: the first line holds numbers and is the first row; names are then "1", "2", ...
  bool named = true;
  char separator = ',';  // ',', ';', '\t', or kWhitespace.
  std::size_t field_count = 0;
  std::vector<std::string> names;  // Trimmed, unquoted, as written; well-formed UTF-8.
  std::array<std::size_t, 3> field_index = {0, 0, 0};
  bool has_accel = false;
  std::array<std::size_t, 3> accel_index = {0, 0, 0};
  std::ptrdiff_t imu_index = -1;       // -1: no IMU column.
  std::ptrdiff_t overflow_index = -1;  // -1: no overflow column.
  uint32_t overflow_mask = 0;          // 0: any non-zero value is an overflow.
  // Without --imu_column, a column named like a sensor id (SampleTable::suspected_imu_column).
  std::ptrdiff_t suspect_imu_index = -1;
  // µT per value, from a unit all three field columns' names give ("x (µT)"); 0: none.
  double declared_ut_per_value = 0.0;
  // The common file of just three field columns, separated by commas: rows are then first
  // tried by the fast path, which is as fast as a bare parse.
  bool simple_rows = false;

  const std::string& field_name(int k) const { return names[field_index[k]]; }
  const std::string& accel_name(int k) const { return names[accel_index[k]]; }
  // The lines before the first row: the header's, or those before the first row.
  int64_t lines_before_rows() const { return named ? line : line - 1; }
  std::string overflow_name() const { return overflow_index < 0 ? "" : names[overflow_index]; }
};

// Looks for the header, the first line that is neither blank nor a comment, in text (without
// a byte-order mark) from offset *begin on, *line lines having been read before it, and parses
// it into *header: an error (messages start with `source`) for a header, or a line before it,
// that is no good. Found, *line is its number and *begin the offset after it; not found, they
// are where the text ends, so that a longer text can be searched on from there.
Status FindCsvHeader(std::string_view text, const std::string& source,
                     const SamplesCsvOptions& options, int64_t* line, std::size_t* begin,
                     bool* found, CsvHeader* header);

}  // namespace csv
}  // namespace ironfit

#endif  // IRONFIT_IO_CSV_HEADER_H_
