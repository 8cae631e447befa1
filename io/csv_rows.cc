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
    const auto [next, ec] = std::from_chars(p, end, parsed[k]);
    if (ec != std::errc() || !std::isfinite(parsed[k])) return false;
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
    if (options_.integers_only && (*value)[k] != std::floor((*value)[k])) {
      return part->Fail(
          line,
          where() + QuoteForMessage(trimmed) + " is not a whole count" +
              (options_.range_description.empty() ? "" : " (" + options_.range_description + ")"));
    }
    if ((*value)[k] < options_.min_value || (*value)[k] > options_.max_value) {
      std::ostringstream message;
      message << QuoteForMessage(trimmed) << " is outside " << options_.min_value << ".."
              << options_.max_value;
      if (!options_.range_description.empty()) message << ", " << options_.range_description;
      return part->Fail(line, where() + message.str());
    }
  }
  return true;
}

bool RowParser::AddImuId(int64_t line, RowsPart* part) const {
  // Built only on error, as the rest of a message.
  auto column = [this] { return QuoteForMessage(options_.imu_column); };
  const std::string id(Trim(part->fields[header_.imu_index]));
  if (id.empty()) return part->Fail(line, "empty IMU id in column " + column());
  auto [it, inserted] = part->imu_ids.emplace(id, static_cast<uint32_t>(part->imu_names.size()));
  if (inserted) {
    // The id names the IMU in the report, the messages, the JSON and the C header.
    if (std::any_of(id.begin(), id.end(),
                    [](char c) { return IsControl(static_cast<unsigned char>(c)); })) {
      return part->Fail(line, "IMU id " + QuoteForMessage(id) + " in column " + column() +
                                  " holds control characters: is the column text?");
    }
    if (!IsUtf8(id)) {
      return part->Fail(line,
                        "IMU id " + QuoteForMessage(id) + " in column " + column() + kNotUtf8);
    }
    if (part->imu_names.size() >= kMaxImus) {
      return part->Fail(line, "column " + column() + " has more than " + std::to_string(kMaxImus) +
                                  " different values: is it a sensor id?");
    }
    part->imu_names.push_back(id);
  }
  part->imu.push_back(it->second);
  return true;
}

bool RowParser::AddOverflowFlag(int64_t line, RowsPart* part) const {
  double flag;
  const std::string_view field = part->fields[header_.overflow_index];
  if (ParseNumber(field, header_.separator != ',', &flag) != NumberError::kNone || flag < 0 ||
      flag > 255 || flag != std::floor(flag)) {
    return part->Fail(line, "overflow column " + QuoteForMessage(header_.overflow_name()) + ": " +
                                QuoteForMessage(field) + " is not a flag or status byte (0..255)");
  }
  const uint32_t bits = static_cast<uint32_t>(flag);
  part->overflow.push_back(header_.overflow_mask ? (bits & header_.overflow_mask) != 0 : bits != 0);
  return true;
}

bool RowParser::CheckText(std::string_view row, int64_t line, RowsPart* part) const {
  const std::size_t bad = FirstInvalidUtf8(row);
  if (bad == row.size()) return true;
  // The field that holds the byte (fields are views into row; a separator is ASCII).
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

bool RowParser::ParseRow(std::string_view row, int64_t line, RowsPart* part) const {
  const std::size_t count = Split(row, header_.separator, &part->fields);
  if (count != header_.field_count) {
    return part->Fail(line, "has " + std::to_string(count) + (count == 1 ? " field" : " fields") +
                                ", the header has " + std::to_string(header_.field_count) +
                                FieldCountHint(row, header_.separator, count, header_.field_count));
  }
  Eigen::Vector3d value;
  if (!ParseFields(line, part, &value)) return false;
  if (header_.imu_index >= 0 && !AddImuId(line, part)) return false;
  if (header_.overflow_index >= 0 && !AddOverflowFlag(line, part)) return false;
  if (!CheckText(row, line, part)) return false;
  part->Add(value, line);
  return true;
}

void RowParser::ParseRange(std::string_view text, RowsPart* part) const {
  part->fields.assign(header_.field_count + 1, std::string_view());  // A spare: extra fields.
  const char* p = text.data();
  const char* const end = p + text.size();
  while (p < end) {
    const int64_t line = ++part->line_count;
    // Plain rows straight from the text; anything else a line at a time through ParseRow,
    // which also says what is wrong.
    if (header_.simple_rows && ParseSimpleRow(&p, end, line, part)) continue;
    const char* newline = static_cast<const char*>(std::memchr(p, '\n', end - p));
    std::string_view row(p, (newline != nullptr ? newline : end) - p);
    p = newline != nullptr ? newline + 1 : end;
    if (row.size() > kMaxLineBytes) {
      part->Fail(line, "line is longer than " + std::to_string(kMaxLineBytes) +
                           " bytes: not a samples CSV?");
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

}  // namespace csv
}  // namespace ironfit
