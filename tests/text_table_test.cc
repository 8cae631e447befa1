#include "report/text_table.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cctype>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "report/xml_writer.h"
#include "tests/cli_run.h"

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

// `ironfit fit` on the bundled recordings, as a user runs it: the report says "the legacy
// firmware formula" and "the classic min/max method", never "seed" or "ESEMPIO", and the HTML
// report and the C header written beside it neither.
TEST(TextReportTest, FitOnBundledRecordingsSaysNoSeed) {
  const std::string datasets = std::string(IRONFIT_SOURCE_DIR) + "/datasets/";
  const std::string html = testing::TempDir() + "/text_report_test.html";
  const std::string header = testing::TempDir() + "/text_report_test.h";
  for (const std::string& arguments :
       {"fit --sensor=ak8963 --report=" + html + " --header=" + header + " " + datasets +
            "wwr-magcal/samples.csv",
        "fit --input_scale=100 " + datasets + "ckexplorer-lsm9ds1/samples.csv"}) {
    const CliRun run = RunIronfit(arguments, "text_report");
    ASSERT_EQ(run.exit_status, 0) << arguments << "\n" << run.err;
    std::string all = run.out + run.err;
    if (arguments.find("--report") != std::string::npos) {
      EXPECT_NE(run.out.find("the legacy firmware formula (MPU9250)"), std::string::npos)
          << run.out;
      all += Slurp(html) + Slurp(header);
      EXPECT_NE(Slurp(header).find("ironfit_legacy_offset"), std::string::npos);
    }
    for (char& c : all) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    EXPECT_EQ(all.find("seed"), std::string::npos) << arguments;
    EXPECT_EQ(all.find("esempio"), std::string::npos) << arguments;
    EXPECT_NE(all.find("min/max"), std::string::npos) << arguments;
  }
}

// A failed gate as the verdict line must show it, written here from docs/cli.md's rule (four
// significant digits, the unit from the name's end, "<" for a min_ gate) and not by the library.
std::string ExpectedFailedGate(const nlohmann::json& gate) {
  const std::string name = gate["gate"];
  const char* unit = name.size() > 8 && name.substr(name.size() - 8) == "_percent" ? " %" : "";
  const char* side = name.rfind("min_", 0) == 0 ? " < " : " > ";
  return name + " " + fmt::format("{:.4g}", gate["value"].get<double>()) + unit + side +
         fmt::format("{:.4g}", gate["limit"].get<double>()) + unit;
}

// The verdict is the report's first word on the run, after what was read and how, in the text
// and in the HTML alike, and it agrees with the exit status: a failed gate with its value (from
// the calibration file the same run wrote) and its limit; the HTML's page-level banner is red
// and above every IMU when a gate fails, green only when every gate passes.
TEST(TextReportTest, VerdictComesFirstAndAgreesWithTheExitStatus) {
  const std::string wwr = std::string(IRONFIT_SOURCE_DIR) + "/datasets/wwr-magcal/samples.csv";
  const std::string html = testing::TempDir() + "/text_report_verdict.html";
  const std::string json = testing::TempDir() + "/text_report_verdict.json";
  struct Expected {
    std::string gates;  // Extra flags.
    int exit_status;
    std::vector<std::string> failed;  // The gates that must fail, in the verdict's order.
  };
  // The recording's fit rms is 2.4 % of the radius: a 1 % gate fails it.
  for (const Expected& expected :
       {Expected{"", 0, {}}, Expected{"--max_rms_percent=1", 4, {"max_rms_percent"}},
        Expected{
            "--max_rms_percent=1 --min_coverage=0.9", 4, {"max_rms_percent", "min_coverage"}}}) {
    const CliRun run = RunIronfit("fit --sensor=ak8963 " + expected.gates + " --report=" + html +
                                      " --json=" + json + " " + wwr,
                                  "verdict");
    ASSERT_EQ(run.exit_status, expected.exit_status) << run.err;
    const nlohmann::json calibration = nlohmann::json::parse(Slurp(json));
    const nlohmann::json& failed = calibration["imus"][0]["failed_gates"];
    ASSERT_EQ(failed.size(), expected.failed.size()) << failed.dump();
    std::string verdict = "verdict: calibrated, every quality gate passes (exit 0)";
    if (!expected.failed.empty()) {
      verdict = "verdict: fails: ";
      for (std::size_t k = 0; k < failed.size(); ++k) {
        EXPECT_EQ(failed[k]["gate"], expected.failed[k]);
        verdict += (k ? ", " : "") + ExpectedFailedGate(failed[k]);
      }
      verdict += " (exit 4)";
    }
    std::istringstream lines(run.out);
    std::string line;
    for (int k = 0; k < 3; ++k) std::getline(lines, line);
    EXPECT_EQ(line, verdict) << run.out;
    const std::string page = Slurp(html);
    const std::size_t banner =
        page.find(expected.exit_status == 0 ? "<section class=\"banner pass\" id=\"verdict\""
                                            : "<section class=\"banner fail\" id=\"verdict\"");
    ASSERT_NE(banner, std::string::npos) << page.substr(0, 3000);
    EXPECT_LT(banner, page.find("<section class=\"imu\""));
    EXPECT_EQ(page.find(expected.exit_status == 0 ? "banner fail" : "banner pass"),
              std::string::npos);
    EXPECT_NE(page.find("<span class=\"verdict\">" + XmlEscape(verdict) + "</span>", banner),
              std::string::npos);
    for (const nlohmann::json& gate : failed) {
      EXPECT_NE(page.find("<li>" + XmlEscape(ExpectedFailedGate(gate)) + "</li>", banner),
                std::string::npos)
          << gate.dump();
    }
    // The IMU's badge says the same: never "calibrated" in green over a failed gate.
    EXPECT_NE(page.find(expected.exit_status == 0
                            ? "<span class=\"badge ok\">calibrated</span>"
                            : "<span class=\"badge fail\">fails a quality gate</span>"),
              std::string::npos);
  }
}

}  // namespace
}  // namespace ironfit
