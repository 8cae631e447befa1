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

// The last line of a file that has no line end: the row a logger was writing when it was
// unplugged, or that is still being written, unless it shows that it is whole.
struct FinalLine {
  const char* start = nullptr;  // Where it starts in the text; nullptr when the text ends in \n.
  // Not empty when the line parses but looks cut off (see FindFinalLine): why.
  std::string cut_reason;
};

// The final line of the rows after the header, judged by the rule of io/samples_csv.h: it
// looks cut off when its last field has fewer decimals than the last field of every one of the
// (up to kRowsBeforeFinal) rows before it.
inline constexpr int kRowsBeforeFinal = 16;
FinalLine FindFinalLine(std::string_view rows, const CsvHeader& header);

// Up to this many different values of a column suspected to be a sensor id are collected.
inline constexpr std::size_t kMaxSuspectedImuValues = 16;

// One range's rows. Values go straight into the table's storage, from `slots` on (one slot was
// reserved for each line of the range); line numbers are counted from the start of the range
// and made absolute when the parts are joined.
struct RowsPart {
  Eigen::Vector3d* slots = nullptr;
  std::size_t rows = 0;
  std::vector<int64_t> lines;  // Relative line of each row; filled only once a line is skipped.
  bool skipped_a_line = false;
  std::vector<Eigen::Vector3d> accel;  // One per row with --accel_columns.
  std::vector<uint32_t> imu;           // Index into imu_names, local to the part.
  std::vector<std::string> imu_names;
  std::unordered_map<std::string, uint32_t> imu_ids;
  std::vector<uint8_t> overflow;
  // The different values of the suspected IMU column, while there are no more than
  // kMaxSuspectedImuValues; too_many once there are.
  std::vector<std::string> suspect_values;
  bool suspect_too_many = false;
  // Bad rows skipped (BadRows::kSkip): all counted, the first kListedSkippedRows kept, with
  // relative lines.
  int64_t skipped_rows = 0;
  std::vector<SkippedRow> skipped;
  std::vector<std::string_view> fields;  // Scratch.
  std::string unquoted;                  // Scratch: fields of a quoted row (SplitRow).
  int64_t line_count = 0;
  bool failed = false;
  bool fatal = false;      // Not a bad row: the file is no good (skipping does not help).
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
  // The row that failed is skipped instead: counted, listed while the list is short.
  void SkipFailedRow() {
    failed = false;
    ++skipped_rows;
    if (skipped.size() < kListedSkippedRows) skipped.push_back({error_line, std::move(error)});
    error.clear();
    Skip();
  }
};

class RowParser {
 public:
  RowParser(const CsvHeader& header, const SamplesCsvOptions& options)
      : header_(header), options_(options) {}

  // The rows of text (whole lines) into part; stops at the first malformed one, or skips it
  // (BadRows::kSkip). `final` is the file's last line when it lies in this range.
  void ParseRange(std::string_view text, const FinalLine& final, RowsPart* part) const;

 private:
  // false with part->error set when the row is malformed; nothing is kept of it then.
  bool ParseRow(std::string_view row, int64_t line, RowsPart* part) const;
  // The last line without a line end: a row that fails, or looks cut off, says so.
  bool ParseFinalRow(std::string_view row, int64_t line, const FinalLine& final,
                     RowsPart* part) const;
  // The fast path: true when the text at *cursor is a row of three plain numbers that pass
  // every check, stored, with *cursor moved past its line end; false (nothing stored, nothing
  // moved) for anything else, which ParseRow then handles and explains.
  bool ParseSimpleRow(const char** cursor, const char* end, int64_t line, RowsPart* part) const;
  // The three field values of a row split into part->fields.
  bool ParseFields(int64_t line, RowsPart* part, Eigen::Vector3d* value) const;
  bool ParseAccel(int64_t line, RowsPart* part, Eigen::Vector3d* accel) const;
  // Checks the row's IMU id; *id is the id, *known its index if the part has seen it, else -1.
  bool CheckImuId(int64_t line, RowsPart* part, std::string* id, int64_t* known) const;
  // The id into the part, once the whole row is good.
  bool AddImuId(int64_t line, std::string id, int64_t known, RowsPart* part) const;
  bool ParseOverflowFlag(int64_t line, RowsPart* part, uint8_t* flag) const;
  void CollectSuspectedImu(RowsPart* part) const;
  // The fields no other check reads are text too: apply writes them back as they are.
  bool CheckText(std::string_view row, int64_t line, RowsPart* part) const;

  const CsvHeader& header_;
  const SamplesCsvOptions& options_;
};

}  // namespace csv
}  // namespace ironfit

#endif  // IRONFIT_IO_CSV_ROWS_H_
