// The samples CSV reader's header (io/samples_csv.h): finding the header line, and resolving
// from it and the options which columns hold the field, the IMU id and the overflow flag.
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
  int64_t line = 0;      // 1-based.
  char separator = ',';  // ',', ';', '\t', or kWhitespace.
  std::size_t field_count = 0;
  std::vector<std::string> names;  // Trimmed, as written; well-formed UTF-8.
  std::array<std::size_t, 3> field_index = {0, 0, 0};
  std::ptrdiff_t imu_index = -1;       // -1: no IMU column.
  std::ptrdiff_t overflow_index = -1;  // -1: no overflow column.
  uint32_t overflow_mask = 0;          // 0: any non-zero value is an overflow.
  // The common file of just three field columns, separated by commas: rows are then first
  // tried by the fast path, which is as fast as a bare parse.
  bool simple_rows = false;

  const std::string& field_name(int k) const { return names[field_index[k]]; }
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
