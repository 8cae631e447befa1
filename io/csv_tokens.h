// The samples CSV reader's tokens (io/samples_csv.h): a line cut into fields, a field read as a
// number, and what a line that does not split as the header does may show about why. Nothing
// here knows which column is which (io/csv_header.h) or reads rows (io/csv_rows.h).
#ifndef IRONFIT_IO_CSV_TOKENS_H_
#define IRONFIT_IO_CSV_TOKENS_H_

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace ironfit {
namespace csv {

// No samples file has a longer line; a longer one is a binary file or has no line ends.
inline constexpr std::size_t kMaxLineBytes = 65536;
// A separator of kWhitespace splits on runs of spaces and tabs.
inline constexpr char kWhitespace = ' ';

// Without surrounding spaces and tabs, and then without surrounding double quotes. Inline: the
// row reader calls it for every field.
inline std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  if (s.size() >= 2 && s.front() == '"' && s.back() == '"') s = s.substr(1, s.size() - 2);
  return s;
}

// ASCII lower case: column names are matched regardless of case.
std::string Lower(std::string_view s);

// A blank line or a # comment.
bool IsSkipped(std::string_view line);

// The text after a UTF-8 byte-order mark, as spreadsheets write one.
std::string_view WithoutByteOrderMark(std::string_view text);

// The separator of the file, from its header: comma, else semicolon, else tab, else spaces.
char DetectSeparator(std::string_view header);

// Splits a line into fields; returns the number of fields, filling at most fields->size().
std::size_t Split(std::string_view line, char separator, std::vector<std::string_view>* fields);

// Why a row has another number of fields (count) than the header (expected), as far as the row
// shows it, as a parenthesised remark to append to the message.
std::string FieldCountHint(std::string_view row, char separator, std::size_t count,
                           std::size_t expected);

enum class NumberError { kNone, kEmpty, kNotANumber, kNotFinite, kOutOfRange };

// Parses a whole (trimmed) field as a double; decimal_comma lets "1,5" mean 1.5.
NumberError ParseNumber(std::string_view field, bool decimal_comma, double* value);

}  // namespace csv
}  // namespace ironfit

#endif  // IRONFIT_IO_CSV_TOKENS_H_
