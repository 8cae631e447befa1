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

// Without surrounding spaces and tabs. Quotes are not touched: SplitRow takes them off as RFC
// 4180 says, once (a field `"""a"""` is `"a"`). Inline: the row reader calls it for every field.
inline std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

// ASCII lower case: column names are matched regardless of case.
std::string Lower(std::string_view s);

// A blank line or a # comment.
bool IsSkipped(std::string_view line);

// The text after a UTF-8 byte-order mark, as spreadsheets write one.
std::string_view WithoutByteOrderMark(std::string_view text);

// The separator of the file, from its header: comma, else semicolon, else tab, else spaces;
// text between double quotes is not looked at. numbers_first: semicolon, else tab, else comma,
// else spaces, for a first line of numbers, whose commas may be decimal commas.
char DetectSeparator(std::string_view header, bool numbers_first = false);

// Splits a line into fields; returns the number of fields, filling at most fields->size().
// Quotes are not special: for a line without a double quote.
std::size_t Split(std::string_view line, char separator, std::vector<std::string_view>* fields);

// Why a quoted line does not split (RFC 4180): kNone, or the 1-based field it happened in.
struct QuoteError {
  enum Kind { kNone, kNotClosed, kTextAfterQuote } kind = kNone;
  std::size_t field = 0;
  std::string Message() const;
};

// Split, with double quotes as RFC 4180 has them: a field that starts with `"` (after spaces)
// runs to the next lone `"`, separators inside it are text, and `""` in it is one `"`. Fields
// without a doubled quote are views into `line`; the others are written into *unquoted, which
// is reserved first so that the views stay valid until its next use. A line without a quote
// takes Split's path. A quoted field does not span lines: the rows are cut at line ends first.
std::size_t SplitRow(std::string_view line, char separator, std::vector<std::string_view>* fields,
                     std::string* unquoted, QuoteError* error);

// Digits after the decimal point (or comma, with decimal_comma) of a number's text, up to an
// exponent: what a row cut off in its last field loses.
int DecimalsOf(std::string_view field, bool decimal_comma);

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
