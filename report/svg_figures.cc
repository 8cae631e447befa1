// The residual histogram and the coverage map of svg_plots.h.
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "report/svg_draw.h"
#include "report/svg_plots.h"
#include "report/xml_writer.h"

namespace ironfit {
namespace {

using namespace svg;  // NOLINT: the drawing vocabulary of this file.

constexpr char kMinMaxColour[] = "#e8730c";
constexpr char kFitColour[] = "#2766a8";

// A light-to-dark blue for a share 0..1 of the largest count (on a log scale).
std::string CountColour(double share) {
  const std::array<double, 3> light = {222, 235, 247}, dark = {8, 69, 148};
  std::array<long, 3> rgb;
  for (int i = 0; i < 3; ++i) rgb[i] = std::lround(light[i] + share * (dark[i] - light[i]));
  return fmt::format("#{:02x}{:02x}{:02x}", rgb[0], rgb[1], rgb[2]);
}

// A series of counts per bin as a filled step outline, X and Y mapping µT and counts to SVG.
template <typename XMap, typename YMap>
std::string StepOutline(const std::vector<int>& counts, double first_edge_ut, double bin_width_ut,
                        XMap X, YMap Y, const char* colour, const char* css_class) {
  std::string d = "M" + Coord(X(first_edge_ut)) + " " + Coord(Y(0));
  for (std::size_t b = 0; b < counts.size(); ++b) {
    d += "V" + Coord(Y(counts[b])) + "H" + Coord(X(first_edge_ut + (b + 1) * bin_width_ut));
  }
  d += "V" + Coord(Y(0)) + "Z";
  return XmlElement("path")
             .Attr("class", css_class)
             .Attr("d", d)
             .Attr("fill", colour)
             .Attr("fill-opacity", "0.22")
             .Attr("stroke", colour)
             .Attr("stroke-width", "1.6")
             .Str() +
         "\n";
}

}  // namespace

ResidualHistogram MakeResidualHistogram(const std::vector<Eigen::Vector3d>& samples_ut,
                                        const std::vector<uint8_t>& outlier,
                                        const Calibration& minmax, const Calibration* fit,
                                        int max_bins) {
  const bool flags = outlier.size() == samples_ut.size();
  std::vector<double> residuals[2];
  for (std::size_t i = 0; i < samples_ut.size(); ++i) {
    if (flags && outlier[i]) continue;
    const double r_minmax = minmax.Apply(samples_ut[i]).norm() - minmax.radius_ut;
    const double r_fit = fit ? fit->Apply(samples_ut[i]).norm() - fit->radius_ut : 0.0;
    if (!std::isfinite(r_minmax) || !std::isfinite(r_fit)) continue;
    residuals[0].push_back(r_minmax);
    if (fit) residuals[1].push_back(r_fit);
  }
  ResidualHistogram histogram;
  histogram.samples = residuals[0].size();
  if (residuals[0].empty()) return histogram;
  double low = std::numeric_limits<double>::infinity(), high = -low;
  for (const auto& series : residuals) {
    for (const double r : series) {
      low = std::min(low, r);
      high = std::max(high, r);
    }
  }
  // Residuals beyond 1e300 µT would make the grid's width infinite.
  if (!std::isfinite(high - low)) return histogram;
  max_bins = std::max(max_bins, 1);
  histogram.bin_width_ut =
      NiceCeil(std::max(high - low, 1e-9 * std::max(1.0, std::abs(low))) / max_bins);
  histogram.first_edge_ut = std::floor(low / histogram.bin_width_ut) * histogram.bin_width_ut;
  const int bins = static_cast<int>((high - histogram.first_edge_ut) / histogram.bin_width_ut) + 1;
  std::vector<int>* counts[2] = {&histogram.minmax_counts, &histogram.fit_counts};
  for (int s = 0; s < 2; ++s) {
    if (residuals[s].empty()) continue;
    counts[s]->assign(bins, 0);
    for (const double r : residuals[s]) {
      const int bin = static_cast<int>((r - histogram.first_edge_ut) / histogram.bin_width_ut);
      ++(*counts[s])[std::min(std::max(bin, 0), bins - 1)];
    }
  }
  return histogram;
}

std::string ResidualHistogramSvg(const ResidualHistogram& histogram, const std::string& title) {
  constexpr double kWidth = 560, kHeight = 392;
  constexpr double kLeft = 64, kRight = 540, kTop = 62, kBottom = 318;
  std::string out = Open(kWidth, kHeight);
  out += Titles(kWidth, title,
                "|calibrated| " + std::string(kMinus) + " radius, over " +
                    std::to_string(histogram.samples) + " samples (outliers left out)");
  const int bins = static_cast<int>(histogram.minmax_counts.size());
  out +=
      Rect(kLeft, kTop, kRight - kLeft, kBottom - kTop, {{"fill", "#fbfcfd"}, {"stroke", kFrame}});
  if (bins == 0) {
    out += Text((kLeft + kRight) / 2, (kTop + kBottom) / 2, "no samples",
                {{"text-anchor", "middle"}, {"fill", kMuted}});
    return out + "</svg>\n";
  }
  int peak = 1;
  for (const std::vector<int>* series : {&histogram.minmax_counts, &histogram.fit_counts}) {
    for (const int c : *series) peak = std::max(peak, c);
  }
  const double x_low = histogram.first_edge_ut;
  const double x_high = x_low + bins * histogram.bin_width_ut;
  const double y_step = NiceCeil(peak / 5.0);
  const double y_high = std::ceil(peak / y_step) * y_step;
  auto X = [&](double r) { return kLeft + (r - x_low) / (x_high - x_low) * (kRight - kLeft); };
  auto Y = [&](double n) { return kBottom - n / y_high * (kBottom - kTop); };

  std::string labels;
  const double x_step = NiceCeil((x_high - x_low) / 7.0);
  for (const double t : Ticks(x_low, x_high, x_step)) {
    out += Line(X(t), kTop, X(t), kBottom, t == 0.0 ? kFrame : kGrid);
    labels += Text(X(t), kBottom + 15, Label(t, DecimalsFor(x_step)), {{"text-anchor", "middle"}});
  }
  for (const double t : Ticks(0, y_high, std::max(1.0, y_step))) {
    out += Line(kLeft, Y(t), kRight, Y(t), kGrid);
    labels += Text(kLeft - 5, Y(t) + 4, Label(t, 0), {{"text-anchor", "end"}});
  }
  labels += Text((kLeft + kRight) / 2, kBottom + 34, "residual (µT)", {{"text-anchor", "middle"}});
  labels +=
      Text(18, (kTop + kBottom) / 2, "samples per bin", Turned(-90, 18, (kTop + kBottom) / 2));

  // Each series as a filled step outline, so that the two overlay and both stay visible.
  struct Series {
    const std::vector<int>* counts;
    const char* colour;
    const char* name;
    const char* css_class;
  };
  const Series series[2] = {
      {&histogram.minmax_counts, kMinMaxColour, histogram.minmax_name.c_str(), "minmax"},
      {&histogram.fit_counts, kFitColour, histogram.fit_name.c_str(), "fit"}};
  // Below the axis, where no bar can hide it.
  double legend_x = kLeft;
  const double legend_y = kHeight - 12;
  for (const Series& s : series) {
    if (s.counts->empty()) continue;
    out += StepOutline(*s.counts, x_low, histogram.bin_width_ut, X, Y, s.colour, s.css_class);
    labels += Rect(legend_x, legend_y - 10, 14, 12,
                   {{"fill", s.colour}, {"fill-opacity", "0.35"}, {"stroke", s.colour}});
    labels += Text(legend_x + 20, legend_y, s.name);
    legend_x += 190;
  }
  labels +=
      Text(kRight, legend_y,
           "bins of " + Label(histogram.bin_width_ut, DecimalsFor(histogram.bin_width_ut)) + " µT",
           {{"text-anchor", "end"}, {"fill", kMuted}});
  return out + labels + "</svg>\n";
}

std::string CoverageMapSvg(const Coverage100& coverage, const std::string& title) {
  constexpr double kWidth = 560;
  constexpr double kLeft = 70, kTop = 62, kCellWidth = 42, kCellHeight = 24;
  constexpr double kRight = kLeft + kCoverageSectors * kCellWidth;
  constexpr double kBottom = kTop + kCoverageZones * kCellHeight;
  std::vector<std::string> notes;
  for (const std::string& missing : coverage.missing) {
    const std::vector<std::string> lines = Wrap(missing, 86);
    for (std::size_t i = 0; i < lines.size(); ++i) notes.push_back((i ? "   " : "• ") + lines[i]);
  }
  if (notes.empty()) notes.push_back("No sensor axis lacks samples.");
  const double height = kBottom + 76 + 16 * notes.size();

  int hit = 0, peak = 0;
  for (const int c : coverage.counts) {
    hit += c > 0;
    peak = std::max(peak, c);
  }
  std::string out = Open(kWidth, height);
  out += Titles(kWidth, title,
                std::to_string(hit) + " of " + std::to_string(kCoverageCells) +
                    " equal-area cells hold a sample; hover a cell for its count");
  for (int cell = 0; cell < kCoverageCells; ++cell) {
    const int zone = cell / kCoverageSectors, sector = cell % kCoverageSectors;
    const double x = kLeft + sector * kCellWidth;
    const double y = kBottom - (zone + 1) * kCellHeight;
    const int n = coverage.counts[cell];
    const double share = n > 0 && peak > 1 ? std::log(n) / std::log(peak) : 1.0;
    const std::string fill = n > 0 ? CountColour(0.15 + 0.85 * share) : "#fde2e1";
    const Eigen::Vector3d centre = CoverageCellCentre(cell);
    const double azimuth = (sector + 0.5) * 360.0 / kCoverageSectors;
    const char* ink = n == 0 ? "#c62828" : share > 0.55 ? "#ffffff" : kInk;
    out +=
        XmlElement("g")
            .Attr("class", n > 0 ? "cell" : "cell empty")
            .Add(XmlElement("title").Text(fmt::format("cell {}: {} samples (azimuth {}°, z {})",
                                                      cell, n, Label(azimuth, 0),
                                                      Label(centre.z(), 1))))
            .AddMarkup(Rect(x, y, kCellWidth, kCellHeight, {{"fill", fill}, {"stroke", "#ffffff"}}))
            .AddMarkup(Text(x + kCellWidth / 2, y + kCellHeight / 2 + 4, std::to_string(n),
                            {{"text-anchor", "middle"}, {"font-size", "10"}, {"fill", ink}}))
            .Str() +
        "\n";
  }
  out += Rect(kLeft, kTop, kRight - kLeft, kBottom - kTop, {{"fill", "none"}, {"stroke", kFrame}});
  // Where the sensor axes point on the map: ±X and ±Y on the equator, ±Z at the edges.
  static const char* const kEquator[5] = {"+X", "+Y", "\xE2\x88\x92X", "\xE2\x88\x92Y", "+X"};
  for (int k = 0; k <= 4; ++k) {
    const double x = kLeft + k * (kRight - kLeft) / 4;
    out += Line(x, kBottom, x, kBottom + 4, kFrame);
    out += Text(x, kBottom + 16, Label(90.0 * k, 0) + "°", {{"text-anchor", "middle"}});
    out += Text(x, kBottom + 30, kEquator[k],
                {{"text-anchor", "middle"}, {"font-weight", "600"}, {"fill", kMuted}});
  }
  for (int zone = 0; zone <= kCoverageZones; zone += 2) {
    const double z = -1.0 + zone * 2.0 / kCoverageZones;
    const double y = kBottom - zone * kCellHeight;
    out += Line(kLeft - 4, y, kLeft, y, kFrame);
    out += Text(kLeft - 7, y + 4, Label(z, 1), {{"text-anchor", "end"}});
    const std::string pole = zone == 0 ? " \xE2\x88\x92Z" : zone == kCoverageZones ? " +Z" : "";
    out += Text(kRight + 6, y + 4, Label(std::asin(z) * 180.0 / M_PI, 0) + "°" + pole);
  }
  const double vy = (kTop + kBottom) / 2;
  out += Text(kWidth - 10, vy, "latitude", Turned(90, kWidth - 10, vy));
  out += Text(22, vy, "z = sin(latitude)", Turned(-90, 22, vy));
  out += Text((kLeft + kRight) / 2, kBottom + 46,
              "azimuth atan2(y, x) of the calibrated field direction", {{"text-anchor", "middle"}});
  double y = kBottom + 70;
  for (const std::string& note : notes) {
    out += Text(kLeft - 40, y, note);
    y += 16;
  }
  return out + "</svg>\n";
}

}  // namespace ironfit
