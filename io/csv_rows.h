// The samples CSV reader's rows (io/samples_csv.h): a range of whole lines after the header
// parsed into samples, the IMU each belongs to and its overflow flag, stopping at the first
// line that is no good. Each range is parsed on its own (one per thread) into a RowsPart, which
// io/samples_csv.cc joins.
#ifndef IRONFIT_IO_CSV_ROWS_H_
#define IRONFIT_IO_CSV_ROWS_H_

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "io/csv_header.h"
#include "io/samples_csv.h"

namespace ironfit {
namespace csv {

// More different IMU ids than any rig has: the column is not a sensor id.
inline constexpr std::size_t kMaxImus = 256;

// One range's rows. Values go straight into the table's storage, from `slots` on (one slot was
// reserved for each line of the range); line numbers are counted from the start of the range
// and made absolute when the parts are joined.
struct RowsPart {
  Eigen::Vector3d* slots = nullptr;
  std::size_t rows = 0;
  std::vector<int64_t> lines;  // Relative line of each row; filled only once a line is skipped.
  bool skipped_a_line = false;
  std::vector<uint32_t> imu;  // Index into imu_names, local to the part.
  std::vector<std::string> imu_names;
  std::unordered_map<std::string, uint32_t> imu_ids;
  std::vector<uint8_t> overflow;
  std::vector<std::string_view> fields;  // Scratch.
  int64_t line_count = 0;
  bool failed = false;
  int64_t error_line = 0;  // Relative, like lines.
  std::string error;       // Without "file:line: ".

  void Add(const Eigen::Vector3d& value, int64_t line) {
    slots[rows++] = value;
    if (skipped_a_line) lines.push_back(line);
  }
  // From the first skipped line on, rows are no longer consecutive lines: record them all.
  void Skip() {
    if (skipped_a_line) return;
    skipped_a_line = true;
    lines.reserve(rows + 1024);
    for (std::size_t k = 0; k < rows; ++k) lines.push_back(static_cast<int64_t>(k) + 1);
  }
  bool Fail(int64_t line, std::string message) {
    failed = true;
    error_line = line;
    error = std::move(message);
    return false;
  }
};

class RowParser {
 public:
  RowParser(const CsvHeader& header, const SamplesCsvOptions& options)
      : header_(header), options_(options) {}

  // The rows of text (whole lines) into part; stops at the first malformed one.
  void ParseRange(std::string_view text, RowsPart* part) const;

 private:
  // false with part->error set when the row is malformed.
  bool ParseRow(std::string_view row, int64_t line, RowsPart* part) const;
  // The fast path: true when the text at *cursor is a row of three plain numbers that pass
  // every check, stored, with *cursor moved past its line end; false (nothing stored, nothing
  // moved) for anything else, which ParseRow then handles and explains.
  bool ParseSimpleRow(const char** cursor, const char* end, int64_t line, RowsPart* part) const;
  // The three field values of a row split into part->fields.
  bool ParseFields(int64_t line, RowsPart* part, Eigen::Vector3d* value) const;
  bool AddImuId(int64_t line, RowsPart* part) const;
  bool AddOverflowFlag(int64_t line, RowsPart* part) const;
  // The fields no other check reads are text too: apply writes them back as they are.
  bool CheckText(std::string_view row, int64_t line, RowsPart* part) const;

  const CsvHeader& header_;
  const SamplesCsvOptions& options_;
};

}  // namespace csv
}  // namespace ironfit

#endif  // IRONFIT_IO_CSV_ROWS_H_
