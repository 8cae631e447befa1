#include "io/csv_tokens.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>

namespace ironfit {
namespace csv {

std::string Lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

bool IsSkipped(std::string_view line) {
  const std::string_view trimmed = Trim(line);
  return trimmed.empty() || trimmed.front() == '#';
}

std::string_view WithoutByteOrderMark(std::string_view text) {
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  return text;
}

char DetectSeparator(std::string_view header) {
  if (header.find(',') != std::string_view::npos) return ',';
  if (header.find(';') != std::string_view::npos) return ';';
  if (header.find('\t') != std::string_view::npos) return '\t';
  return kWhitespace;
}

namespace {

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

}  // namespace

// A bare carriage return (lines that end in CR only, or a line pasted in from such a file), or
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

// from_chars is locale-independent and the fastest parse the standard library has.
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

}  // namespace csv
}  // namespace ironfit
