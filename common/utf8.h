// The one rule for text from outside (column names, IMU ids, file names, request parameters):
// well-formed UTF-8 as RFC 3629 defines it. Every reader checks text with it and every writer
// relies on it, so that what is accepted is written back byte for byte and what is refused is
// refused everywhere with the same reason.
//
// Well-formed means: no stray continuation byte, no overlong form (C0, C1, E0 80..9F,
// F0 80..8F), no UTF-16 surrogate (ED A0..BF, i.e. U+D800..U+DFFF), nothing above U+10FFFF
// (F4 90.. and F5..FF), and no sequence cut short. These are the sequences JSON, HTML and
// terminals cannot carry; a lenient check that let them through once made a report print
// invalid UTF-8 while the JSON file wrote U+FFFD for the same name.
#ifndef IRONFIT_COMMON_UTF8_H_
#define IRONFIT_COMMON_UTF8_H_

#include <cstddef>
#include <string>
#include <string_view>

namespace ironfit {

// The length (1 to 4) of the well-formed sequence that starts at text[i], or 0 when none does.
std::size_t Utf8SequenceLength(std::string_view text, std::size_t i);

// True when the whole of `text` is well-formed UTF-8.
bool IsUtf8(std::string_view text);

// The offset of the first byte that does not start a well-formed sequence, or text.size().
std::size_t FirstInvalidUtf8(std::string_view text);

// `text` with control characters and bytes that are not well-formed UTF-8 written as \xNN, and
// cut after `max_bytes` with "...": never invalid UTF-8 itself, and well-formed text without
// control characters comes back unchanged. For text that must be shown whatever it holds, such
// as a file name (the file system's names are bytes) or a client's request line.
std::string PrintableUtf8(std::string_view text, std::size_t max_bytes = std::string_view::npos);

// `text` for a message: PrintableUtf8 in single quotes, cut after `max_bytes`.
std::string QuoteForMessage(std::string_view text, std::size_t max_bytes = 40);

}  // namespace ironfit

#endif  // IRONFIT_COMMON_UTF8_H_
