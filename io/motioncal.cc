// MotionCal's serial stream (io/motioncal.h), read in one plain pass over its lines: a Raw: line
// is about 40 bytes, std::from_chars reads its nine integers, and the few other lines are only
// counted. The CSV reader's threaded range parsing (io/samples_csv.cc) is not worth its
// complexity here: serial logs are small (115200 baud is about 300 lines a second) and this
// pass reads a million lines in a fraction of a second.
//
// What MotionCal itself accepts (serialdata.c, ascii_parse): after "Raw:", digits with an
// optional leading '-', nine fields separated by ',', the line ended by a carriage return
// (line feeds are ignored); each value is kept as an int16_t (its range check is written with
// && and never fires, so a larger value wraps: refused here instead). "Cal1:" (10 floats) and
// "Cal2:" (9 floats) are the calibration the board echoes back; every other line is ignored.
// rawdata.c, raw_data, turns the counts into g, °/s and µT with imuread.h's G_PER_COUNT
// (1/8192), DEG_PER_SEC_PER_COUNT (1/16) and UT_PER_COUNT (0.1).
#include "io/motioncal.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cstdint>
#include <limits>
#include <system_error>
#include <utility>

#include "common/utf8.h"
#include "io/csv_header.h"
#include "io/csv_tokens.h"

namespace ironfit {
namespace {

constexpr double kGPerCount = 1.0 / 8192;        // imuread.h G_PER_COUNT.
constexpr double kDegPerSecPerCount = 1.0 / 16;  // imuread.h DEG_PER_SEC_PER_COUNT.
constexpr std::string_view kRawTag = "Raw:";
constexpr std::string_view kUniTag = "Uni:";
constexpr std::size_t kRawFields = 9;
constexpr std::array<const char*, kRawFields> kFieldNames = {"ax", "ay", "az", "gx", "gy",
                                                             "gz", "mx", "my", "mz"};
constexpr int kMinCount = std::numeric_limits<int16_t>::min();
constexpr int kMaxCount = std::numeric_limits<int16_t>::max();
// The shortest Raw: line, "Raw:0,0,0,0,0,0,0,0,0\n": a text holds at most size/22 samples.
constexpr std::size_t kShortestRawLineBytes = 22;

using RawCounts = std::array<int, kRawFields>;

bool StartsWith(std::string_view text, std::string_view prefix) {
  return text.substr(0, prefix.size()) == prefix;
}

// One line of the text, without its line end (LF or CRLF).
struct TextLine {
  std::string_view body;
  bool ended = false;  // false for a last line that stops without a line end.
};

// The first line of *rest, cut off it. A last line that ends in CR without LF is ended too:
// CR is the line end MotionCal itself reads.
TextLine NextLine(std::string_view* rest) {
  TextLine line;
  const std::size_t newline = rest->find('\n');
  if (newline == std::string_view::npos) {
    line.body = *rest;
    *rest = std::string_view();
  } else {
    line.body = rest->substr(0, newline);
    line.ended = true;
    rest->remove_prefix(newline + 1);
  }
  if (!line.body.empty() && line.body.back() == '\r') {
    line.body.remove_suffix(1);
    line.ended = true;
  }
  return line;
}

// The fast path: the fields after "Raw:" as nine in-range integers separated by commas and
// nothing else; false for anything else, which ExplainBadFields then explains.
bool ParseRawFields(std::string_view fields, RawCounts* counts) {
  const char* cursor = fields.data();
  const char* const end = cursor + fields.size();
  for (std::size_t k = 0; k < kRawFields; ++k) {
    if (k > 0) {
      if (cursor == end || *cursor != ',') return false;
      ++cursor;
    }
    int value = 0;
    const auto [next, error] = std::from_chars(cursor, end, value);
    if (error != std::errc() || value < kMinCount || value > kMaxCount) return false;
    (*counts)[k] = value;
    cursor = next;
  }
  return cursor == end;
}

std::string Plural(int64_t count, const char* noun) {
  return std::to_string(count) + " " + noun + (count == 1 ? "" : "s");
}

// What is wrong with a Raw: line the fast path refused, as a message without "file:line: ".
std::string ExplainBadFields(std::string_view line) {
  if (!IsUtf8(line)) {
    return "a Raw: line that is not UTF-8 text (bytes garbled on the serial line?): " +
           QuoteForMessage(line, 60);
  }
  if (line.find('\r') != std::string_view::npos) {
    return "a carriage return inside the line: lines that end in a bare CR (CR without LF)? "
           "Convert the line ends to LF or CRLF";
  }
  const std::string_view fields = line.substr(kRawTag.size());
  const std::size_t count = static_cast<std::size_t>(std::count(fields.begin(), fields.end(), ','));
  if (count + 1 != kRawFields) {
    return "a Raw: line has 9 fields (ax,ay,az,gx,gy,gz,mx,my,mz), this one has " +
           std::to_string(count + 1) + ": " + QuoteForMessage(line, 80);
  }
  std::size_t start = 0;
  for (std::size_t k = 0; k < kRawFields; ++k) {
    const std::size_t comma = std::min(fields.find(',', start), fields.size());
    const std::string_view field = fields.substr(start, comma - start);
    start = comma + 1;
    const std::string name = kFieldNames[k];
    if (field.empty()) return "field " + name + " of the Raw: line is empty";
    int value = 0;
    const auto [next, error] = std::from_chars(field.data(), field.data() + field.size(), value);
    if (error == std::errc::result_out_of_range ||
        (error == std::errc() && next == field.data() + field.size() &&
         (value < kMinCount || value > kMaxCount))) {
      return "field " + name + " = " + QuoteForMessage(field) +
             " is outside -32768..32767, the 16-bit range of a Raw: value";
    }
    if (error != std::errc() || next != field.data() + field.size()) {
      return "field " + name + " of the Raw: line is not an integer: " + QuoteForMessage(field);
    }
  }
  return "a malformed Raw: line: " + QuoteForMessage(line, 80);  // Not reached.
}

// A line that is no sample and no error of the format: text, Cal1:, Cal2:, Uni:, blank.
bool IsOtherLine(std::string_view line) { return line.find(kRawTag) == std::string_view::npos; }

class MotionCalReader {
 public:
  MotionCalReader(const std::string& source, const SamplesCsvOptions& options, SampleTable* table)
      : source_(PrintableUtf8(source)), options_(options), table_(table) {}

  Status Read(std::string_view text);

 private:
  // One line that starts with "Raw:": a sample, or a bad line.
  Status ReadRawLine(const TextLine& line, int64_t line_number);
  void AddSample(const RawCounts& counts, int64_t line_number);
  // A bad Raw: line: the message to stop with, or Ok once it is counted as skipped.
  Status BadLine(int64_t line_number, std::string reason);
  Status NoSamples(int64_t line_count) const;

  // As messages and reports show it (io/samples_csv.h SampleTable::source).
  const std::string source_;
  const SamplesCsvOptions& options_;
  SampleTable* table_;
  std::size_t samples_ = 0;  // Read so far, into the table's first slots.
  bool consecutive_ = true;  // Samples on consecutive lines so far: table_->lines stays empty.
  int64_t uni_lines_ = 0;
};

Status MotionCalReader::Read(std::string_view text) {
  table_->source = source_;
  table_->format = "motioncal";
  table_->declared_ut_per_value = kMotionCalUtPerCount;
  table_->columns = {"mx", "my", "mz"};
  table_->accel_unit = "g";
  table_->gyro_unit = "°/s";
  text = csv::WithoutByteOrderMark(text);
  // One slot for as many samples as the text can hold, cut to the samples read at the end: the
  // slots are not touched until a sample is written (Eigen leaves its vectors uninitialised),
  // and writing into them spares emplace_back's checks, a sixth of the time.
  const std::size_t most_samples = text.size() / kShortestRawLineBytes + 1;
  table_->values.resize(most_samples);
  table_->accel.resize(most_samples);
  table_->gyro.resize(most_samples);
  int64_t line_number = 0;
  std::string_view rest = text;
  while (!rest.empty()) {
    const TextLine line = NextLine(&rest);
    ++line_number;
    Status status;
    if (StartsWith(line.body, kRawTag)) {
      status = ReadRawLine(line, line_number);
    } else if (IsOtherLine(line.body)) {
      if (StartsWith(line.body, kUniTag)) ++uni_lines_;
      ++table_->other_lines;
    } else if (line.body.find('\r') != std::string_view::npos) {
      status = BadLine(line_number, ExplainBadFields(line.body));
    } else {
      status = BadLine(line_number,
                       "a Raw: sample that does not start its line (the line before it cut off "
                       "mid-line, e.g. by a reset or a reconnect?): " +
                           QuoteForMessage(line.body, 80));
    }
    if (!status.ok()) return status;
  }
  table_->values.resize(samples_);
  table_->accel.resize(samples_);
  table_->gyro.resize(samples_);
  if (samples_ == 0) return NoSamples(line_number);
  if (table_->values.size() > std::numeric_limits<uint32_t>::max()) {
    return Status::BadInput(source_ + ": more than 4294967295 samples: split the file");
  }
  return Status::Ok();
}

Status MotionCalReader::ReadRawLine(const TextLine& line, int64_t line_number) {
  if (!line.ended) {
    return BadLine(line_number,
                   "the last line, a Raw: line, has no line end: cut off mid-line (the log "
                   "stopped while the board printed it?)");
  }
  RawCounts counts;
  if (!ParseRawFields(line.body.substr(kRawTag.size()), &counts)) {
    return BadLine(line_number, ExplainBadFields(line.body));
  }
  AddSample(counts, line_number);
  return Status::Ok();
}

void MotionCalReader::AddSample(const RawCounts& counts, int64_t line_number) {
  const std::size_t n = samples_++;
  if (n == 0) table_->first_line = line_number;
  if (consecutive_ && line_number != table_->first_line + static_cast<int64_t>(n)) {
    // From the first gap on, every sample's line is recorded.
    consecutive_ = false;
    table_->lines.reserve(table_->values.size());
    for (std::size_t k = 0; k < n; ++k) {
      table_->lines.push_back(table_->first_line + static_cast<int64_t>(k));
    }
  }
  if (!consecutive_) table_->lines.push_back(line_number);
  table_->accel[n] = Eigen::Vector3d(counts[0], counts[1], counts[2]) * kGPerCount;
  table_->gyro[n] = Eigen::Vector3d(counts[3], counts[4], counts[5]) * kDegPerSecPerCount;
  table_->values[n] = Eigen::Vector3d(counts[6], counts[7], counts[8]);
}

Status MotionCalReader::BadLine(int64_t line_number, std::string reason) {
  if (options_.bad_rows == BadRows::kStop) {
    return csv::LineError(source_, line_number, reason + " (--bad_rows=skip skips such lines)");
  }
  ++table_->skipped_row_count;
  if (table_->skipped_rows.size() < kListedSkippedRows) {
    table_->skipped_rows.push_back(SkippedRow{line_number, std::move(reason)});
  }
  return Status::Ok();
}

Status MotionCalReader::NoSamples(int64_t line_count) const {
  if (line_count == 0) return Status::BadInput(source_ + ": empty file: no Raw: sample lines");
  std::string message = source_ + ": " + Plural(line_count, "line") + ", none a Raw: sample line";
  if (table_->skipped_row_count > 0) {
    const SkippedRow& first = table_->skipped_rows.front();
    message += " that could be read (" + Plural(table_->skipped_row_count, "bad Raw: line") +
               " skipped, the first at line " + std::to_string(first.line) + ": " + first.reason +
               ")";
  }
  if (uni_lines_ > 0) {
    message += "; " + Plural(uni_lines_, "Uni: line") +
               " not read: MotionCal reads only Raw: lines, and so does ironfit";
  }
  return Status::BadInput(message);
}

// Column options name CSV columns; the stream's fields are fixed.
Status CheckOptionsForMotionCal(const SamplesCsvOptions& options, const std::string& source) {
  const std::pair<const char*, bool> column_options[] = {
      {"--columns", !options.columns.empty()},
      {"--accel_columns", !options.accel_columns.empty()},
      {"--imu_column", !options.imu_column.empty()},
      {"--hofl_column", !options.overflow_column.empty()}};
  for (const auto& [flag, given] : column_options) {
    if (!given) continue;
    return Status::BadInput(PrintableUtf8(source) + ": " + flag +
                            " does not apply to MotionCal's serial stream: its Raw: lines have "
                            "fixed fields (ax,ay,az,gx,gy,gz,mx,my,mz)");
  }
  return Status::Ok();
}

// A line of two or more numbers and nothing else (separated by commas, semicolons, tabs or
// spaces): a CSV data row, which a banner line is not.
bool LooksLikeNumberRow(std::string_view line) {
  std::size_t numbers = 0;
  const char* cursor = line.data();
  const char* const end = cursor + line.size();
  while (cursor != end) {
    if (*cursor == ',' || *cursor == ';' || *cursor == '\t' || *cursor == ' ') {
      ++cursor;
      continue;
    }
    if (*cursor == '+') ++cursor;
    double value = 0;
    const auto [next, error] = std::from_chars(cursor, end, value);
    if (error != std::errc() ||
        (next != end && std::string_view(",; \t").find(*next) == std::string_view::npos)) {
      return false;
    }
    cursor = next;
    ++numbers;
  }
  return numbers >= 2;
}

}  // namespace

bool LooksLikeMotionCal(std::string_view head) {
  std::string_view rest = csv::WithoutByteOrderMark(head);
  for (bool first = true; !rest.empty(); first = false) {
    const TextLine line = NextLine(&rest);
    if (StartsWith(line.body, kRawTag)) return true;
    if (!first && LooksLikeNumberRow(line.body)) return false;
  }
  return false;
}

Status ReadMotionCalText(std::string_view text, const std::string& source_name,
                         const SamplesCsvOptions& options, SampleTable* table) {
  const Status status = CheckOptionsForMotionCal(options, source_name);
  if (!status.ok()) return status;
  *table = SampleTable();
  MotionCalReader reader(source_name, options, table);
  return reader.Read(text);
}

}  // namespace ironfit
