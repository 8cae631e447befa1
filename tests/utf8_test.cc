// The one UTF-8 rule (common/utf8.h) against RFC 3629's table and its classic edge cases.
#include "common/utf8.h"

#include <gtest/gtest.h>

#include <string>

namespace ironfit {
namespace {

TEST(Utf8Test, AcceptsEveryWellFormedLengthAtItsBounds) {
  for (const std::string text :
       {"", "x,y,z", "\x7f", "\xc2\x80", "\xdf\xbf", "\xe0\xa0\x80", "\xed\x9f\xbf", "\xee\x80\x80",
        "\xef\xbf\xbf", "\xf0\x90\x80\x80", "\xf4\x8f\xbf\xbf", "µT", "m\xc3\xa9x"}) {
    EXPECT_TRUE(IsUtf8(text)) << QuoteForMessage(text);
    EXPECT_EQ(FirstInvalidUtf8(text), text.size());
  }
}

TEST(Utf8Test, RefusesSurrogatesOverlongsAndWhatLiesBeyondU10FFFF) {
  // Each is refused at its first byte: a surrogate (the IMU id that once reached a report),
  // overlong forms of '/' and of U+0800, values above U+10FFFF, stray and missing bytes.
  for (const std::string text :
       {"\xed\xa0\x80", "\xed\xbf\xbf", "\xc0\xaf", "\xc1\xbf", "\xe0\x80\xaf", "\xe0\x9f\xbf",
        "\xf0\x80\x80\xaf", "\xf0\x8f\xbf\xbf", "\xf4\x90\x80\x80", "\xf5\x80\x80\x80", "\xff",
        "\x80", "\xbf", "\xc3", "\xe2\x82", "\xf0\x9f\x98", "\xe9"}) {
    EXPECT_FALSE(IsUtf8(text)) << QuoteForMessage(text);
    EXPECT_EQ(FirstInvalidUtf8(text), 0u) << QuoteForMessage(text);
  }
  EXPECT_EQ(FirstInvalidUtf8("imu \xed\xa0\x80"), 4u);
}

TEST(Utf8Test, QuoteForMessageEscapesWhatATerminalCannotShow) {
  EXPECT_EQ(QuoteForMessage("m\xc3\xa9x"), "'m\xc3\xa9x'");
  EXPECT_EQ(QuoteForMessage("a\x1b[2Jb"), "'a\\x1b[2Jb'");
  EXPECT_EQ(QuoteForMessage("\xed\xa0\x80"), "'\\xed\\xa0\\x80'");
  EXPECT_EQ(QuoteForMessage("abcdef", 3), "'abc...'");
  EXPECT_TRUE(IsUtf8(QuoteForMessage("\xff\xfe\xed\xa0\x80\xc3")));
}

// For names that must be shown whatever they hold (a file name): text comes back unchanged,
// anything else escaped, and no length limit unless asked for.
TEST(Utf8Test, PrintableUtf8KeepsTextAndEscapesTheRest) {
  const std::string long_name = std::string(300, 'a') + "µ.csv";
  EXPECT_EQ(PrintableUtf8(long_name), long_name);
  EXPECT_EQ(PrintableUtf8("r\xe9sultat.csv"), "r\\xe9sultat.csv");
  EXPECT_EQ(PrintableUtf8("a\tb\n"), "a\\x09b\\x0a");
  EXPECT_EQ(PrintableUtf8("\xf4\x90\x80\x80"), "\\xf4\\x90\\x80\\x80");
  EXPECT_EQ(PrintableUtf8("abcdef", 4), "abcd...");
  EXPECT_EQ(PrintableUtf8(""), "");
}

}  // namespace
}  // namespace ironfit
