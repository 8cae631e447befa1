#include "io/json_format.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace ironfit
