// The reader's driver: the whole text at once (a file read whole by io/samples_reader.cc, or a
// stream read to its end), the header (io/csv_header.h), the rows in ranges on
// ParallelThreads() threads (io/csv_rows.h), and the ranges joined in order.
#include "io/samples_csv.h"

#include <algorithm>
#include <iostream>
#include <sstream>
#include <string_view>
#include <unordered_map>

#include "common/count_newlines.h"
#include "common/parallel_for.h"
#include "common/stage_timer.h"
#include "common/utf8.h"
#include "io/csv_header.h"
#include "io/csv_rows.h"
#include "io/csv_tokens.h"

namespace ironfit {

std::string ValueRuleProblem(double value, const std::string& quoted,
                             const SamplesCsvOptions& options) {
  std::ostringstream message;
  if (options.integers_only && value != std::floor(value)) {
    message << quoted << " is not a whole count";
    if (!options.range_description.empty()) message << " (" << options.range_description << ")";
  } else {
    message << quoted << " is outside " << options.min_value << ".." << options.max_value;
    if (!options.range_description.empty()) message << ", " << options.range_description;
  }
  return message.str();
}
namespace {

using csv::CsvHeader;
using csv::RowsPart;

// A range of rows is worth a thread from this many bytes on.
constexpr std::size_t kBytesPerThread = 1 << 20;

// The rows after the header cut into about equal ranges at line ends, one per thread.
std::vector<std::string_view> CutIntoRanges(std::string_view rows) {
  const int threads = ParallelForThreads(rows.size(), ParallelThreads(), kBytesPerThread);
  std::vector<std::string_view> ranges;
  std::size_t start = 0;
  for (int t = 0; t < threads; ++t) {
    std::size_t end = t + 1 == threads ? rows.size() : (rows.size() * (t + 1)) / threads;
    if (end < rows.size()) {
      end = rows.find('\n', std::max(end, start));
      end = end == std::string_view::npos ? rows.size() : end + 1;
    }
    ranges.push_back(rows.substr(start, end - start));
    start = end;
  }
  return ranges;
}

// Runs body(k) for each range k, each range on a thread of its own.
template <typename Body>
void ForEachRange(std::size_t ranges, Body body) {
  ParallelFor(
      ranges, static_cast<int>(ranges),
      [&body](int, std::size_t begin, std::size_t end) {
        for (std::size_t k = begin; k < end; ++k) body(k);
      },
      /*min_per_thread=*/1);
}

class Reader {
 public:
  Reader(const std::string& source, const SamplesCsvOptions& options, SampleTable* table)
      : source_(PrintableUtf8(source)), options_(options), table_(table) {}

  Status Read(std::string_view text);

 private:
  // The parts' rows into the table, in order: the first error in the file wins, rows close up
  // over skipped lines, line numbers become absolute, and IMU names keep their order of first
  // appearance.
  Status Join(const std::vector<RowsPart>& parts, const std::vector<std::size_t>& first_slot);
  // A part's skipped rows into the table: counted, listed while the list is short.
  void JoinSkipped(const RowsPart& part, int64_t line_offset);
  // The suspected IMU column, when its values in all parts are few enough.
  void JoinSuspectedImu(const std::vector<RowsPart>& parts);
  Status NoSamples() const;

  // The name as messages, reports and the calibration file show it: a file system's names are
  // bytes, and what is not text is shown escaped rather than refused.
  const std::string source_;
  const SamplesCsvOptions& options_;
  SampleTable* table_;
  CsvHeader header_;
};

Status Reader::Read(std::string_view text) {
  StageTimer timer("ReadSamplesCsv");
  table_->source = source_;
  text = csv::WithoutByteOrderMark(text);
  int64_t line = 0;
  std::size_t begin = 0;
  bool have_header = false;
  Status status = FindCsvHeader(text, source_, options_, &line, &begin, &have_header, &header_);
  if (!status.ok()) return status;
  if (!have_header) {
    // "empty file" either way (no data); a file of comments says so, for it is not 0 bytes.
    return Status::BadInput(source_ + (text.empty() ? ": empty file: no header line and no samples"
                                                    : ": empty file: only blank lines and # "
                                                      "comments, no header line and no samples"));
  }
  table_->separator = header_.separator;
  table_->header_line = header_.named ? header_.line : 0;
  table_->declared_ut_per_value = header_.declared_ut_per_value;
  for (int k = 0; k < 3; ++k) table_->columns[k] = header_.field_name(k);
  table_->overflow_column = header_.overflow_name();
  if (header_.has_accel) table_->accel_unit = "";
  if (!header_.named) begin = header_.offset;  // The first line is the first row.

  const std::string_view rows = text.substr(begin);
  const std::vector<std::string_view> ranges = CutIntoRanges(rows);
  // One slot per line of each range: a row can take no more. The slots are not touched until
  // a row is written (Eigen leaves its vectors uninitialised), so this costs no memory traffic.
  std::vector<std::size_t> lines_in_range(ranges.size(), 0);
  ForEachRange(ranges.size(), [&ranges, &lines_in_range](std::size_t k) {
    const std::string_view range = ranges[k];
    lines_in_range[k] = CountNewlines(range);
    if (!range.empty() && range.back() != '\n') ++lines_in_range[k];
  });
  std::vector<std::size_t> first_slot(ranges.size() + 1, 0);
  for (std::size_t k = 0; k < ranges.size(); ++k) {
    first_slot[k + 1] = first_slot[k] + lines_in_range[k];
  }
  const csv::FinalLine final = csv::FindFinalLine(rows, header_);
  timer.Stage("header and line count");

  table_->values.resize(first_slot.back());
  std::vector<RowsPart> parts(ranges.size());
  for (std::size_t k = 0; k < ranges.size(); ++k) {
    parts[k].slots = table_->values.data() + first_slot[k];
  }
  const csv::RowParser parser(header_, options_);
  const csv::FinalLine none;
  ForEachRange(ranges.size(), [&](std::size_t k) {
    parser.ParseRange(ranges[k], k + 1 == ranges.size() ? final : none, &parts[k]);
  });
  timer.Stage("rows");
  status = Join(parts, first_slot);
  timer.Stage("join");
  return status;
}

Status Reader::Join(const std::vector<RowsPart>& parts,
                    const std::vector<std::size_t>& first_slot) {
  const int64_t rows_after = header_.lines_before_rows();
  int64_t line_offset = rows_after;
  bool regular = true;
  for (const RowsPart& part : parts) {
    if (part.failed) return csv::LineError(source_, line_offset + part.error_line, part.error);
    line_offset += part.line_count;
    regular = regular && !part.skipped_a_line;
  }
  table_->first_line = rows_after + 1;
  std::size_t joined = 0;
  std::unordered_map<std::string, uint32_t> imu_ids;
  line_offset = rows_after;
  for (std::size_t t = 0; t < parts.size(); ++t) {
    const RowsPart& part = parts[t];
    if (first_slot[t] != joined) {
      std::copy(part.slots, part.slots + part.rows, table_->values.begin() + joined);
    }
    if (!regular) {
      if (part.skipped_a_line) {
        for (int64_t relative : part.lines) table_->lines.push_back(line_offset + relative);
      } else {
        for (std::size_t k = 0; k < part.rows; ++k) {
          table_->lines.push_back(line_offset + 1 + static_cast<int64_t>(k));
        }
      }
    }
    JoinSkipped(part, line_offset);
    joined += part.rows;
    line_offset += part.line_count;
    table_->overflow.insert(table_->overflow.end(), part.overflow.begin(), part.overflow.end());
    table_->accel.insert(table_->accel.end(), part.accel.begin(), part.accel.end());
    std::vector<uint32_t> global(part.imu_names.size());
    for (std::size_t k = 0; k < part.imu_names.size(); ++k) {
      auto [it, inserted] =
          imu_ids.emplace(part.imu_names[k], static_cast<uint32_t>(table_->imu_names.size()));
      if (inserted) table_->imu_names.push_back(part.imu_names[k]);
      global[k] = it->second;
    }
    if (table_->imu_names.size() > csv::kMaxImus) {
      return Status::BadInput(source_ + ": column " + QuoteForMessage(options_.imu_column) +
                              " has more than " + std::to_string(csv::kMaxImus) +
                              " different values: is it a sensor id?");
    }
    for (uint32_t local : part.imu) table_->imu.push_back(global[local]);
  }
  table_->values.resize(joined);
  JoinSuspectedImu(parts);
  if (table_->values.empty()) return NoSamples();
  if (table_->values.size() > std::numeric_limits<uint32_t>::max()) {
    return Status::BadInput(source_ + ": more than 4294967295 samples: split the file");
  }
  return Status::Ok();
}

void Reader::JoinSkipped(const RowsPart& part, int64_t line_offset) {
  table_->skipped_row_count += part.skipped_rows;
  for (const SkippedRow& row : part.skipped) {
    if (table_->skipped_rows.size() == kListedSkippedRows) break;
    table_->skipped_rows.push_back({line_offset + row.line, row.reason});
  }
}

void Reader::JoinSuspectedImu(const std::vector<RowsPart>& parts) {
  if (header_.suspect_imu_index < 0) return;
  std::vector<std::string> values;
  for (const RowsPart& part : parts) {
    if (part.suspect_too_many) return;
    for (const std::string& value : part.suspect_values) {
      if (std::find(values.begin(), values.end(), value) == values.end()) values.push_back(value);
    }
  }
  if (values.size() >= 2 && values.size() <= csv::kMaxSuspectedImuValues) {
    table_->suspected_imu_column = header_.names[header_.suspect_imu_index];
    table_->suspected_imu_values = values.size();
  }
}

Status Reader::NoSamples() const {
  if (table_->skipped_row_count == 0) {
    return Status::BadInput(source_ + ": has a header but no samples");
  }
  const SkippedRow& first = table_->skipped_rows.front();
  return Status::BadInput(source_ + ": no samples: all " +
                          std::to_string(table_->skipped_row_count) +
                          " rows were skipped as bad (the first, line " +
                          std::to_string(first.line) + ": " + first.reason + ")");
}

// A name given for a column must be one a header can hold: text (the header is refused
// otherwise), so that the message says what is wrong rather than that no column matches.
Status CheckColumnName(const std::string& flag, const std::string& name) {
  if (IsUtf8(name)) return Status::Ok();
  return Status::BadInput(flag + ": " + QuoteForMessage(name) +
                          " is not UTF-8 text, as a column name must be");
}

// Three column names or numbers for a flag (--columns, --accel_columns), or none; spaces
// around them do not count, as the header lookup ignores them (and case).
Status CheckThreeColumns(const std::string& flag, const std::vector<std::string>& names) {
  if (names.empty()) return Status::Ok();
  if (names.size() != 3) {
    return Status::BadInput(flag + " needs three column names or numbers, such as x,y,z or 2,3,4");
  }
  for (const std::string& name : names) {
    if (csv::Trim(name).empty()) return Status::BadInput(flag + ": empty column name");
  }
  for (const std::string& name : names) {
    const Status status = CheckColumnName(flag, name);
    if (!status.ok()) return status;
  }
  const std::string a = csv::Lower(csv::Trim(names[0])), b = csv::Lower(csv::Trim(names[1])),
                    c = csv::Lower(csv::Trim(names[2]));
  if (a == b || a == c || b == c) return Status::BadInput(flag + " names a column twice");
  return Status::Ok();
}

}  // namespace

Status SamplesCsvOptions::Check() const {
  Status status = CheckThreeColumns("--columns", columns);
  if (status.ok()) status = CheckThreeColumns("--accel_columns", accel_columns);
  if (!status.ok()) return status;
  for (const auto& [flag, name] :
       {std::pair<std::string, const std::string*>("--imu_column", &imu_column),
        {"--hofl_column", &overflow_column}}) {
    status = CheckColumnName(flag, *name);
    if (!status.ok()) return status;
  }
  if (!(min_value <= max_value)) return Status::BadInput("empty range of valid values");
  return Status::Ok();
}

Status ReadSamplesCsv(std::istream& in, const std::string& source_name,
                      const SamplesCsvOptions& options, std::string* text, SampleTable* table) {
  Status status = options.Check();
  if (!status.ok()) return status;
  // The whole input at once: the rows are then parsed on several threads, and the text costs
  // about as much memory as the samples themselves. A stream can be endless (/dev/zero,
  // /dev/urandom, `yes |`): the header is checked as soon as it has arrived, and the read
  // stops at a line longer than any row may be; what was read then fails to parse with the
  // message for its first bad line, as the whole input would.
  text->clear();
  char buffer[1 << 16];
  std::size_t line_start = 0;  // Of the last line read so far.
  // The header search over the whole lines read so far, continued as more arrive.
  const std::string shown_source = PrintableUtf8(source_name);
  CsvHeader probe;
  bool header_seen = false;
  int64_t probe_line = 0;
  std::size_t probe_begin = 0;
  while (in.read(buffer, sizeof(buffer)) || in.gcount() > 0) {
    const std::size_t old_size = text->size();
    text->append(buffer, static_cast<std::size_t>(in.gcount()));
    const std::size_t newline = std::string_view(*text).substr(old_size).rfind('\n');
    if (newline != std::string_view::npos) line_start = old_size + newline + 1;
    if (!header_seen && line_start > 0) {
      const Status header =
          FindCsvHeader(csv::WithoutByteOrderMark(std::string_view(*text).substr(0, line_start)),
                        shown_source, options, &probe_line, &probe_begin, &header_seen, &probe);
      if (!header.ok()) return header;
    }
    if (text->size() - line_start > csv::kMaxLineBytes) break;
  }
  if (in.bad()) return Status::BadInput(shown_source + ": read error");
  *table = SampleTable();
  Reader reader(source_name, options, table);
  return reader.Read(*text);
}

Status ReadSamplesCsv(std::istream& in, const std::string& source_name,
                      const SamplesCsvOptions& options, SampleTable* table) {
  std::string text;
  return ReadSamplesCsv(in, source_name, options, &text, table);
}

Status ReadSamplesCsvText(std::string_view text, const std::string& source_name,
                          const SamplesCsvOptions& options, SampleTable* table) {
  const Status status = options.Check();
  if (!status.ok()) return status;
  *table = SampleTable();
  Reader reader(source_name, options, table);
  return reader.Read(text);
}

}  // namespace ironfit
