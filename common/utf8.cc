// Hand-written rather than taken from a library: none of the project's dependencies exposes a
// validator (nlohmann::json validates only while dumping, and then throws or replaces), and
// the rule is the short table of RFC 3629, section 4.
#include "common/utf8.h"

#include <cstdio>

namespace ironfit {
namespace {

unsigned char Byte(std::string_view text, std::size_t i) {
  return static_cast<unsigned char>(text[i]);
}

bool IsContinuation(unsigned char c) { return (c & 0xc0) == 0x80; }

bool IsControl(unsigned char c) { return c < 0x20 || c == 0x7f; }

}  // namespace

std::size_t Utf8SequenceLength(std::string_view text, std::size_t i) {
  if (i >= text.size()) return 0;
  const unsigned char lead = Byte(text, i);
  if (lead < 0x80) return 1;
  // The range the second byte must lie in, which is where overlong forms, surrogates and
  // values above U+10FFFF are told apart from the rest (RFC 3629's UTF8-2..UTF8-4 rules).
  std::size_t length = 0;
  unsigned char second_min = 0x80, second_max = 0xbf;
  if (lead >= 0xc2 && lead <= 0xdf) {
    length = 2;
  } else if (lead >= 0xe0 && lead <= 0xef) {
    length = 3;
    if (lead == 0xe0) second_min = 0xa0;  // Below: overlong.
    if (lead == 0xed) second_max = 0x9f;  // Above: U+D800..U+DFFF, the surrogates.
  } else if (lead >= 0xf0 && lead <= 0xf4) {
    length = 4;
    if (lead == 0xf0) second_min = 0x90;  // Below: overlong.
    if (lead == 0xf4) second_max = 0x8f;  // Above: beyond U+10FFFF.
  } else {
    return 0;  // A continuation byte, C0/C1 (always overlong), or F5..FF.
  }
  if (i + length > text.size()) return 0;
  const unsigned char second = Byte(text, i + 1);
  if (second < second_min || second > second_max) return 0;
  for (std::size_t k = 2; k < length; ++k) {
    if (!IsContinuation(Byte(text, i + k))) return 0;
  }
  return length;
}

std::size_t FirstInvalidUtf8(std::string_view text) {
  std::size_t i = 0;
  while (i < text.size()) {
    // ASCII, most of any text, a byte at a time without the table: the readers check every row.
    if (Byte(text, i) < 0x80) {
      ++i;
      continue;
    }
    const std::size_t length = Utf8SequenceLength(text, i);
    if (length == 0) return i;
    i += length;
  }
  return text.size();
}

bool IsUtf8(std::string_view text) { return FirstInvalidUtf8(text) == text.size(); }

std::string PrintableUtf8(std::string_view text, std::size_t max_bytes) {
  std::string out;
  std::size_t i = 0;
  while (i < text.size() && i < max_bytes) {
    const std::size_t length = Utf8SequenceLength(text, i);
    if (length == 0 || (length == 1 && IsControl(Byte(text, i)))) {
      char hex[8];
      std::snprintf(hex, sizeof(hex), "\\x%02x", Byte(text, i));
      out += hex;
      ++i;
    } else {
      out.append(text.substr(i, length));
      i += length;
    }
  }
  if (i < text.size()) out += "...";
  return out;
}

std::string QuoteForMessage(std::string_view text, std::size_t max_bytes) {
  return "'" + PrintableUtf8(text, max_bytes) + "'";
}

}  // namespace ironfit
