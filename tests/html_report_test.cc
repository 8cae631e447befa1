// The HTML report: well-formed (XHTML syntax), self-contained, with the text report's numbers,
// escaped names, an error box for an IMU that failed, and the plots inline; rendered by
// headless Chromium when it is installed.
#include "report/html_report.h"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <algorithm>
#include <cctype>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "report/report_model.h"
#include "report/svg_plots.h"
#include "report/text_report.h"
#include "report/text_table.h"
#include "report/verdict.h"
#include "solver/quality_gates.h"
#include "solver/synthetic.h"
#include "tests/devtools_browser.h"
#include "tests/test_chain.h"
#include "tests/testing.h"
#include "tests/xml_check.h"

namespace ironfit {
namespace {

std::size_t Occurrences(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// Two IMUs as `ironfit fit` makes them: one calibrated from a hemisphere with spikes (so it has
// outliers and warnings) with the firmware formula judged, and one on a plane, which fails.
class HtmlReportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    SyntheticOptions o;
    o.samples = 3000;
    o.distortion =
        DistortionFromAxes(Eigen::Vector3d(1.1, 1.0, 0.92), Eigen::Vector3d(20, -30, 45));
    o.coverage = Coverage::kHemisphere;
    o.outlier_fraction = 0.03;
    o.seed = 11;
    good_ = MakeSyntheticSamples(o).field_ut;
    o.coverage = Coverage::kPlane;
    o.outlier_fraction = 0.0;
    o.samples = 500;
    plane_ = MakeSyntheticSamples(o).field_ut;

    CalibrateOptions options;
    options.firmware = FirmwareOptions();
    results_.push_back(Calibrate("0", good_, options));
    results_.push_back(Calibrate("1", plane_, CalibrateOptions()));
    ASSERT_TRUE(results_[0].fit_ok) << results_[0].status.message();
    ASSERT_TRUE(results_[0].firmware.has_value());
    ASSERT_FALSE(results_[1].status.ok());
    chain_ = MakeChain(SensorModel::kGeneric);
  }

  static ImuCalibration Calibrate(const std::string& name,
                                  const std::vector<Eigen::Vector3d>& samples,
                                  const CalibrateOptions& options) {
    SampleCounts counts;
    counts.read = samples.size();
    return CalibrateImu(name, samples, counts, options);
  }

  std::string Report(const std::string& source = "samples.csv") const {
    return FormatHtmlReport(source, chain_, results_, {&good_, &plane_}, "2026-12-14 20:45 UTC");
  }

  std::vector<Eigen::Vector3d> good_;
  std::vector<Eigen::Vector3d> plane_;
  std::vector<ImuCalibration> results_;
  SensorChain chain_;
};

TEST_F(HtmlReportTest, IsWellFormed) {
  if (!HaveCommand("xmllint")) GTEST_SKIP() << "xmllint is not installed (Debian: libxml2-utils)";
  EXPECT_TRUE(WellFormedXml(Report(), "report"));
  EXPECT_TRUE(WellFormedXml(Report("a&b <c> \"d\" 'e'.csv"), "escaped"));
  // The check itself can fail.
  EXPECT_FALSE(WellFormedXml("<!DOCTYPE html>\n<html><body><p>a & b</body></html>", "broken"));
}

TEST_F(HtmlReportTest, IsSelfContained) {
  std::string html = Report();
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_NE(html.find("<meta charset=\"utf-8\"/>"), std::string::npos);
  EXPECT_NE(html.find("<style>"), std::string::npos);
  for (const char* external : {"<script", "<link", " src=", "url(", "@import"}) {
    EXPECT_EQ(html.find(external), std::string::npos) << external;
  }
  // Namespace names are identifiers, not fetched; nothing else may point off the page.
  for (const char* ns : {"http://www.w3.org/1999/xhtml", "http://www.w3.org/2000/svg"}) {
    for (std::size_t at; (at = html.find(ns)) != std::string::npos;) html.erase(at, strlen(ns));
  }
  EXPECT_EQ(html.find("http"), std::string::npos);
  EXPECT_EQ(html.find("//"), std::string::npos);
}

// The numbers are the text report's, formatted the same way.
TEST_F(HtmlReportTest, ShowsTheTextReportsNumbers) {
  const std::string html = Report();
  const std::string text = FormatTextReport("samples.csv", chain_, results_);
  const ImuCalibration& imu = results_[0];
  const auto expect_both = [&](const std::string& number, const std::string& what) {
    EXPECT_NE(text.find(number), std::string::npos) << what << " " << number << " (text)";
    EXPECT_NE(html.find(">" + number + "</td>"), std::string::npos) << what << " " << number;
  };
  for (int i = 0; i < 3; ++i) {
    expect_both(FormatFixed(imu.fit.calibration.offset_ut[i], 3), "fit offset");
    expect_both(FormatFixed(imu.fit.offset_stddev_ut[i], 3), "offset σ");
    expect_both(FormatFixed(imu.minmax.offset_ut[i], 3), "min/max offset");
  }
  expect_both(FormatFixed(imu.fit.calibration.soft_iron(0, 1), 5), "soft iron xy");
  expect_both(FormatFixed(imu.fit.soft_iron_stddev(0, 1), 5), "soft iron xy σ");
  expect_both(FormatFixed(imu.fit.calibration.radius_ut, 3), "radius");
  expect_both(FormatFixed(imu.fit_residuals.rms_ut, 3), "fit rms");
  expect_both(FormatFixed(imu.fit_residuals.p95_abs_ut, 3), "fit p95");
  expect_both(FormatFixed(imu.minmax_residuals.rms_percent, 2), "min/max rms %");
  expect_both(FormatFixed(imu.firmware->residuals.rms_ut, 3), "firmware rms");
  EXPECT_NE(html.find(">" + FormatFixed(imu.minmax_vs_fit.max_deg, 2) + "</td>"),
            std::string::npos);
  EXPECT_NE(html.find(">" + FormatFixed(imu.fit.direction_uncertainty.max_deg, 3) + "</td>"),
            std::string::npos);
  // The sample counts, and the fit's column under the model's name.
  EXPECT_NE(html.find("<span class=\"n\">" + std::to_string(imu.samples.outliers) + "</span>"),
            std::string::npos);
  EXPECT_NE(html.find("fit (full)"), std::string::npos);
  EXPECT_NE(html.find("2026-12-14 20:45 UTC"), std::string::npos);
  EXPECT_NE(html.find(XmlEscape(chain_.Describe())), std::string::npos);
}

TEST_F(HtmlReportTest, EscapesTheFileName) {
  const std::string html = Report("logs/a&b <c> \"d\".csv");
  EXPECT_NE(html.find("logs/a&amp;b &lt;c&gt; &quot;d&quot;.csv"), std::string::npos);
  EXPECT_EQ(html.find("a&b"), std::string::npos);
  EXPECT_EQ(html.find("<c>"), std::string::npos);
}

TEST_F(HtmlReportTest, ShowsWarningsAndTheFailure) {
  const std::string html = Report();
  ASSERT_FALSE(results_[0].warnings.empty());
  for (const std::string& w : results_[0].warnings) {
    const std::string problem = w.substr(0, w.find(": "));
    EXPECT_NE(html.find(XmlEscape(problem)), std::string::npos) << w;
  }
  EXPECT_EQ(Occurrences(html, "class=\"box error\""), 1u);
  EXPECT_NE(html.find(XmlEscape(results_[1].status.message())), std::string::npos);
  EXPECT_NE(html.find("exit status 3"), std::string::npos);
  EXPECT_NE(html.find("badge fail"), std::string::npos);
  EXPECT_NE(html.find("badge ok"), std::string::npos);
}

// Five plots of the calibrated IMU, four of the failed one (no fit), none without samples.
TEST_F(HtmlReportTest, InlinesThePlots) {
  const std::string html = Report();
  EXPECT_EQ(Occurrences(html, "<svg "), 9u);
  const std::string without =
      FormatHtmlReport("samples.csv", chain_, results_, {&good_}, "2026-12-14 20:45 UTC");
  EXPECT_EQ(Occurrences(without, "<svg "), 5u);
  EXPECT_NE(without.find("No plots"), std::string::npos);
  const std::string none = FormatHtmlReport("samples.csv", chain_, results_, {}, "");
  EXPECT_EQ(Occurrences(none, "<svg "), 0u);
  // Empty input: a valid page that says so.
  EXPECT_NE(FormatHtmlReport("empty.csv", chain_, {}, {}, "").find("No IMU"), std::string::npos);
}

// An IMU whose samples were not even finite is reported, not crashed on.
TEST_F(HtmlReportTest, SurvivesNonFiniteSamples) {
  std::vector<Eigen::Vector3d> bad = plane_;
  bad[3] = Eigen::Vector3d(std::nan(""), 1.0, 2.0);
  std::vector<ImuCalibration> results = {Calibrate("nan", bad, CalibrateOptions())};
  ASSERT_FALSE(results[0].status.ok());
  const std::string html = FormatHtmlReport("bad.csv", chain_, results, {&bad}, "");
  EXPECT_NE(html.find("exit status 2"), std::string::npos);
  if (HaveCommand("xmllint")) {
    EXPECT_TRUE(WellFormedXml(html, "nan"));
  }
}

// The browser's command line for a page, with a profile of its own.
std::string ChromiumCommand(const std::string& browser, const std::string& profile,
                            const std::string& what, const std::string& html) {
  return "timeout 120 " + browser +
         " --headless --no-sandbox --disable-gpu --hide-scrollbars"
         " --user-data-dir='" +
         profile + "' " + what + " --window-size=1200,2400 'file://" + html + "'";
}

// Headless Chromium renders the page into a picture (CI installs it; skipped elsewhere without it).
TEST_F(HtmlReportTest, RendersInChromium) {
  const std::string browser = ChromiumOnPath();
  if (browser.empty()) IRONFIT_SKIP_OR_FAIL_IN_CI("no chromium on PATH (Debian: chromium)");
  const std::string html = TempPath("render.html");
  const std::string png = TempPath("render.png");
  const std::string profile = TempPath("chromium_profile");
  WriteFile(html, Report());
  std::filesystem::remove(png);
  const std::string command =
      ChromiumCommand(browser, profile, "--screenshot='" + png + "'", html) + " > /dev/null 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  ASSERT_TRUE(std::filesystem::exists(png));
  std::ifstream in(png, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(bytes.substr(0, 8), "\x89PNG\r\n\x1a\n");
  // A blank 1200×2400 page compresses to a few kB; tables and plots do not.
  EXPECT_GT(bytes.size(), 50000u);
  std::filesystem::remove_all(profile);
}

// The verdict as Chromium parsed the page: the DOM it dumps holds the page-level banner first
// in <main>, green PASS for a calibration that passes every gate, red FAIL with the failed gate,
// its value and its limit for one that fails (the same samples judged by a 0.1 % rms gate,
// below their 0.3 µT noise, 0.6 % of 48 µT), and never the other's class.
TEST_F(HtmlReportTest, ChromiumShowsThePageVerdict) {
  const std::string browser = ChromiumOnPath();
  if (browser.empty()) IRONFIT_SKIP_OR_FAIL_IN_CI("no chromium on PATH (Debian: chromium)");
  SyntheticOptions o;
  o.samples = 3000;
  o.seed = 4;
  const std::vector<Eigen::Vector3d> samples = MakeSyntheticSamples(o).field_ut;
  ImuCalibration result = Calibrate("0", samples, CalibrateOptions());
  ASSERT_TRUE(result.fit_ok);
  QualityGates strict;
  strict.max_rms_percent = 0.1;
  struct Case {
    QualityGates gates;
    std::string banner;  // The class and the word Chromium must show.
    std::string word;
  };
  for (const Case& c : {Case{QualityGates(), "banner pass", "PASS"},
                        Case{strict, "banner fail", "FAIL: a quality gate failed"}}) {
    result.verdict = ApplyQualityGates(result, c.gates);
    const std::string html = TempPath("verdict.html");
    const std::string dom = TempPath("verdict_dom.html");
    const std::string profile = TempPath("chromium_verdict_profile");
    WriteFile(html, FormatHtmlReport("samples.csv", chain_, {result}, {&samples}, ""));
    const std::string command =
        ChromiumCommand(browser, profile, "--dump-dom", html) + " > '" + dom + "' 2>/dev/null";
    ASSERT_EQ(std::system(command.c_str()), 0) << command;
    const std::string page = Slurp(dom);
    const std::size_t main = page.find("<main>");
    const std::size_t banner = page.find("<section class=\"" + c.banner + "\" id=\"verdict\"");
    ASSERT_NE(banner, std::string::npos) << page.substr(0, 2000);
    EXPECT_LT(main, banner);
    EXPECT_LT(banner, page.find("<section class=\"imu\""));
    EXPECT_NE(page.find("<p class=\"word\">" + c.word + "</p>", banner), std::string::npos);
    EXPECT_EQ(page.find(c.word == "PASS" ? "banner fail" : "banner pass"), std::string::npos);
    if (c.word != "PASS") {
      const auto rms =
          std::find_if(result.verdict->gates.begin(), result.verdict->gates.end(),
                       [](const GateResult& g) { return g.gate == "max_rms_percent"; });
      ASSERT_NE(rms, result.verdict->gates.end());
      ASSERT_FALSE(rms->passed);
      EXPECT_NE(page.find("<li>" + XmlEscape(FormatFailedGate(*rms)) + "</li>", banner),
                std::string::npos)
          << page.substr(banner, 1500);
    } else {
      EXPECT_TRUE(result.verdict->pass);
    }
    std::filesystem::remove_all(profile);
  }
}

// One sample's heading error is the noise over the horizontal field, σ / (R·cos 60°), not the
// fit's own uncertainty: 0.5 µT of noise per axis at 48 µT turns a heading by 1.19° (1σ), the
// best case σ / R by 0.60°, while the fit's own 1σ over 5000 samples is far smaller. The σ
// estimated from 5000 residuals has a relative standard error of 1/√(2·5000) = 1 %: 5 % is 5σ.
TEST_F(HtmlReportTest, HeadingErrorIsTheNoiseOverTheHorizontalField) {
  SyntheticOptions o;
  o.noise_ut = 0.5;
  o.seed = 8;
  const std::vector<Eigen::Vector3d> samples = MakeSyntheticSamples(o).field_ut;
  const ImuCalibration result = Calibrate("0", samples, CalibrateOptions());
  ASSERT_TRUE(result.fit_ok);
  const ReportModel model = BuildReportModel("samples.csv", chain_, {result});
  ASSERT_TRUE(model.imus[0].heading.has_value());
  const ReportTable& heading = *model.imus[0].heading;
  ASSERT_EQ(heading.rows.size(), 2u);
  const double expected_deg = 0.5 / (o.field_ut * 0.5) * 180.0 / M_PI;
  EXPECT_NEAR(std::stod(heading.rows[0].cells[0]), o.field_ut * 0.5, 0.05 * o.field_ut * 0.5);
  EXPECT_NEAR(std::stod(heading.rows[0].cells[1]), expected_deg, 0.05 * expected_deg);
  EXPECT_NEAR(std::stod(heading.rows[1].cells[1]), expected_deg / 2, 0.05 * expected_deg / 2);
  EXPECT_NE(heading.rows[0].label.text.find("60° inclination"), std::string::npos);
  // Distinguished from the fit's own uncertainty, which is much smaller here.
  EXPECT_LT(result.fit.direction_uncertainty.rms_deg, 0.2 * expected_deg);
  EXPECT_NE(FormatTextReport("samples.csv", chain_, {result}).find(heading.caption),
            std::string::npos);
}

// The one model behind both reports: every caption, row label and number of every table of
// every IMU appears in the text and in the HTML (escaped), so that neither view drops a row
// the other shows.
TEST_F(HtmlReportTest, TextAndHtmlShowEveryRowOfTheModel) {
  const ReportModel model = BuildReportModel("samples.csv", chain_, results_);
  const std::string html = Report();
  const std::string text = FormatTextReport("samples.csv", chain_, results_);
  ASSERT_EQ(model.imus.size(), results_.size());
  std::size_t rows = 0;
  for (const ImuReport& imu : model.imus) {
    std::size_t cursor = text.find("\nIMU " + imu.name + ": ");
    ASSERT_NE(cursor, std::string::npos) << imu.name;
    for (const ReportTable* table : imu.Tables()) {
      EXPECT_NE(text.find(table->caption), std::string::npos) << table->caption;
      // HTML capitalises the caption.
      EXPECT_NE(html.find(XmlEscape(table->caption.substr(1))), std::string::npos)
          << table->caption;
      for (const ReportTable::Row& row : table->rows) {
        ++rows;
        const std::string label =
            row.label.unit.empty() ? row.label.text : row.label.text + " " + row.label.unit;
        EXPECT_NE(text.find(label), std::string::npos) << table->kind << ": " << label;
        EXPECT_NE(html.find("<th>" + XmlEscape(row.label.text)), std::string::npos)
            << table->kind << ": " << label;
        // The row's cells, in order, on one line of the text and in one row of the HTML.
        std::string html_cells;
        for (std::size_t c = 0; c < row.cells.size(); ++c) {
          const std::string& cell = row.cells[c];
          html_cells +=
              static_cast<int>(c) == table->uncertainty_cell ? "<td class=\"sd\">" : "<td>";
          html_cells += (cell == "FAIL" ? "<strong>FAIL</strong>" : cell) + "</td>";
        }
        EXPECT_NE(html.find(html_cells), std::string::npos) << table->kind << ": " << label;
        // Rows come in the model's order, each on a line of its own after the one before.
        const std::size_t line = text.find("\n  " + label + " ", cursor);
        ASSERT_NE(line, std::string::npos) << table->kind << ": " << label;
        cursor = line + 1;
        std::size_t at = line + 3 + label.size();
        const std::size_t end = text.find('\n', line + 1);
        for (const std::string& cell : row.cells) {
          at = text.find(cell, at);
          EXPECT_LT(at, end) << table->kind << ": " << label << " " << cell;
        }
      }
    }
    for (const std::string& note : imu.firmware_notes) {
      EXPECT_NE(html.find(XmlEscape(note)), std::string::npos) << note;
      EXPECT_NE(text.find(note.substr(0, 40)), std::string::npos) << note;
    }
  }
  // Parameters, residuals, directions, constants of the calibrated IMU; more than a handful.
  EXPECT_GT(rows, 25u);
}

// The words for users: the classic min/max method and the legacy firmware formula, never the
// names of the notes they came from.
TEST_F(HtmlReportTest, SaysLegacyFirmwareFormulaNotSeed) {
  for (const std::string& report : {Report(), FormatTextReport("samples.csv", chain_, results_)}) {
    std::string lower = report;
    for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    EXPECT_EQ(lower.find("seed"), std::string::npos);
    EXPECT_EQ(lower.find("esempio"), std::string::npos);
    EXPECT_NE(lower.find("legacy firmware formula"), std::string::npos);
  }
  EXPECT_NE(Report().find("classic min/max method"), std::string::npos);
}

}  // namespace
}  // namespace ironfit
