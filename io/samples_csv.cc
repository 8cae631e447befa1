#include "io/samples_csv.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string_view>
#include <thread>
#include <unordered_map>

#include "common/stage_timer.h"

namespace ironfit {
namespace {

constexpr std::size_t kMaxLineBytes = 65536;
constexpr std::size_t kMaxImus = 256;
// Rows are parsed on up to kReadThreads threads, each with at least kBytesPerThread bytes.
constexpr int kReadThreads = 2;
constexpr std::size_t kBytesPerThread = 1 << 20;
// A separator of kWhitespace splits on runs of spaces and tabs.
constexpr char kWhitespace = ' ';

// Alias sets tried, in order, when --columns is not given; the first is the documented default.
const std::vector<std::array<std::string, 3>>& ColumnAliases() {
  static const std::vector<std::array<std::string, 3>> aliases = {
      {"x", "y", "z"},          {"mx", "my", "mz"},         {"mag_x", "mag_y", "mag_z"},
      {"magx", "magy", "magz"}, {"m_x", "m_y", "m_z"},      {"bx", "by", "bz"},
      {"hx", "hy", "hz"},       {"mag.x", "mag.y", "mag.z"}};
  return aliases;
}

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  if (s.size() >= 2 && s.front() == '"' && s.back() == '"') s = s.substr(1, s.size() - 2);
  return s;
}

std::string Lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// A field as it may be shown in a message: printable, short.
std::string Quote(std::string_view s, std::size_t max_shown = 40) {
  std::string out = "'";
  const std::size_t shown = std::min<std::size_t>(s.size(), max_shown);
  for (std::size_t i = 0; i < shown; ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      char hex[8];
      std::snprintf(hex, sizeof(hex), "\\x%02x", c);
      out += hex;
    }
  }
  if (shown < s.size()) out += "...";
  return out + "'";
}

// The length of the well-formed UTF-8 sequence at text[i], or 0 if none starts there.
std::size_t Utf8SequenceLength(std::string_view text, std::size_t i) {
  const unsigned char c = static_cast<unsigned char>(text[i]);
  if (c < 0x80) return 1;
  const std::size_t length = c >= 0xc2 && c <= 0xdf   ? 2
                             : c >= 0xe0 && c <= 0xef ? 3
                             : c >= 0xf0 && c <= 0xf4 ? 4
                                                      : 0;
  if (length == 0 || i + length > text.size()) return 0;
  for (std::size_t k = 1; k < length; ++k) {
    if ((static_cast<unsigned char>(text[i + k]) & 0xc0) != 0x80) return 0;
  }
  return length;
}

bool IsControl(unsigned char c) { return c < 0x20 || c == 0x7f; }

bool IsUtf8(std::string_view text) {
  for (std::size_t i = 0; i < text.size();) {
    const std::size_t length = Utf8SequenceLength(text, i);
    if (length == 0) return false;
    i += length;
  }
  return true;
}

// A name from outside (a file name, a column name) as reports, messages and the JSON file may
// hold it: a control character or a byte that is not UTF-8 becomes U+FFFD. JSON strings must
// be UTF-8 (nlohmann::json throws on anything else), and a terminal must not get raw bytes.
std::string ShowableName(std::string_view name) {
  std::string out;
  out.reserve(name.size());
  for (std::size_t i = 0; i < name.size();) {
    const std::size_t length = Utf8SequenceLength(name, i);
    if (length == 0 || (length == 1 && IsControl(static_cast<unsigned char>(name[i])))) {
      out += "\xEF\xBF\xBD";
      ++i;
    } else {
      out.append(name.substr(i, length));
      i += length;
    }
  }
  return out;
}

bool IsSkipped(std::string_view line) {
  const std::string_view trimmed = Trim(line);
  return trimmed.empty() || trimmed.front() == '#';
}

char DetectSeparator(std::string_view header) {
  if (header.find(',') != std::string_view::npos) return ',';
  if (header.find(';') != std::string_view::npos) return ';';
  if (header.find('\t') != std::string_view::npos) return '\t';
  return kWhitespace;
}

std::string SeparatorName(char separator) {
  switch (separator) {
    case '\t':
      return "a tab";
    case kWhitespace:
      return "spaces";
    default:
      return std::string("'") + separator + "'";
  }
}

// Why a row has another number of fields than the header, as far as the row shows it: a
// bare carriage return (lines that end in CR only, or a line pasted in from such a file), or
// another separator than the header's, as in a file put together from two sources.
std::string FieldCountHint(std::string_view row, char separator, std::size_t count,
                           std::size_t expected) {
  if (row.find('\r') != std::string_view::npos) {
    return " (a bare carriage return in the line: lines that end in CR only?)";
  }
  // The separators the row may use instead. A comma is a decimal comma unless the header
  // separates with commas; a tab is one of the spaces that a whitespace header separates with.
  const std::string_view others = separator == ',' ? ";\t" : separator == ';' ? "\t" : ";";
  for (char other : others) {
    if (row.find(other) != std::string_view::npos) {
      return " (the header separates fields with " + SeparatorName(separator) + ", this line has " +
             SeparatorName(other) + ")";
    }
  }
  return count < expected ? " (a missing field or a truncated line?)"
                          : " (extra fields or a stray separator?)";
}

// Splits a line into fields; returns the number of fields, filling at most fields->size().
std::size_t Split(std::string_view line, char separator, std::vector<std::string_view>* fields) {
  std::size_t count = 0;
  if (separator == kWhitespace) {
    std::size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
      if (i == line.size()) break;
      const std::size_t start = i;
      while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
      if (count < fields->size()) (*fields)[count] = line.substr(start, i - start);
      ++count;
    }
    return count;
  }
  std::size_t start = 0;
  for (;;) {
    const std::size_t end = line.find(separator, start);
    const std::string_view field =
        line.substr(start, end == std::string_view::npos ? std::string_view::npos : end - start);
    if (count < fields->size()) (*fields)[count] = field;
    ++count;
    if (end == std::string_view::npos) break;
    start = end + 1;
  }
  return count;
}

enum class NumberError { kNone, kEmpty, kNotANumber, kNotFinite, kOutOfRange };

// Parses a whole field as a double. from_chars is locale-independent and the fastest parse the
// standard library has; decimal_comma lets "1,5" mean 1.5.
NumberError ParseNumber(std::string_view field, bool decimal_comma, double* value) {
  field = Trim(field);
  if (field.empty()) return NumberError::kEmpty;
  if (field.front() == '+') {
    field.remove_prefix(1);
    if (!field.empty() && (field.front() == '-' || field.front() == '+')) {
      return NumberError::kNotANumber;  // "+-5" is no number.
    }
  }
  char copy[64];
  if (decimal_comma && field.find(',') != std::string_view::npos && field.size() < sizeof(copy)) {
    std::copy(field.begin(), field.end(), copy);
    std::replace(copy, copy + field.size(), ',', '.');
    field = std::string_view(copy, field.size());
  }
  const char* end = field.data() + field.size();
  const auto [ptr, ec] = std::from_chars(field.data(), end, *value);
  if (ec == std::errc::result_out_of_range) return NumberError::kOutOfRange;
  if (ec != std::errc() || ptr != end) return NumberError::kNotANumber;
  if (!std::isfinite(*value)) return NumberError::kNotFinite;
  return NumberError::kNone;
}

// One thread's share of the rows. Values go straight into the table, from slot `first_slot`
// on (one slot was reserved for each line of the range); line numbers and the rest are
// counted from the start of the range and made absolute when the parts are joined.
struct Part {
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
};

class Reader {
 public:
  Reader(const std::string& source, const SamplesCsvOptions& options, SampleTable* table)
      : source_(ShowableName(source)), options_(options), table_(table) {}

  Status Read(std::string_view text);
  // Finds the header, the first line that is neither blank nor a comment, in text (without a
  // byte-order mark) from offset *begin on, *line lines having been read before it, and
  // parses it: an error for a header, or a line before it, that is no good. Found, *line is
  // its number and *begin the offset after it; not found, they are where the text ends, so
  // that a longer text can be searched on from there.
  Status ReadHeader(std::string_view text, int64_t* line, std::size_t* begin, bool* found);

 private:
  Status Error(int64_t line, const std::string& message) const {
    return Status::BadInput(source_ + ":" + std::to_string(line) + ": " + message);
  }
  Status ParseHeader(std::string_view header, int64_t line);
  Status ChooseFieldColumns(const std::vector<std::string>& names, int64_t line);
  // Rows of text (whole lines), into part; stops at the first malformed one.
  void ParseRange(std::string_view text, Part* part) const;
  // false with part->error set when the row is malformed.
  bool ParseRow(std::string_view row, int64_t line, Part* part) const;
  // The fast path: true when the text at *cursor is a row of three plain numbers that pass
  // every check, stored, with *cursor moved past its line end; false (nothing stored, nothing
  // moved) for anything else, which ParseRow then handles and explains.
  bool ParseSimpleRow(const char** cursor, const char* end, int64_t line, Part* part) const;

  const std::string source_;  // As shown: ShowableName.
  const SamplesCsvOptions& options_;
  SampleTable* table_;

  char separator_ = ',';
  std::size_t field_count_ = 0;
  std::vector<std::string> header_names_;
  std::array<std::size_t, 3> field_index_ = {0, 0, 0};
  std::ptrdiff_t imu_index_ = -1;
  std::ptrdiff_t overflow_index_ = -1;
  uint32_t overflow_mask_ = 0;  // 0: any non-zero value is an overflow.
  // The common file of just three field columns with a one-character separator: rows are then
  // first tried by ParseSimpleRow, which is as fast as a bare parse.
  bool simple_rows_ = false;
};

Status Reader::ChooseFieldColumns(const std::vector<std::string>& names, int64_t line) {
  auto find = [&](const std::string& name) -> std::ptrdiff_t {
    const std::string wanted = Lower(name);
    std::ptrdiff_t found = -1;
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (Lower(names[i]) == wanted) {
        if (found >= 0) return -2;  // Named twice.
        found = static_cast<std::ptrdiff_t>(i);
      }
    }
    return found;
  };
  std::string header_list;
  for (const std::string& n : names) header_list += (header_list.empty() ? "" : ",") + n;
  // As shown in messages: a binary file's "header" must not reach the terminal raw.
  const std::string shown = Quote(header_list, 120);

  std::array<std::string, 3> chosen;
  if (!options_.columns.empty()) {
    for (int k = 0; k < 3; ++k) chosen[k] = options_.columns[k];
  } else {
    int matches = 0;
    std::string matched_sets;
    for (const auto& set : ColumnAliases()) {
      if (find(set[0]) != -1 && find(set[1]) != -1 && find(set[2]) != -1) {
        if (matches == 0) chosen = set;
        matched_sets += (matches ? " and " : "") + set[0] + "," + set[1] + "," + set[2];
        ++matches;
      }
    }
    if (matches == 0) {
      return Error(line, "no field columns x,y,z (or mx,my,mz, mag_x,...) in the header " + shown +
                             ": name them with --columns=X,Y,Z");
    }
    if (matches > 1) {
      return Error(line, "the header has both " + matched_sets +
                             ": say which are the field with --columns=X,Y,Z");
    }
  }
  for (int k = 0; k < 3; ++k) {
    const std::ptrdiff_t index = find(chosen[k]);
    if (index == -2) return Error(line, "column '" + chosen[k] + "' appears twice in the header");
    if (index < 0) {
      return Error(line, "no column '" + chosen[k] + "' in the header " + shown);
    }
    field_index_[k] = static_cast<std::size_t>(index);
    table_->columns[k] = ShowableName(names[index]);
  }
  if (!options_.imu_column.empty()) {
    imu_index_ = find(options_.imu_column);
    if (imu_index_ == -2) return Error(line, "column '" + options_.imu_column + "' appears twice");
    if (imu_index_ < 0) {
      return Error(line, "no IMU column '" + options_.imu_column + "' in the header " + shown);
    }
  }
  for (std::ptrdiff_t other : {imu_index_}) {
    for (int k = 0; k < 3; ++k) {
      if (other >= 0 && static_cast<std::size_t>(other) == field_index_[k]) {
        return Error(line, "column '" + names[other] + "' cannot be both a field and the IMU id");
      }
    }
  }
  std::vector<std::string> overflow_candidates;
  if (!options_.overflow_column.empty()) {
    overflow_candidates.push_back(options_.overflow_column);
  } else if (options_.find_overflow_column) {
    overflow_candidates = {"hofl", "st2"};
  }
  for (const std::string& candidate : overflow_candidates) {
    const std::ptrdiff_t index = find(candidate);
    if (index >= 0) {
      overflow_index_ = index;
      // ST2 is the AK8963 status byte: HOFL is its bit 3.
      overflow_mask_ = Lower(candidate) == "st2" ? 0x08 : 0;
      table_->overflow_column = ShowableName(names[index]);
      break;
    }
  }
  if (!options_.overflow_column.empty() && overflow_index_ < 0) {
    return Error(line,
                 "no overflow column '" + options_.overflow_column + "' in the header " + shown);
  }
  // One column cannot be a field and the flag, or the IMU id and the flag.
  if (overflow_index_ >= 0) {
    const bool is_field =
        std::find(field_index_.begin(), field_index_.end(),
                  static_cast<std::size_t>(overflow_index_)) != field_index_.end();
    if (is_field || overflow_index_ == imu_index_) {
      return Error(line, "column '" + ShowableName(names[overflow_index_]) +
                             "' cannot be the overflow flag: it is " +
                             (is_field ? "a field column" : "the IMU column"));
    }
  }
  return Status::Ok();
}

Status Reader::ParseHeader(std::string_view header, int64_t line) {
  // Control characters (other than tab) or bytes that are not UTF-8 text: a binary file, or a
  // serial log caught mid-byte; no column name holds them.
  const std::size_t binary = std::count_if(header.begin(), header.end(), [](char c) {
    const unsigned char u = static_cast<unsigned char>(c);
    return (u < 0x20 && u != '\t') || u == 0x7f || u == 0xff || u == 0xfe;
  });
  if (binary > 0) {
    return Error(line, "the header holds " + std::to_string(binary) +
                           (binary == 1 ? " binary (control) byte" : " binary (control) bytes") +
                           ": this is not a CSV text file, or its first line is garbage (cut it "
                           "off)");
  }
  separator_ = DetectSeparator(header);
  table_->separator = separator_;
  table_->header_line = line;
  std::vector<std::string_view> fields(4096);
  field_count_ = Split(header, separator_, &fields);
  if (field_count_ > fields.size()) {
    return Error(line, "the header has " + std::to_string(field_count_) + " columns; at most " +
                           std::to_string(fields.size()) + " are read: is this a samples file?");
  }
  bool all_numeric = true;
  for (std::size_t i = 0; i < field_count_; ++i) {
    header_names_.emplace_back(Trim(fields[i]));
    double ignored;
    if (ParseNumber(fields[i], separator_ != ',', &ignored) != NumberError::kNone) {
      all_numeric = false;
    }
  }
  if (all_numeric) {
    return Error(line,
                 "this line holds numbers, not a header: add a first line naming the "
                 "columns, such as x,y,z");
  }
  Status status = ChooseFieldColumns(header_names_, line);
  // A decimal comma needs the general path, which copies the field to change it.
  simple_rows_ = status.ok() && field_count_ == 3 && imu_index_ < 0 && overflow_index_ < 0 &&
                 separator_ != kWhitespace && separator_ == ',';
  return status;
}

bool Reader::ParseSimpleRow(const char** cursor, const char* end, int64_t line, Part* part) const {
  const char* p = *cursor;
  double parsed[3];
  for (int k = 0; k < 3; ++k) {
    while (p < end && *p == ' ') ++p;
    if (p < end && *p == '+') {
      ++p;
      if (p < end && (*p == '-' || *p == '+')) return false;  // The general path says why.
    }
    const auto [next, ec] = std::from_chars(p, end, parsed[k]);
    if (ec != std::errc() || !std::isfinite(parsed[k])) return false;
    p = next;
    while (p < end && *p == ' ') ++p;
    if (k < 2) {
      if (p == end || *p != separator_) return false;
      ++p;
    }
  }
  if (p < end && *p == '\r') ++p;
  if (p < end && *p != '\n') return false;
  Eigen::Vector3d value;
  for (int k = 0; k < 3; ++k) {
    const double v = parsed[field_index_[k]];
    if ((options_.integers_only && v != std::floor(v)) || v < options_.min_value ||
        v > options_.max_value) {
      return false;
    }
    value[k] = v;
  }
  part->Add(value, line);
  *cursor = p < end ? p + 1 : end;
  return true;
}

bool Reader::ParseRow(std::string_view row, int64_t line, Part* part) const {
  auto fail = [&](std::string message) {
    part->failed = true;
    part->error_line = line;
    part->error = std::move(message);
    return false;
  };
  const std::size_t count = Split(row, separator_, &part->fields);
  if (count != field_count_) {
    return fail("has " + std::to_string(count) + (count == 1 ? " field" : " fields") +
                ", the header has " + std::to_string(field_count_) +
                FieldCountHint(row, separator_, count, field_count_));
  }
  Eigen::Vector3d value;
  const bool decimal_comma = separator_ != ',';
  for (int k = 0; k < 3; ++k) {
    const std::string_view field = part->fields[field_index_[k]];
    // Built only on error: a string per field would cost more than the parse.
    auto where = [&] {
      return "column '" + table_->columns[k] + "' (field " + std::to_string(field_index_[k] + 1) +
             "): ";
    };
    switch (ParseNumber(field, decimal_comma, &value[k])) {
      case NumberError::kNone:
        break;
      case NumberError::kEmpty:
        return fail(where() + "empty field");
      case NumberError::kNotANumber:
        // Files joined with `cat` repeat the header where the second one starts.
        if (Trim(field) == header_names_[field_index_[k]]) {
          return fail("the header again (files joined together?): remove this line");
        }
        return fail(where() + Quote(field) + " is not a number");
      case NumberError::kNotFinite:
        return fail(where() + Quote(Trim(field)) + " is not a finite number");
      case NumberError::kOutOfRange:
        return fail(where() + Quote(Trim(field)) + " is out of the range of a double");
    }
    if (options_.integers_only && value[k] != std::floor(value[k])) {
      return fail(
          where() + Quote(Trim(field)) + " is not a whole count" +
          (options_.range_description.empty() ? "" : " (" + options_.range_description + ")"));
    }
    if (value[k] < options_.min_value || value[k] > options_.max_value) {
      std::ostringstream range;
      range << Quote(Trim(field)) << " is outside " << options_.min_value << ".."
            << options_.max_value;
      if (!options_.range_description.empty()) range << ", " << options_.range_description;
      return fail(where() + range.str());
    }
  }
  if (imu_index_ >= 0) {
    const std::string id(Trim(part->fields[imu_index_]));
    if (id.empty()) return fail("empty IMU id in column '" + options_.imu_column + "'");
    auto [it, inserted] = part->imu_ids.emplace(id, static_cast<uint32_t>(part->imu_names.size()));
    if (inserted) {
      // The id names the IMU in the report, the messages, the JSON and the C header.
      if (std::any_of(id.begin(), id.end(),
                      [](char c) { return IsControl(static_cast<unsigned char>(c)); })) {
        return fail("IMU id " + Quote(id) + " in column '" + options_.imu_column +
                    "' holds control characters: is the column text?");
      }
      if (!IsUtf8(id)) {
        return fail("IMU id " + Quote(id) + " in column '" + options_.imu_column +
                    "' is not UTF-8 text (Latin-1? save the file as UTF-8)");
      }
      if (part->imu_names.size() >= kMaxImus) {
        return fail("column '" + options_.imu_column + "' has more than " +
                    std::to_string(kMaxImus) + " different values: is it a sensor id?");
      }
      part->imu_names.push_back(id);
    }
    part->imu.push_back(it->second);
  }
  if (overflow_index_ >= 0) {
    double flag;
    const std::string_view field = part->fields[overflow_index_];
    if (ParseNumber(field, decimal_comma, &flag) != NumberError::kNone || flag < 0 || flag > 255 ||
        flag != std::floor(flag)) {
      return fail("overflow column '" + table_->overflow_column + "': " + Quote(field) +
                  " is not a flag or status byte (0..255)");
    }
    const uint32_t bits = static_cast<uint32_t>(flag);
    part->overflow.push_back(overflow_mask_ ? (bits & overflow_mask_) != 0 : bits != 0);
  }
  part->Add(value, line);
  return true;
}

void Reader::ParseRange(std::string_view text, Part* part) const {
  part->fields.assign(field_count_ + 1, std::string_view());  // A spare: extra fields count.
  const char* p = text.data();
  const char* const end = p + text.size();
  while (p < end) {
    const int64_t line = ++part->line_count;
    // Plain rows straight from the text; anything else a line at a time through ParseRow,
    // which also says what is wrong.
    if (simple_rows_ && ParseSimpleRow(&p, end, line, part)) continue;
    const char* newline = static_cast<const char*>(std::memchr(p, '\n', end - p));
    std::string_view row(p, (newline != nullptr ? newline : end) - p);
    p = newline != nullptr ? newline + 1 : end;
    if (row.size() > kMaxLineBytes) {
      part->failed = true;
      part->error_line = line;
      part->error =
          "line is longer than " + std::to_string(kMaxLineBytes) + " bytes: not a samples CSV?";
      return;
    }
    if (!row.empty() && row.back() == '\r') row.remove_suffix(1);
    if (IsSkipped(row)) {
      part->Skip();
      continue;
    }
    if (!ParseRow(row, line, part)) return;
  }
}

std::string_view WithoutByteOrderMark(std::string_view text) {
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);  // Spreadsheets' UTF-8 BOM.
  return text;
}

Status Reader::ReadHeader(std::string_view text, int64_t* line_in_out, std::size_t* begin_in_out,
                          bool* found) {
  int64_t& line = *line_in_out;
  std::size_t& begin = *begin_in_out;
  *found = false;
  // Windows' "Unicode" text: every other byte is a NUL, which would read as a binary file.
  if (begin == 0 && (text.substr(0, 2) == "\xFF\xFE" || text.substr(0, 2) == "\xFE\xFF")) {
    return Error(1, "UTF-16 text (byte-order mark " +
                        std::string(text[0] == '\xFF' ? "FF FE" : "FE FF") +
                        "): save the file as UTF-8");
  }
  while (begin < text.size()) {
    // The line end is looked for no further than a line may be long: a file of no line ends
    // (a disk image, /dev/zero) is not scanned to its end.
    const std::string_view window = text.substr(begin, kMaxLineBytes + 1);
    const std::size_t newline = window.find('\n');
    const std::size_t end =
        newline == std::string_view::npos ? begin + window.size() : begin + newline;
    ++line;
    std::string_view row = text.substr(begin, end - begin);
    begin = std::min(text.size(), end + 1);
    // A carriage return before the line's end: the lines end in CR alone (classic Mac OS, some
    // serial terminals), and the whole file reads as one line. Said before the line's length.
    const std::size_t cr = row.substr(0, kMaxLineBytes).find('\r');
    if (cr != std::string_view::npos && cr + 1 < row.size()) {
      return Error(line,
                   "lines end in a bare carriage return (CR without LF): convert the line ends "
                   "to LF or CRLF");
    }
    if (row.size() > kMaxLineBytes) {
      return Error(line, "line is longer than " + std::to_string(kMaxLineBytes) +
                             " bytes: not a samples CSV?");
    }
    if (!row.empty() && row.back() == '\r') row.remove_suffix(1);
    if (IsSkipped(row)) continue;
    *found = true;
    return ParseHeader(row, line);
  }
  return Status::Ok();
}

Status Reader::Read(std::string_view text) {
  StageTimer timer("ReadSamplesCsv");
  table_->source = source_;
  text = WithoutByteOrderMark(text);
  int64_t line = 0;
  std::size_t begin = 0;
  bool have_header = false;
  Status status = ReadHeader(text, &line, &begin, &have_header);
  if (!status.ok()) return status;
  if (!have_header) {
    // "empty file" either way (no data); a file of comments says so, for it is not 0 bytes.
    return Status::BadInput(source_ + (text.empty() ? ": empty file: no header line and no samples"
                                                    : ": empty file: only blank lines and # "
                                                      "comments, no header line and no samples"));
  }

  // The rows, in ranges cut at line ends, one per thread.
  const std::string_view rows = text.substr(begin);
  const int threads = std::max(1, std::min<int>(kReadThreads, rows.size() / kBytesPerThread));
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
  // One slot per line of each range: a row can take no more. The slots are not touched until
  // a row is written (Eigen leaves its vectors uninitialised), so this costs no memory traffic.
  std::vector<Part> parts(ranges.size());
  std::vector<std::size_t> first_slot(ranges.size() + 1, 0);
  std::vector<std::size_t> lines_in_range(ranges.size(), 0);
  {
    std::vector<std::thread> counters;
    auto count = [&ranges, &lines_in_range](std::size_t t) {
      const std::string_view range = ranges[t];
      lines_in_range[t] = static_cast<std::size_t>(std::count(range.begin(), range.end(), '\n'));
      if (!range.empty() && range.back() != '\n') ++lines_in_range[t];
    };
    for (std::size_t t = 1; t < ranges.size(); ++t) counters.emplace_back(count, t);
    count(0);
    for (std::thread& counter : counters) counter.join();
  }
  for (std::size_t t = 0; t < ranges.size(); ++t) {
    first_slot[t + 1] = first_slot[t] + lines_in_range[t];
  }
  timer.Stage("header and line count");

  table_->values.resize(first_slot.back());
  for (std::size_t t = 0; t < ranges.size(); ++t)
    parts[t].slots = table_->values.data() + first_slot[t];
  std::vector<std::thread> workers;
  for (std::size_t t = 1; t < ranges.size(); ++t) {
    workers.emplace_back([this, &ranges, &parts, t] { ParseRange(ranges[t], &parts[t]); });
  }
  ParseRange(ranges[0], &parts[0]);
  for (std::thread& worker : workers) worker.join();
  timer.Stage("rows");

  // Join in order: the first error in the file wins, rows close up over skipped lines, line
  // numbers become absolute, and IMU names keep their order of first appearance.
  int64_t line_offset = line;
  bool regular = true;
  for (const Part& part : parts) {
    if (part.failed) return Error(line_offset + part.error_line, part.error);
    line_offset += part.line_count;
    regular = regular && !part.skipped_a_line;
  }
  table_->first_line = line + 1;
  std::size_t joined = 0;
  std::unordered_map<std::string, uint32_t> imu_ids;
  line_offset = line;
  for (std::size_t t = 0; t < parts.size(); ++t) {
    const Part& part = parts[t];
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
    joined += part.rows;
    line_offset += part.line_count;
    table_->overflow.insert(table_->overflow.end(), part.overflow.begin(), part.overflow.end());
    std::vector<uint32_t> global(part.imu_names.size());
    for (std::size_t k = 0; k < part.imu_names.size(); ++k) {
      auto [it, inserted] =
          imu_ids.emplace(part.imu_names[k], static_cast<uint32_t>(table_->imu_names.size()));
      if (inserted) table_->imu_names.push_back(part.imu_names[k]);
      global[k] = it->second;
    }
    if (table_->imu_names.size() > kMaxImus) {
      return Status::BadInput(source_ + ": column '" + options_.imu_column + "' has more than " +
                              std::to_string(kMaxImus) + " different values: is it a sensor id?");
    }
    for (uint32_t local : part.imu) table_->imu.push_back(global[local]);
  }
  table_->values.resize(joined);
  timer.Stage("join");
  if (table_->values.empty()) return Status::BadInput(source_ + ": has a header but no samples");
  if (table_->values.size() > std::numeric_limits<uint32_t>::max()) {
    return Status::BadInput(source_ + ": more than 4294967295 samples: split the file");
  }
  return Status::Ok();
}

}  // namespace

Status SamplesCsvOptions::Check() const {
  if (!columns.empty()) {
    if (columns.size() != 3) {
      return Status::BadInput("--columns needs three column names, such as x,y,z");
    }
    for (const std::string& name : columns) {
      if (name.empty()) return Status::BadInput("--columns: empty column name");
    }
    // As the header lookup matches them: regardless of case.
    const std::string a = Lower(columns[0]), b = Lower(columns[1]), c = Lower(columns[2]);
    if (a == b || a == c || b == c) {
      return Status::BadInput("--columns names a column twice");
    }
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
  SampleTable scratch;
  Reader probe(source_name, options, &scratch);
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
          probe.ReadHeader(WithoutByteOrderMark(std::string_view(*text).substr(0, line_start)),
                           &probe_line, &probe_begin, &header_seen);
      if (!header.ok()) return header;
    }
    if (text->size() - line_start > kMaxLineBytes) break;
  }
  if (in.bad()) return Status::BadInput(ShowableName(source_name) + ": read error");
  *table = SampleTable();
  Reader reader(source_name, options, table);
  return reader.Read(*text);
}

Status ReadSamplesCsv(std::istream& in, const std::string& source_name,
                      const SamplesCsvOptions& options, SampleTable* table) {
  std::string text;
  return ReadSamplesCsv(in, source_name, options, &text, table);
}

Status ReadSamplesCsvFile(const std::string& path, const SamplesCsvOptions& options,
                          SampleTable* table) {
  if (path == "-") return ReadSamplesCsv(std::cin, "stdin", options, table);
  Status status = options.Check();
  if (!status.ok()) return status;
  const int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    return Status::BadInput(ShowableName(path) + ": cannot open: " + std::strerror(errno));
  }
  struct stat info = {};
  const bool stat_ok = fstat(fd, &info) == 0;
  if (!stat_ok || !S_ISREG(info.st_mode) || info.st_size == 0) {
    // A pipe, a device, or an empty file: read it as a stream.
    close(fd);
    if (stat_ok && S_ISDIR(info.st_mode)) {
      return Status::BadInput(ShowableName(path) + ": is a directory");
    }
    std::ifstream file(path, std::ios::binary);
    if (!file) {
      return Status::BadInput(ShowableName(path) + ": cannot open: " + std::strerror(errno));
    }
    return ReadSamplesCsv(file, path, options, table);
  }
  // A regular file is mapped read-only instead of copied: no second copy of the text, and
  // MAP_POPULATE maps it in one go rather than a page fault per 4 KB.
  const std::size_t size = static_cast<std::size_t>(info.st_size);
  void* mapping = mmap(nullptr, size, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
  close(fd);
  if (mapping == MAP_FAILED) {
    return Status::BadInput(ShowableName(path) + ": cannot read: " + std::strerror(errno));
  }
  *table = SampleTable();
  Reader reader(path, options, table);
  status = reader.Read(std::string_view(static_cast<const char*>(mapping), size));
  munmap(mapping, size);
  return status;
}

}  // namespace ironfit
