// CountNewlines counts as std::count does, at every length around its 255-byte blocks, for texts
// of no line ends, of nothing but line ends (a block's 8-bit count at its largest), and of bytes
// of every value.
#include "common/count_newlines.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <string>

namespace ironfit {
namespace {

std::size_t Reference(const std::string& text) {
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
}

TEST(CountNewlinesTest, CountsAsStdCountAtEveryLengthAroundItsBlocks) {
  std::mt19937 random(7);
  for (std::size_t length = 0; length <= 1100; ++length) {
    std::string none(length, 'x');
    std::string all(length, '\n');
    std::string mixed(length, '\0');
    for (char& byte : mixed) byte = static_cast<char>(random() % 256);
    for (const std::string* text : {&none, &all, &mixed}) {
      ASSERT_EQ(CountNewlines(*text), Reference(*text)) << "length " << length;
    }
  }
}

TEST(CountNewlinesTest, CountsWithinAViewOfALargerText) {
  const std::string text = "a\nb\n\nc" + std::string(600, '\n') + "d\n";
  for (std::size_t from : {0, 1, 2, 300}) {
    const std::string_view view = std::string_view(text).substr(from, 400);
    EXPECT_EQ(CountNewlines(view),
              static_cast<std::size_t>(std::count(view.begin(), view.end(), '\n')));
  }
}

}  // namespace
}  // namespace ironfit
