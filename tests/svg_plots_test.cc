// The SVG plots: well-formed standalone XML whatever the input, geometry that can be read off
// (a calibrated sphere projects into its reference circle and reaches it), histogram counts
// that account for every used sample, and coverage cells marked empty exactly where no sample
// fell.
#include "report/svg_plots.h"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numeric>
#include <regex>
#include <set>

#include "common/utf8.h"
#include "report/xml_writer.h"
#include "solver/imu_calibration.h"
#include "solver/sphere_directions.h"
#include "solver/synthetic.h"
#include "tests/test_sphere.h"
#include "tests/xml_check.h"

namespace ironfit {
namespace {

#define REQUIRE_XMLLINT() \
  if (!HaveCommand("xmllint")) GTEST_SKIP() << "xmllint is not installed (Debian: libxml2-utils)"

struct Point {
  double x;
  double y;
};

// The dots of the path with the given class inside text (a panel or a whole figure).
std::vector<Point> PathPoints(const std::string& text, const std::string& css_class) {
  std::vector<Point> points;
  const std::size_t start = text.find("<path class=\"" + css_class + "\"");
  if (start == std::string::npos) return points;
  const std::size_t d = text.find(" d=\"", start) + 4;
  const std::string data = text.substr(d, text.find('"', d) - d);
  static const std::regex kDot("M(-?[0-9.]+) (-?[0-9.]+)h0");
  for (auto it = std::sregex_iterator(data.begin(), data.end(), kDot); it != std::sregex_iterator();
       ++it) {
    points.push_back({std::stod((*it)[1]), std::stod((*it)[2])});
  }
  return points;
}

std::vector<std::string> Panels(const std::string& svg) {
  std::vector<std::string> panels;
  const std::string open = "<g class=\"panel\">";
  for (std::size_t at = svg.find(open); at != std::string::npos; at = svg.find(open, at + 1)) {
    panels.push_back(svg.substr(at, svg.find("</g>", at) - at));
  }
  return panels;
}

struct Circle {
  double cx = 0, cy = 0, r = 0;
};
bool ReferenceCircle(const std::string& panel, Circle* circle) {
  static const std::regex kCircle(
      "<circle class=\"reference\" cx=\"(-?[0-9.]+)\" cy=\"(-?[0-9.]+)\" r=\"([0-9.]+)\"");
  std::smatch m;
  if (!std::regex_search(panel, m, kCircle)) return false;
  *circle = {std::stod(m[1]), std::stod(m[2]), std::stod(m[3])};
  return true;
}

// Every dot inside the circle and the farthest on it, to the 0.05 px rounding of the
// coordinates (twice, and once more for the radius).
void ExpectFillsItsCircle(const std::string& svg, const std::string& label) {
  const std::vector<std::string> panels = Panels(svg);
  ASSERT_EQ(panels.size(), 3u) << label;
  for (int k = 0; k < 3; ++k) {
    Circle c;
    ASSERT_TRUE(ReferenceCircle(panels[k], &c)) << label << " panel " << k;
    const std::vector<Point> points = PathPoints(panels[k], "samples");
    ASSERT_FALSE(points.empty()) << label << " panel " << k;
    double farthest = 0.0;
    for (const Point& p : points) farthest = std::max(farthest, std::hypot(p.x - c.cx, p.y - c.cy));
    EXPECT_LE(farthest, c.r + 0.15) << label << " panel " << k;
    EXPECT_GE(farthest, c.r - 0.15) << label << " panel " << k;
  }
}

TEST(SvgPlotsTest, XmlEscapeHandlesMarkupControlsAndBadUtf8) {
  EXPECT_EQ(XmlEscape("a&b<c>\"d\"'e'"), "a&amp;b&lt;c&gt;&quot;d&quot;&#39;e&#39;");
  EXPECT_EQ(XmlEscape("50 µT, 3°"), "50 µT, 3°");  // Valid UTF-8 passes.
  EXPECT_EQ(XmlEscape(std::string("a\x01") + "b"),
            "a\xEF\xBF\xBD"
            "b");
  EXPECT_EQ(XmlEscape("\xC3"), "\xEF\xBF\xBD");                  // Truncated sequence.
  EXPECT_EQ(XmlEscape("\xC0\xAF"), "\xEF\xBF\xBD\xEF\xBF\xBD");  // Overlong '/'.
  EXPECT_EQ(XmlEscape("\xED\xA0\x80"), "\xEF\xBF\xBD\xEF\xBF\xBD\xEF\xBF\xBD");  // Surrogate.
}

// A checker that accepts anything would make every well-formedness test below pass.
TEST(SvgPlotsTest, WellFormedCheckRejectsBrokenXml) {
  REQUIRE_XMLLINT();
  EXPECT_FALSE(WellFormedXml("<svg xmlns=\"http://www.w3.org/2000/svg\"><g></svg>", "broken"));
  EXPECT_FALSE(WellFormedXml("<svg xmlns=\"http://www.w3.org/2000/svg\">a & b</svg>", "amp"));
}

TEST(SvgPlotsTest, SquareMappingHasEqualScalesAndYUp) {
  const PlotMapping map = SquareMapping(Eigen::Vector2d(10.0, -20.0), 50.0, 100.0, 40.0, 300.0);
  EXPECT_DOUBLE_EQ(map.X(10.0), 250.0);  // Centre to the box's centre.
  EXPECT_DOUBLE_EQ(map.Y(-20.0), 190.0);
  EXPECT_DOUBLE_EQ(map.X(-40.0), 100.0);  // Left edge.
  EXPECT_DOUBLE_EQ(map.Y(30.0), 40.0);    // Up in µT is up on the page (smaller SVG y).
  EXPECT_DOUBLE_EQ(map.Y(-70.0), 340.0);
  EXPECT_DOUBLE_EQ(map.X(11.0) - map.X(10.0), map.Y(-20.0) - map.Y(-19.0));
}

// The projection of a perfectly calibrated sphere fills its reference circle and reaches it, in
// each plane: after a full distortion and offset undone by the calibration, and for the raw
// samples of a sphere that is only offset, about its offset.
TEST(SvgPlotsTest, CalibratedSphereProjectsOntoItsCircle) {
  Calibration truth;
  truth.offset_ut = Eigen::Vector3d(25.0, -40.0, 12.0);
  truth.soft_iron = SoftIronUndoing(
      DistortionFromAxes(Eigen::Vector3d(1.2, 1.0, 0.85), Eigen::Vector3d(20, -30, 45)));
  truth.radius_ut = 48.0;
  const std::vector<Eigen::Vector3d> samples = Distort(FibonacciSphere(2000), truth);
  ProjectionFigure figure;
  figure.title = "calibrated";
  figure.calibration = truth;
  figure.circle_radius_ut = truth.radius_ut;
  ExpectFillsItsCircle(ProjectionsSvg(figure, samples, {}), "calibrated");

  Calibration offset_only = truth;
  offset_only.soft_iron.setIdentity();
  ProjectionFigure raw;
  raw.title = "raw";
  raw.circle_centre_ut = truth.offset_ut;
  raw.circle_radius_ut = truth.radius_ut;
  ExpectFillsItsCircle(ProjectionsSvg(raw, Distort(FibonacciSphere(2000), offset_only), {}), "raw");

  // The distorted cloud does not fit the circle: the check above can fail.
  const std::vector<std::string> panels = Panels(ProjectionsSvg(raw, samples, {}));
  ASSERT_EQ(panels.size(), 3u);
  Circle c;
  ASSERT_TRUE(ReferenceCircle(panels[0], &c));
  double farthest = 0.0;
  for (const Point& p : PathPoints(panels[0], "samples")) {
    farthest = std::max(farthest, std::hypot(p.x - c.cx, p.y - c.cy));
  }
  EXPECT_GT(farthest, c.r + 5.0);
}

// A million samples become at most kMaxPlotPoints dots per panel (and a quarter more for
// outliers, none of them lost entirely); NaN and infinite samples are never drawn.
TEST(SvgPlotsTest, ThinsLargeInputAndSkipsNonFinite) {
  SyntheticOptions o;
  o.samples = 1000000;
  o.outlier_fraction = 0.001;
  const SyntheticSamples data = MakeSyntheticSamples(o);
  std::vector<Eigen::Vector3d> samples = data.field_ut;
  samples[5] = Eigen::Vector3d(std::numeric_limits<double>::quiet_NaN(), 0, 0);
  samples[6] = Eigen::Vector3d(0, std::numeric_limits<double>::infinity(), 0);
  const std::vector<std::size_t> indices = DecimatedIndices(samples, data.outlier, kMaxPlotPoints);
  std::size_t outliers = 0;
  for (const std::size_t i : indices) {
    EXPECT_TRUE(samples[i].allFinite()) << i;
    outliers += data.outlier[i];
  }
  EXPECT_EQ(indices.size() - outliers, kMaxPlotPoints);
  ASSERT_GT(data.outliers, kMaxPlotPoints / 4);
  EXPECT_EQ(outliers, kMaxPlotPoints / 4);
  // Evenly spread: no gap between drawn inliers much wider than the average stride.
  std::size_t widest = 0, previous = 0;
  for (const std::size_t i : indices) {
    if (data.outlier[i]) continue;
    widest = std::max(widest, i - previous);
    previous = i;
  }
  EXPECT_LT(widest, 2 * samples.size() / kMaxPlotPoints);
  // Few samples are all drawn.
  const std::vector<Eigen::Vector3d> few(samples.begin() + 10, samples.begin() + 3010);
  EXPECT_EQ(DecimatedIndices(few, {}, kMaxPlotPoints).size(), 3000u);

  ProjectionFigure figure;
  figure.title = "a million samples";
  figure.circle_centre_ut = data.truth.offset_ut;
  figure.circle_radius_ut = 48.0;
  const std::string svg = ProjectionsSvg(figure, samples, data.outlier);
  EXPECT_LT(svg.size(), 300000u);
  for (const std::string& panel : Panels(svg)) {
    EXPECT_EQ(PathPoints(panel, "samples").size() + PathPoints(panel, "outliers").size(),
              indices.size());
    EXPECT_EQ(PathPoints(panel, "outliers").size(), outliers);
  }
  EXPECT_EQ(svg.find("nan"), std::string::npos);
  EXPECT_EQ(svg.find("inf"), std::string::npos);
}

// Nothing to draw still gives a valid document that says so.
TEST(SvgPlotsTest, EmptyAndNonFiniteInputGiveValidDocuments) {
  REQUIRE_XMLLINT();
  ProjectionFigure figure;
  figure.title = "empty";
  figure.circle_radius_ut = std::numeric_limits<double>::quiet_NaN();
  const std::string empty = ProjectionsSvg(figure, {}, {});
  EXPECT_TRUE(WellFormedXml(empty, "empty"));
  EXPECT_NE(empty.find("no finite samples"), std::string::npos);
  EXPECT_EQ(empty.find("class=\"reference\""), std::string::npos);  // No NaN circle.
  const std::vector<Eigen::Vector3d> nan(3, Eigen::Vector3d::Constant(std::nan("")));
  EXPECT_TRUE(WellFormedXml(ProjectionsSvg(figure, nan, {1, 0}), "nan"));  // Wrong-sized flags too.
  const ResidualHistogram histogram = MakeResidualHistogram(nan, {}, Calibration(), nullptr);
  EXPECT_EQ(histogram.samples, 0u);
  EXPECT_TRUE(WellFormedXml(ResidualHistogramSvg(histogram, "none"), "histogram_empty"));
  EXPECT_TRUE(WellFormedXml(CoverageMapSvg(Coverage100(), "none"), "coverage_empty"));
}

ImuCalibration Calibrate(const std::vector<Eigen::Vector3d>& samples) {
  SampleCounts counts;
  counts.read = samples.size();
  return CalibrateImu("0", samples, counts, CalibrateOptions());
}

SyntheticOptions HemisphereWithSpikes() {
  SyntheticOptions o;
  o.samples = 3000;
  o.distortion = DistortionFromAxes(Eigen::Vector3d(1.1, 1.0, 0.92), Eigen::Vector3d(20, -30, 45));
  o.coverage = Coverage::kHemisphere;
  o.outlier_fraction = 0.03;
  o.seed = 4;
  return o;
}

// The histogram accounts for every sample the fit used, once per series, and none of its
// outliers.
TEST(SvgPlotsTest, HistogramCountsSumToTheUsedSamples) {
  const SyntheticSamples data = MakeSyntheticSamples(HemisphereWithSpikes());
  const ImuCalibration imu = Calibrate(data.field_ut);
  ASSERT_TRUE(imu.fit_ok) << imu.status.message();
  ASSERT_GT(imu.fit.outliers, 0u);
  const Calibration minmax = imu.minmax.AsCalibration();
  const ResidualHistogram h =
      MakeResidualHistogram(data.field_ut, imu.fit.outlier, minmax, &imu.fit.calibration);
  EXPECT_EQ(h.samples, imu.fit.used);
  EXPECT_EQ(std::accumulate(h.minmax_counts.begin(), h.minmax_counts.end(), std::size_t{0}),
            imu.fit.used);
  EXPECT_EQ(std::accumulate(h.fit_counts.begin(), h.fit_counts.end(), std::size_t{0}),
            imu.fit.used);
  EXPECT_LE(h.minmax_counts.size(), 61u);
  // The grid spans every residual: none was clamped into an end bin.
  const double last_edge = h.first_edge_ut + h.minmax_counts.size() * h.bin_width_ut;
  for (std::size_t i = 0; i < data.field_ut.size(); ++i) {
    if (imu.fit.outlier[i]) continue;
    for (const Calibration* c : {&minmax, &imu.fit.calibration}) {
      const double r = c->Apply(data.field_ut[i]).norm() - c->radius_ut;
      EXPECT_GE(r, h.first_edge_ut);
      EXPECT_LE(r, last_edge);
    }
  }
  // Without a fit: one series over all samples.
  const ResidualHistogram alone = MakeResidualHistogram(data.field_ut, {}, minmax, nullptr);
  EXPECT_TRUE(alone.fit_counts.empty());
  EXPECT_EQ(std::accumulate(alone.minmax_counts.begin(), alone.minmax_counts.end(), 0),
            static_cast<int>(data.field_ut.size()));
}

// The cells drawn as empty are exactly those without a sample, and the missing orientations are
// printed.
TEST(SvgPlotsTest, CoverageMarksExactlyTheEmptyCells) {
  const SyntheticSamples data = MakeSyntheticSamples(HemisphereWithSpikes());
  const ImuCalibration imu = Calibrate(data.field_ut);
  ASSERT_TRUE(imu.fit_ok) << imu.status.message();
  ASSERT_FALSE(imu.coverage.missing.empty());
  const std::string svg = CoverageMapSvg(imu.coverage, "coverage");
  std::set<int> drawn_empty, zero;
  int cells = 0;
  static const std::regex kCell(
      "<g class=\"cell( empty)?\"><title>cell ([0-9]+): ([0-9]+) samples");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), kCell); it != std::sregex_iterator();
       ++it) {
    ++cells;
    const int cell = std::stoi((*it)[2]);
    EXPECT_EQ(std::stoi((*it)[3]), imu.coverage.counts[cell]) << cell;
    if ((*it)[1].matched) drawn_empty.insert(cell);
  }
  for (int cell = 0; cell < kCoverageCells; ++cell) {
    if (imu.coverage.counts[cell] == 0) zero.insert(cell);
  }
  EXPECT_EQ(cells, kCoverageCells);
  EXPECT_EQ(drawn_empty, zero);
  EXPECT_GT(zero.size(), 30u);  // A hemisphere leaves about half empty.
  // The first words of each description (the rest may wrap onto another line).
  for (const std::string& missing : imu.coverage.missing) {
    EXPECT_NE(svg.find(XmlEscape(missing.substr(0, 30))), std::string::npos) << missing;
  }
}

// Every plot of a calibrated IMU and of one that failed is well-formed, with markup in the
// label escaped; a failed fit has no fit plot.
TEST(SvgPlotsTest, ImuPlotsAreWellFormed) {
  REQUIRE_XMLLINT();
  const SyntheticSamples good = MakeSyntheticSamples(HemisphereWithSpikes());
  const ImuCalibration calibrated = Calibrate(good.field_ut);
  ASSERT_TRUE(calibrated.fit_ok);
  const std::string label = "IMU <a&b> \"x\"";
  const ImuPlots plots = MakeImuPlots(calibrated, good.field_ut, label);
  int k = 0;
  for (const std::string* svg :
       {&plots.raw, &plots.minmax, &plots.fit, &plots.residuals, &plots.coverage}) {
    ASSERT_FALSE(svg->empty()) << k;
    EXPECT_TRUE(WellFormedXml(*svg, "plot" + std::to_string(k++)));
    EXPECT_NE(svg->find("IMU &lt;a&amp;b&gt; &quot;x&quot;"), std::string::npos);
    EXPECT_EQ(svg->find(label), std::string::npos);
    EXPECT_NE(svg->find("xmlns=\"http://www.w3.org/2000/svg\""), std::string::npos);
  }
  EXPECT_NE(plots.fit.find("class=\"outliers\""), std::string::npos);

  SyntheticOptions o;
  o.samples = 500;
  o.coverage = Coverage::kPlane;
  const SyntheticSamples plane = MakeSyntheticSamples(o);
  const ImuCalibration failed = Calibrate(plane.field_ut);
  ASSERT_FALSE(failed.status.ok());
  ASSERT_TRUE(failed.minmax_ok);
  const ImuPlots partial = MakeImuPlots(failed, plane.field_ut, "IMU 1");
  EXPECT_TRUE(partial.fit.empty());
  for (const std::string* svg :
       {&partial.raw, &partial.minmax, &partial.residuals, &partial.coverage}) {
    ASSERT_FALSE(svg->empty());
    EXPECT_TRUE(WellFormedXml(*svg, "partial" + std::to_string(k++)));
  }
}

// The one XML writer: markup in text and attributes escaped, invalid UTF-8 never written raw
// (each bad byte a visible U+FFFD), valid UTF-8 kept, end tags where there is content.
TEST(SvgPlotsTest, XmlWriterEscapesTextAndAttributes) {
  const std::string markup = "<&>\"'";
  const std::string escaped = "&lt;&amp;&gt;&quot;&#39;";
  EXPECT_EQ(XmlElement("t").Attr("a", markup).Text(markup).Str(),
            "<t a=\"" + escaped + "\">" + escaped + "</t>");
  EXPECT_EQ(XmlElement("rect").Attr("x", "1.0").Str(), "<rect x=\"1.0\"/>");
  EXPECT_EQ(XmlElement("th").Text("").Str(), "<th></th>");
  EXPECT_EQ(XmlElement("p").Text("µT").Add(XmlElement("b").Text("1 < 2")).Str(),
            "<p>µT<b>1 &lt; 2</b></p>");
  const std::string bad = "a\xFF\xC3(\xED\xA0\x80\xF4\x90\x80\x80\xEF\xBF\xBEz";
  for (const std::string& out :
       {XmlElement("t").Attr("name", bad).Str(), XmlElement("t").Text(bad).Str()}) {
    EXPECT_TRUE(IsUtf8(out)) << out;
    EXPECT_EQ(out.find("\xFF"), std::string::npos);
    EXPECT_NE(out.find("a\xEF\xBF\xBD\xEF\xBF\xBD("), std::string::npos) << out;
    EXPECT_NE(out.find("z"), std::string::npos) << out;
  }
  // 1 + 1 + 3 + 4 bad bytes and one non-character: ten replacement characters.
  const std::string text = XmlEscape(bad);
  std::size_t replacements = 0;
  for (std::size_t at = text.find("\xEF\xBF\xBD"); at != std::string::npos;
       at = text.find("\xEF\xBF\xBD", at + 1)) {
    ++replacements;
  }
  EXPECT_EQ(replacements, 10u) << text;
}

}  // namespace
}  // namespace ironfit
