#include "io/json_format.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

namespace ironfit {
namespace {

TEST(JsonFormatTest, VectorsAndMatrixRowsStayOnOneLine) {
  nlohmann::ordered_json document;
  document["name"] = "a";
  document["offset_ut"] = {1.5, -2.0, 0.1};
  document["soft_iron"] = {{1.0, 0.0}, {0.0, 1.0}};
  document["list"] = nlohmann::ordered_json::array();
  document["nested"] = {{"k", true}};
  const std::string text = FormatJson(document);
  EXPECT_EQ(text,
            "{\n"
            "  \"name\": \"a\",\n"
            "  \"offset_ut\": [1.5, -2.0, 0.1],\n"
            "  \"soft_iron\": [\n"
            "    [1.0, 0.0],\n"
            "    [0.0, 1.0]\n"
            "  ],\n"
            "  \"list\": [],\n"
            "  \"nested\": {\n"
            "    \"k\": true\n"
            "  }\n"
            "}\n");
  EXPECT_EQ(nlohmann::ordered_json::parse(text), document);
}

TEST(JsonFormatTest, KeepsRoundTripPrecision) {
  const nlohmann::ordered_json document = {{"v", {0.1 + 0.2, 1e-300}}};
  const nlohmann::json parsed = nlohmann::json::parse(FormatJson(document));
  EXPECT_EQ(parsed["v"][0].get<double>(), 0.1 + 0.2);
  EXPECT_EQ(parsed["v"][1].get<double>(), 1e-300);
}

// The numbers FormatJson and DumpJson write without dump() (json_format.cc) are dump()'s bytes:
// doubles of every magnitude and sign (shortest round-trip digits, exponents, integral values
// with ".0", negative zero, subnormals), integers at their limits, booleans and null, in nested
// objects and arrays, empty ones too.
nlohmann::ordered_json ManyScalars() {
  std::mt19937_64 random(5);
  std::uniform_real_distribution<double> mantissa(-10.0, 10.0);
  std::uniform_int_distribution<int> exponent(-320, 300);  // Finite: inf is null.
  nlohmann::ordered_json doubles = nlohmann::ordered_json::array();
  for (int i = 0; i < 5000; ++i)
    doubles.push_back(mantissa(random) * std::pow(10.0, exponent(random)));
  for (double x :
       {0.0, -0.0, 1.0, -1.0, 0.1, 1e-5, 1e-4, 123456789012345678.0, 1e15, 1e16, 1e17, 1e21, 1e22,
        5e-324, 2.2250738585072014e-308, 1.7976931348623157e308, 48.0, 0.15, 1.0 / 3.0}) {
    doubles.push_back(x);
  }
  nlohmann::ordered_json document;
  document["doubles"] = doubles;
  document["integers"] = {0, -1, 1, std::numeric_limits<int64_t>::min(),
                          std::numeric_limits<int64_t>::max()};
  document["unsigned"] = std::numeric_limits<uint64_t>::max();
  document["flags"] = {true, false, nullptr};
  document["empty"] = {{"object", nlohmann::ordered_json::object()},
                       {"array", nlohmann::ordered_json::array()}};
  document["nested"] = {{{"a", {1.5, {2.5, "x\"y"}}}}, "tab\there", "µT"};
  return document;
}

TEST(JsonFormatTest, DumpJsonIsDumpsBytes) {
  const nlohmann::ordered_json document = ManyScalars();
  EXPECT_EQ(DumpJson(document), document.dump());
}

TEST(JsonFormatTest, FormatJsonWritesEachNumberAsDumpDoes) {
  const nlohmann::ordered_json document = ManyScalars();
  const std::string text = FormatJson(document);
  // The flat array of doubles is one line: its elements, ", "-separated, are dump()'s.
  std::string expected;
  for (const auto& x : document["doubles"]) expected += (expected.empty() ? "" : ", ") + x.dump();
  EXPECT_NE(text.find("\"doubles\": [" + expected + "]"), std::string::npos);
  EXPECT_EQ(nlohmann::ordered_json::parse(text), document);
  // Non-finite doubles are null, as dump() writes them.
  const nlohmann::ordered_json odd = {{"v", {std::nan(""), INFINITY, -INFINITY}}};
  EXPECT_EQ(DumpJson(odd), odd.dump());
  EXPECT_EQ(FormatJson(odd), "{\n  \"v\": [null, null, null]\n}\n");
}

}  // namespace
}  // namespace ironfit
