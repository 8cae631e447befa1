#include "report/text_table.h"

#include <gtest/gtest.h>

namespace ironfit {
namespace {

TEST(TextTableTest, AlignsByCharactersNotBytes) {
  TextTable table;
  table.AddRow({"name", "µT"});
  table.AddRow({"offset", "12.5"});
  EXPECT_EQ(table.Render("> "), "> name      µT\n> offset  12.5\n");
  EXPECT_EQ(DisplayWidth("µT"), 2u);
}

TEST(TextTableTest, FormatsWithoutNegativeZero) {
  EXPECT_EQ(FormatFixed(-0.0001, 3), "0.000");
  EXPECT_EQ(FormatFixed(-1.25, 1), "-1.2");
  EXPECT_EQ(FormatFixed(3.14159, 2), "3.14");
}

}  // namespace
}  // namespace ironfit
