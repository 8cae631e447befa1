// The number of '\n' bytes in a text, for the passes that count lines before they read them (a
// CSV body's rows, a request head's lines, the line of a byte offset).
//
// Written here rather than with std::count: GCC compiles std::count over chars to a byte-by-byte
// loop with a 64-bit counter, 6.7 µs for a 25 KB body of 2,000 rows on this machine; blocks of
// 255 bytes counted into an 8-bit counter vectorise and take 0.35 µs.
#ifndef IRONFIT_COMMON_COUNT_NEWLINES_H_
#define IRONFIT_COMMON_COUNT_NEWLINES_H_

#include <cstddef>
#include <string_view>

namespace ironfit {

inline std::size_t CountNewlines(std::string_view text) {
  const unsigned char* bytes = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t size = text.size();
  constexpr std::size_t kBlock = 255;  // An 8-bit counter cannot overflow within a block.
  std::size_t count = 0;
  std::size_t i = 0;
  for (; i + kBlock <= size; i += kBlock) {
    unsigned char in_block = 0;
    for (std::size_t j = 0; j < kBlock; ++j) in_block += bytes[i + j] == '\n' ? 1 : 0;
    count += in_block;
  }
  for (; i < size; ++i) count += bytes[i] == '\n' ? 1 : 0;
  return count;
}

}  // namespace ironfit

#endif  // IRONFIT_COMMON_COUNT_NEWLINES_H_
