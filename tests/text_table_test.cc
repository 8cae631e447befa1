#include "report/text_table.h"

#include <gtest/gtest.h>

#include <cctype>
#include <sstream>
#include <string>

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

// The verdict is the report's first word on the run, after what was read and how, in the text
// and in the HTML alike, and it agrees with the exit status.
TEST(TextReportTest, VerdictComesFirstAndAgreesWithTheExitStatus) {
  const std::string wwr = std::string(IRONFIT_SOURCE_DIR) + "/datasets/wwr-magcal/samples.csv";
  const std::string html = testing::TempDir() + "/text_report_verdict.html";
  struct Expected {
    std::string gates;  // Extra flags.
    int exit_status;
    std::string verdict;
  };
  // The recording's fit rms is 2.4 % of the radius: a 1 % gate fails it.
  for (const Expected& expected :
       {Expected{"", 0, "verdict: calibrated, every quality gate passes (exit 0)"},
        Expected{"--max_rms_percent=1", 4, "verdict: FAIL, IMU 0 fails max_rms_percent (exit 4)"},
        Expected{"--max_rms_percent=1 --min_coverage=0.9", 4,
                 "verdict: FAIL, IMU 0 fails max_rms_percent, min_coverage (exit 4)"}}) {
    const CliRun run = RunIronfit(
        "fit --sensor=ak8963 " + expected.gates + " --report=" + html + " " + wwr, "verdict");
    ASSERT_EQ(run.exit_status, expected.exit_status) << run.err;
    std::istringstream lines(run.out);
    std::string line;
    for (int k = 0; k < 3; ++k) std::getline(lines, line);
    EXPECT_EQ(line, expected.verdict) << run.out;
    const std::string page = Slurp(html);
    EXPECT_NE(page.find("<span class=\"verdict\">" + expected.verdict + "</span>"),
              std::string::npos);
    // The IMU's badge says the same: never "calibrated" in green over a failed gate.
    EXPECT_NE(page.find(expected.exit_status == 0
                            ? "<span class=\"badge ok\">calibrated</span>"
                            : "<span class=\"badge fail\">fails a quality gate</span>"),
              std::string::npos);
  }
}

}  // namespace
}  // namespace ironfit
