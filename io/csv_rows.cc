#include "io/csv_rows.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <sstream>

#include "common/utf8.h"
#include "io/csv_tokens.h"

namespace ironfit {
namespace csv {
namespace {

bool IsControl(unsigned char c) { return c < 0x20 || c == 0x7f; }

// The message's end for text that is not UTF-8, the same for an IMU id and any other field.
constexpr const char* kNotUtf8 = " is not UTF-8 text (Latin-1? save the file as UTF-8)";

// A whole number of up to 15 digits with an optional '-' (counts, as most chips' logs have
// them), read directly: exactly the double std::from_chars gives (every such integer is one),
// at a fraction of its cost, which was most of a service request's parse. False, leaving the
// field to from_chars, for anything else (a point, an exponent, more digits, no digit).
bool ParseWholeNumber(const char* p, const char* end, const char** next, double* value) {
  const bool negative = p < end && *p == '-';
  const char* digits = p + (negative ? 1 : 0);
  const char* q = digits;
  int64_t n = 0;
  while (q < end && *q >= '0' && *q <= '9' && q - digits < 16) n = 10 * n + (*q++ - '0');
  if (q == digits || q - digits > 15) return false;
  if (q < end && (*q == '.' || *q == 'e' || *q == 'E' || (*q >= '0' && *q <= '9'))) return false;
  *value = negative ? -static_cast<double>(n) : static_cast<double>(n);  // "-0" is −0.0 too.
  *next = q;
  return true;
}

}  // namespace

bool RowParser::ParseSimpleRow(const char** cursor, const char* end, int64_t line,
                               RowsPart* part) const {
  const char* p = *cursor;
  double parsed[3];
  for (int k = 0; k < 3; ++k) {
    while (p < end && *p == ' ') ++p;
    if (p < end && *p == '+') {
      ++p;
      if (p < end && (*p == '-' || *p == '+')) return false;  // The general path says why.
    }
    const char* next = nullptr;
    if (!ParseWholeNumber(p, end, &next, &parsed[k])) {
      const auto [after, ec] = std::from_chars(p, end, parsed[k]);
      if (ec != std::errc() || !std::isfinite(parsed[k])) return false;
      next = after;
    }
    p = next;
    while (p < end && *p == ' ') ++p;
    if (k < 2) {
      if (p == end || *p != header_.separator) return false;
      ++p;
    }
  }
  if (p < end && *p == '\r') ++p;
  if (p < end && *p != '\n') return false;
  // What was read is digits, signs, points, spaces and separators: ASCII, so text.
  Eigen::Vector3d value;
  for (int k = 0; k < 3; ++k) {
    const double v = parsed[header_.field_index[k]];
    if (!MeetsValueRule(v, options_)) return false;
    value[k] = v;
  }
  part->Add(value, line);
  *cursor = p < end ? p + 1 : end;
  return true;
}

bool RowParser::ParseFields(int64_t line, RowsPart* part, Eigen::Vector3d* value) const {
  const bool decimal_comma = header_.separator != ',';
  for (int k = 0; k < 3; ++k) {
    const std::string_view field = part->fields[header_.field_index[k]];
    // Built only on error: a string per field would cost more than the parse.
    auto where = [&] {
      return "column " + QuoteForMessage(header_.field_name(k)) + " (field " +
             std::to_string(header_.field_index[k] + 1) + "): ";
    };
    const std::string_view trimmed = Trim(field);
    switch (ParseNumber(field, decimal_comma, &(*value)[k])) {
      case NumberError::kNone:
        break;
      case NumberError::kEmpty:
        return part->Fail(line, where() + "empty field");
      case NumberError::kNotANumber:
        // Files joined with `cat` repeat the header where the second one starts.
        if (trimmed == header_.field_name(k)) {
          return part->Fail(line, "the header again (files joined together?): remove this line");
        }
        return part->Fail(line, where() + QuoteForMessage(field) + " is not a number");
      case NumberError::kNotFinite:
        return part->Fail(line, where() + QuoteForMessage(trimmed) + " is not a finite number");
      case NumberError::kOutOfRange:
        return part->Fail(line,
                          where() + QuoteForMessage(trimmed) + " is out of the range of a double");
    }
    if (!MeetsValueRule((*value)[k], options_)) {
      return part->Fail(
          line, where() + ValueRuleProblem((*value)[k], QuoteForMessage(trimmed), options_));
    }
  }
  return true;
}

bool RowParser::ParseAccel(int64_t line, RowsPart* part, Eigen::Vector3d* accel) const {
  const bool decimal_comma = header_.separator != ',';
  for (int k = 0; k < 3; ++k) {
    const std::string_view field = part->fields[header_.accel_index[k]];
    if (ParseNumber(field, decimal_comma, &(*accel)[k]) != NumberError::kNone) {
      return part->Fail(line, "accelerometer column " + QuoteForMessage(header_.accel_name(k)) +
                                  " (field " + std::to_string(header_.accel_index[k] + 1) +
                                  "): " + QuoteForMessage(Trim(field)) + " is not a finite number");
    }
  }
  return true;
}

bool RowParser::CheckImuId(int64_t line, RowsPart* part, std::string* id, int64_t* known) const {
  // Built only on error, as the rest of a message.
  auto column = [this] { return QuoteForMessage(Trim(options_.imu_column)); };
  *id = std::string(Trim(part->fields[header_.imu_index]));
  if (id->empty()) return part->Fail(line, "empty IMU id in column " + column());
  const auto it = part->imu_ids.find(*id);
  *known = it == part->imu_ids.end() ? int64_t{-1} : static_cast<int64_t>(it->second);
  if (*known >= 0) return true;  // Checked when it was first seen.
  // The id names the IMU in the report, the messages, the JSON and the C header.
  if (std::any_of(id->begin(), id->end(),
                  [](char c) { return IsControl(static_cast<unsigned char>(c)); })) {
    return part->Fail(line, "IMU id " + QuoteForMessage(*id) + " in column " + column() +
                                " holds control characters: is the column text?");
  }
  if (!IsUtf8(*id)) {
    return part->Fail(line, "IMU id " + QuoteForMessage(*id) + " in column " + column() + kNotUtf8);
  }
  return true;
}

bool RowParser::AddImuId(int64_t line, std::string id, int64_t known, RowsPart* part) const {
  if (known >= 0) {
    part->imu.push_back(static_cast<uint32_t>(known));
    return true;
  }
  if (part->imu_names.size() >= kMaxImus) {
    part->fatal = true;  // The column, not the row: skipping rows would not help.
    return part->Fail(line, "column " + QuoteForMessage(Trim(options_.imu_column)) +
                                " has more than " + std::to_string(kMaxImus) +
                                " different values: is it a sensor id?");
  }
  const auto index = static_cast<uint32_t>(part->imu_names.size());
  part->imu_names.push_back(id);
  part->imu_ids.emplace(std::move(id), index);
  part->imu.push_back(index);
  return true;
}

bool RowParser::ParseOverflowFlag(int64_t line, RowsPart* part, uint8_t* flag_set) const {
  double flag;
  const std::string_view field = part->fields[header_.overflow_index];
  if (ParseNumber(field, header_.separator != ',', &flag) != NumberError::kNone || flag < 0 ||
      flag > 255 || flag != std::floor(flag)) {
    return part->Fail(line, "overflow column " + QuoteForMessage(header_.overflow_name()) + ": " +
                                QuoteForMessage(field) + " is not a flag or status byte (0..255)");
  }
  const uint32_t bits = static_cast<uint32_t>(flag);
  *flag_set = header_.overflow_mask ? (bits & header_.overflow_mask) != 0 : bits != 0;
  return true;
}

void RowParser::CollectSuspectedImu(RowsPart* part) const {
  if (part->suspect_too_many) return;
  const std::string_view value = Trim(part->fields[header_.suspect_imu_index]);
  for (const std::string& seen : part->suspect_values) {
    if (seen == value) return;
  }
  if (part->suspect_values.size() == kMaxSuspectedImuValues) {
    part->suspect_too_many = true;
    part->suspect_values.clear();
    return;
  }
  part->suspect_values.emplace_back(value);
}

bool RowParser::CheckText(std::string_view row, int64_t line, RowsPart* part) const {
  const std::size_t bad = FirstInvalidUtf8(row);
  if (bad == row.size()) return true;
  // The field that holds the byte (fields are views into row, but for a quoted field with a
  // doubled quote; a separator is ASCII).
  const char* const at = row.data() + bad;
  for (std::size_t i = 0; i < header_.field_count; ++i) {
    const std::string_view field = part->fields[i];
    if (at >= field.data() && at < field.data() + field.size()) {
      return part->Fail(line, "column " + QuoteForMessage(header_.names[i]) + " (field " +
                                  std::to_string(i + 1) + "): " + QuoteForMessage(Trim(field)) +
                                  kNotUtf8);
    }
  }
  return part->Fail(line, "the line " + QuoteForMessage(row) + kNotUtf8);
}

// Everything is checked before anything is kept, so that a row skipped as bad leaves nothing.
bool RowParser::ParseRow(std::string_view row, int64_t line, RowsPart* part) const {
  QuoteError quote_error;
  const std::size_t count =
      SplitRow(row, header_.separator, &part->fields, &part->unquoted, &quote_error);
  if (quote_error.kind != QuoteError::kNone) return part->Fail(line, quote_error.Message());
  if (count != header_.field_count) {
    return part->Fail(line, "has " + std::to_string(count) + (count == 1 ? " field" : " fields") +
                                ", the " + (header_.named ? "header has " : "first line has ") +
                                std::to_string(header_.field_count) +
                                FieldCountHint(row, header_.separator, count, header_.field_count));
  }
  Eigen::Vector3d value, accel;
  if (!ParseFields(line, part, &value)) return false;
  if (header_.has_accel && !ParseAccel(line, part, &accel)) return false;
  std::string id;
  int64_t known_imu = -1;
  if (header_.imu_index >= 0 && !CheckImuId(line, part, &id, &known_imu)) return false;
  uint8_t overflow = 0;
  if (header_.overflow_index >= 0 && !ParseOverflowFlag(line, part, &overflow)) return false;
  if (!CheckText(row, line, part)) return false;
  if (header_.imu_index >= 0 && !AddImuId(line, std::move(id), known_imu, part)) {
    return false;
  }
  if (header_.overflow_index >= 0) part->overflow.push_back(overflow);
  if (header_.has_accel) part->accel.push_back(accel);
  if (header_.suspect_imu_index >= 0) CollectSuspectedImu(part);
  part->Add(value, line);
  return true;
}

namespace {

// What stop says, and skip lists, for a last line without a line end.
constexpr const char* kCutOff =
    ": the last line has no line end and looks cut off (a logger unplugged, or a file still "
    "being written?)";
constexpr const char* kCutOffAdvice = ": remove it, or read with --bad_rows=skip to leave it out";

}  // namespace

bool RowParser::ParseFinalRow(std::string_view row, int64_t line, const FinalLine& final,
                              RowsPart* part) const {
  if (!final.cut_reason.empty()) {
    part->Fail(line, final.cut_reason);
  } else if (ParseRow(row, line, part)) {
    return true;
  }
  part->error += kCutOff;
  if (options_.bad_rows == BadRows::kStop) part->error += kCutOffAdvice;
  return false;
}

void RowParser::ParseRange(std::string_view text, const FinalLine& final, RowsPart* part) const {
  part->fields.assign(header_.field_count + 1, std::string_view());  // A spare: extra fields.
  const char* p = text.data();
  const char* const end = p + text.size();
  const bool skip = options_.bad_rows == BadRows::kSkip;
  while (p < end) {
    const int64_t line = ++part->line_count;
    const bool is_final = p == final.start;
    // Plain rows straight from the text; anything else a line at a time through ParseRow,
    // which also says what is wrong.
    if (header_.simple_rows && !is_final && ParseSimpleRow(&p, end, line, part)) continue;
    const char* newline = static_cast<const char*>(std::memchr(p, '\n', end - p));
    std::string_view row(p, (newline != nullptr ? newline : end) - p);
    p = newline != nullptr ? newline + 1 : end;
    if (row.size() > kMaxLineBytes) {
      part->Fail(line, "line is longer than " + std::to_string(kMaxLineBytes) +
                           " bytes: not a samples CSV?");
    } else {
      if (!row.empty() && row.back() == '\r') row.remove_suffix(1);
      if (IsSkipped(row)) {
        part->Skip();
        continue;
      }
      if (is_final ? ParseFinalRow(row, line, final, part) : ParseRow(row, line, part)) continue;
    }
    if (!skip || part->fatal) return;
    part->SkipFailedRow();
  }
}

FinalLine FindFinalLine(std::string_view rows, const CsvHeader& header) {
  FinalLine final;
  if (rows.empty() || rows.back() == '\n') return final;
  const std::size_t newline = rows.rfind('\n');
  const std::size_t start = newline == std::string_view::npos ? 0 : newline + 1;
  final.start = rows.data() + start;
  std::vector<std::string_view> fields(header.field_count + 1);
  std::string unquoted;
  const bool decimal_comma = header.separator != ',';
  // The decimals of a line's last field, -1 for a line that is not a whole row.
  auto last_decimals = [&](std::string_view line) {
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    QuoteError error;
    if (IsSkipped(line) ||
        SplitRow(line, header.separator, &fields, &unquoted, &error) != header.field_count ||
        error.kind != QuoteError::kNone) {
      return -1;
    }
    return DecimalsOf(Trim(fields[header.field_count - 1]), decimal_comma);
  };
  const int decimals = last_decimals(rows.substr(start));
  double ignored;
  if (decimals < 0 ||
      ParseNumber(fields[header.field_count - 1], decimal_comma, &ignored) != NumberError::kNone) {
    return final;  // Not a whole row, or not a number: the row's own message says why.
  }
  const std::string last_field(Trim(fields[header.field_count - 1]));
  int fewest_before = -1;
  int rows_before = 0;
  std::size_t end = start;  // The line before ends at end - 1, its line end.
  for (int lines = 0; end > 0 && rows_before < kRowsBeforeFinal && lines < 4 * kRowsBeforeFinal;
       ++lines) {
    const std::size_t line_end = end - 1;
    const std::size_t previous =
        line_end == 0 ? std::string_view::npos : rows.rfind('\n', line_end - 1);
    const std::size_t begin = previous == std::string_view::npos ? 0 : previous + 1;
    const int before = last_decimals(rows.substr(begin, line_end - begin));
    if (before >= 0) {
      fewest_before = rows_before == 0 ? before : std::min(fewest_before, before);
      ++rows_before;
    }
    end = begin;
  }
  if (rows_before > 0 && decimals < fewest_before) {
    final.cut_reason = "its last field " + QuoteForMessage(last_field) + " has " +
                       std::to_string(decimals) + " decimals, the " + std::to_string(rows_before) +
                       " rows before it at least " + std::to_string(fewest_before);
  }
  return final;
}

}  // namespace csv
}  // namespace ironfit
