#include "io/line_reader.h"

#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

namespace ironfit {
namespace {

std::vector<std::string> AllLines(const std::string& text, std::size_t max_line = 65536) {
  std::istringstream in(text);
  LineReader reader(in, max_line);
  std::vector<std::string> lines;
  std::string_view line;
  LineReader::Result result;
  while ((result = reader.Next(&line)) != LineReader::Result::kEnd) {
    lines.push_back(result == LineReader::Result::kLine ? std::string(line) : "<too long>");
  }
  return lines;
}

TEST(LineReaderTest, SplitsOnNewlinesAndStripsCarriageReturns) {
  EXPECT_EQ(AllLines("a\nb\r\n\nc"), (std::vector<std::string>{"a", "b", "", "c"}));
  EXPECT_EQ(AllLines(""), std::vector<std::string>{});
  EXPECT_EQ(AllLines("\n"), std::vector<std::string>{""});
}

// Lines that cross the reader's internal block boundary come out whole.
TEST(LineReaderTest, LinesAcrossBlocksAreWhole) {
  std::string text;
  std::vector<std::string> expected;
  for (int i = 0; i < 200000; ++i) {
    expected.push_back(std::to_string(i * 7919) + ",x");
    text += expected.back() + "\n";
  }
  EXPECT_EQ(AllLines(text), expected);
}

TEST(LineReaderTest, ReportsATooLongLineAndGoesOn) {
  const std::string text = "ok\n" + std::string(5000, 'a') + "\nnext\n";
  EXPECT_EQ(AllLines(text, 100), (std::vector<std::string>{"ok", "<too long>", "next"}));
  const std::string huge = "ok\n" + std::string(3 << 20, 'a') + "\nnext";
  EXPECT_EQ(AllLines(huge, 1000), (std::vector<std::string>{"ok", "<too long>", "next"}));
}

}  // namespace
}  // namespace ironfit
