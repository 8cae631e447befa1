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

char DetectSeparator(std::string_view header, bool numbers_first) {
  bool comma = false, semicolon = false, tab = false, quoted = false;
  for (char c : header) {
    if (c == '"') quoted = !quoted;
    if (quoted) continue;
    comma = comma || c == ',';
    semicolon = semicolon || c == ';';
    tab = tab || c == '\t';
  }
  if (comma && !numbers_first) return ',';
  if (semicolon) return ';';
  if (tab) return '\t';
  if (comma) return ',';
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

std::string QuoteError::Message() const {
  const std::string where = "field " + std::to_string(field) + ": ";
  switch (kind) {
    case kNotClosed:
      return where +
             "a quote (\") is opened and not closed on this line (a quoted field cannot "
             "span lines)";
    case kTextAfterQuote:
      return where + "text after the closing quote (write a quote inside a quoted field as \"\")";
    case kNone:
      break;
  }
  return "";
}

namespace {

bool IsBlank(char c) { return c == ' ' || c == '\t'; }

// One quoted field from line[*i] (its opening quote) on: its text into *field, *i past the
// closing quote.
bool ReadQuoted(std::string_view line, std::size_t* i, std::string* unquoted,
                std::string_view* field) {
  std::size_t k = *i + 1;
  const std::size_t start = k;
  bool doubled = false;
  for (;; ++k) {
    k = line.find('"', k);
    if (k == std::string_view::npos) return false;
    if (k + 1 < line.size() && line[k + 1] == '"') {
      doubled = true;
      ++k;
      continue;
    }
    break;
  }
  *field = line.substr(start, k - start);
  *i = k + 1;
  if (!doubled) return true;
  const std::size_t at = unquoted->size();
  for (std::size_t j = 0; j < field->size(); ++j) {
    unquoted->push_back((*field)[j]);
    if ((*field)[j] == '"') ++j;  // The second of a pair.
  }
  *field = std::string_view(unquoted->data() + at, unquoted->size() - at);
  return true;
}

}  // namespace

std::size_t SplitRow(std::string_view line, char separator, std::vector<std::string_view>* fields,
                     std::string* unquoted, QuoteError* error) {
  *error = QuoteError();
  if (line.find('"') == std::string_view::npos) return Split(line, separator, fields);
  unquoted->clear();
  unquoted->reserve(line.size());  // No reallocation below: the views stay valid.
  const bool spaces = separator == kWhitespace;
  std::size_t count = 0;
  std::size_t i = 0;
  for (;;) {
    if (spaces) {
      while (i < line.size() && IsBlank(line[i])) ++i;
      if (i == line.size()) break;
    }
    // A quote after blanks opens a quoted field; the blanks around it are not its text.
    std::size_t j = i;
    while (j < line.size() && IsBlank(line[j]) && line[j] != separator) ++j;
    std::string_view field;
    if (j < line.size() && line[j] == '"') {
      i = j;
      if (!ReadQuoted(line, &i, unquoted, &field)) {
        *error = {QuoteError::kNotClosed, count + 1};
        return count;
      }
      if (!spaces) {
        while (i < line.size() && IsBlank(line[i]) && line[i] != separator) ++i;
      }
      if (i < line.size() && (spaces ? !IsBlank(line[i]) : line[i] != separator)) {
        *error = {QuoteError::kTextAfterQuote, count + 1};
        return count;
      }
    } else {
      const std::size_t start = i;
      while (i < line.size() && (spaces ? !IsBlank(line[i]) : line[i] != separator)) ++i;
      field = line.substr(start, i - start);
    }
    if (count < fields->size()) (*fields)[count] = field;
    ++count;
    if (i >= line.size()) break;
    if (!spaces) ++i;  // Past the separator: a separator at the end makes an empty last field.
  }
  return count;
}

int DecimalsOf(std::string_view field, bool decimal_comma) {
  const std::size_t point = field.find(decimal_comma ? ',' : '.');
  if (point == std::string_view::npos) return 0;
  int digits = 0;
  for (std::size_t i = point + 1; i < field.size() && field[i] >= '0' && field[i] <= '9'; ++i) {
    ++digits;
  }
  return digits;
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
