// What the fuzz targets check beyond "no crash", shared by all of them.
//
// FUZZ_CHECK aborts with the failed condition, so that libFuzzer saves the input like any crash
// (an invariant that does not hold is a bug even when nothing overflows). The text checks are
// what a document must satisfy whatever the input held: XML and terminals want no raw control
// bytes, nlohmann::json and XML want valid UTF-8.
#ifndef IRONFIT_FUZZ_FUZZ_CHECKS_H_
#define IRONFIT_FUZZ_FUZZ_CHECKS_H_

#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "common/status.h"

#define FUZZ_CHECK(condition)                                                                 \
  do {                                                                                        \
    if (!(condition)) {                                                                       \
      std::fprintf(stderr, "%s:%d: fuzz check failed: %s\n", __FILE__, __LINE__, #condition); \
      std::abort();                                                                           \
    }                                                                                         \
  } while (0)

namespace ironfit {
namespace fuzz {

// True when text is well-formed UTF-8: no stray continuation byte, no truncated sequence, no
// overlong form, no surrogate, nothing above U+10FFFF.
inline bool IsValidUtf8(std::string_view text) {
  std::size_t i = 0;
  while (i < text.size()) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    std::size_t length = 0;
    unsigned int code = 0;
    if (c < 0x80) {
      ++i;
      continue;
    } else if (c >= 0xC2 && c <= 0xDF) {
      length = 2;
      code = c & 0x1F;
    } else if (c >= 0xE0 && c <= 0xEF) {
      length = 3;
      code = c & 0x0F;
    } else if (c >= 0xF0 && c <= 0xF4) {
      length = 4;
      code = c & 0x07;
    } else {
      return false;
    }
    if (i + length > text.size()) return false;
    for (std::size_t k = 1; k < length; ++k) {
      const unsigned char next = static_cast<unsigned char>(text[i + k]);
      if ((next & 0xC0) != 0x80) return false;
      code = (code << 6) | (next & 0x3F);
    }
    if ((length == 3 && code < 0x800) || (length == 4 && (code < 0x10000 || code > 0x10FFFF)) ||
        (code >= 0xD800 && code <= 0xDFFF)) {
      return false;
    }
    i += length;
  }
  return true;
}

// True when text holds no C0 control byte other than tab and newline, and no DEL: what may go
// to a terminal or into XML as it is.
inline bool HasNoControlBytes(std::string_view text) {
  for (const char ch : text) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if ((c < 0x20 && c != '\t' && c != '\n') || c == 0x7F) return false;
  }
  return true;
}

// A failure is one of the documented codes with a message; kOk carries none.
inline void CheckStatus(const Status& status) {
  if (status.ok()) {
    FUZZ_CHECK(status.message().empty());
    return;
  }
  FUZZ_CHECK(status.code() == Status::Code::kBadInput ||
             status.code() == Status::Code::kUndetermined);
  FUZZ_CHECK(!status.message().empty());
  FUZZ_CHECK(status.exit_status() == 2 || status.exit_status() == 3);
}

}  // namespace fuzz
}  // namespace ironfit

#endif  // IRONFIT_FUZZ_FUZZ_CHECKS_H_
