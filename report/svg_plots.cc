#include "report/svg_plots.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>

#include "report/text_table.h"

namespace ironfit {
namespace {

constexpr char kFont[] =
    "system-ui, -apple-system, 'Segoe UI', Roboto, 'Helvetica Neue', Arial, sans-serif";
constexpr char kInk[] = "#1f2933";
constexpr char kMuted[] = "#616e7c";
constexpr char kGrid[] = "#e4e7eb";
constexpr char kFrame[] = "#9aa5b1";
constexpr char kSampleColour[] = "#3a7bbf";
constexpr char kOutlierColour[] = "#d62728";
constexpr char kCircleColour[] = "#e8730c";
constexpr char kMinMaxColour[] = "#e8730c";
constexpr char kFitColour[] = "#2766a8";
constexpr char kMinus[] = "\xE2\x88\x92";  // U+2212: a minus sign as wide as the plus.

std::string Format(const char* format, double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), format, value);
  return buffer;
}

// SVG coordinates: one decimal is a tenth of a pixel, finer than any screen shows.
std::string Coord(double value) { return Format("%.1f", value); }

// A number for people: the typographic minus, and no "-0".
std::string Label(double value, int decimals) {
  std::string text = Format(("%." + std::to_string(decimals) + "f").c_str(), value);
  if (text[0] == '-') {
    const bool zero = text.find_first_not_of("-0.") == std::string::npos;
    text = zero ? text.substr(1) : kMinus + text.substr(1);
  }
  return text;
}

bool Finite(const Eigen::Vector3d& v) { return v.allFinite(); }

// 1, 2 or 5 times a power of ten, at least value (> 0).
double NiceCeil(double value) {
  const double power = std::pow(10.0, std::floor(std::log10(value)));
  for (const double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * power >= value * (1.0 - 1e-12)) return m * power;
  }
  return 10.0 * power;
}

// Decimals that show a multiple of step exactly (up to 6).
int DecimalsFor(double step) {
  const int decimals = static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
  return std::min(std::max(decimals, 0), 6);
}

std::string SvgOpen(double width, double height) {
  return "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" + Coord(width) +
         "\" height=\"" + Coord(height) + "\" viewBox=\"0 0 " + Coord(width) + " " + Coord(height) +
         "\" font-family=\"" + kFont + "\" font-size=\"12\" fill=\"" + kInk + "\">\n" +
         "<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n";
}

std::string Text(double x, double y, const std::string& text, const std::string& attributes = "") {
  return "<text x=\"" + Coord(x) + "\" y=\"" + Coord(y) + "\"" +
         (attributes.empty() ? "" : " " + attributes) + ">" + XmlEscape(text) + "</text>\n";
}

std::string Line(double x1, double y1, double x2, double y2, const std::string& stroke,
                 double width = 1.0) {
  return "<line x1=\"" + Coord(x1) + "\" y1=\"" + Coord(y1) + "\" x2=\"" + Coord(x2) + "\" y2=\"" +
         Coord(y2) + "\" stroke=\"" + stroke + "\" stroke-width=\"" + Coord(width) + "\"/>\n";
}

std::string Dot(double x, double y, const std::string& colour, double diameter) {
  return "<circle cx=\"" + Coord(x) + "\" cy=\"" + Coord(y) + "\" r=\"" + Coord(diameter / 2) +
         "\" fill=\"" + colour + "\"/>\n";
}

std::string Rect(double x, double y, double w, double h, const std::string& attributes) {
  return "<rect x=\"" + Coord(x) + "\" y=\"" + Coord(y) + "\" width=\"" + Coord(w) +
         "\" height=\"" + Coord(h) + "\" " + attributes + "/>\n";
}

std::string Titles(double width, const std::string& title, const std::string& subtitle) {
  std::string out = Text(width / 2, 24, title,
                         "text-anchor=\"middle\" font-size=\"16\" "
                         "font-weight=\"600\"");
  if (!subtitle.empty()) {
    out += Text(width / 2, 44, subtitle,
                std::string("text-anchor=\"middle\" fill=\"") + kMuted + "\"");
  }
  return out;
}

// Ticks at multiples of step within [low, high].
std::vector<double> Ticks(double low, double high, double step) {
  std::vector<double> ticks;
  for (double k = std::ceil(low / step - 1e-9); k * step <= high + 1e-9 * step; k += 1.0) {
    ticks.push_back(k * step);
  }
  return ticks;
}

// ---- Projections ------------------------------------------------------------------------

constexpr double kFigureWidth = 1140;
constexpr double kPanelWidth = 380;
constexpr double kPanelLeft = 58;  // Room for the vertical tick labels.
constexpr double kPlotSize = 300;
constexpr double kPlotTop = 84;
constexpr double kFigureHeight = 470;

struct Plane {
  int horizontal;
  int vertical;
  const char* name;
};
constexpr Plane kPlanes[3] = {{0, 1, "XY"}, {0, 2, "XZ"}, {1, 2, "YZ"}};
constexpr char kAxisNames[3] = {'x', 'y', 'z'};

struct PanelBounds {
  Eigen::Vector2d low = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d high = Eigen::Vector2d::Constant(-std::numeric_limits<double>::infinity());
  void Add(const Eigen::Vector2d& p) {
    low = low.cwiseMin(p);
    high = high.cwiseMax(p);
  }
  bool empty() const { return !(low.x() <= high.x()); }
};

// The path of dots (zero-length segments with round caps): about 14 bytes a point, a third of
// a <circle> each.
std::string DotsPath(const std::vector<Eigen::Vector2d>& points, const PlotMapping& map,
                     const char* colour, double width, const char* css_class) {
  if (points.empty()) return "";
  std::string d;
  d.reserve(points.size() * 14);
  for (const Eigen::Vector2d& p : points)
    d += "M" + Coord(map.X(p.x())) + " " + Coord(map.Y(p.y())) + "h0";
  return std::string("<path class=\"") + css_class + "\" fill=\"none\" stroke=\"" + colour +
         "\" stroke-width=\"" + Coord(width) + "\" stroke-linecap=\"round\" d=\"" + d + "\"/>\n";
}

std::string PanelAxes(const PlotMapping& map, double half_span_ut, const Eigen::Vector2d& centre,
                      const Plane& plane, double left, double top) {
  const double step = NiceCeil(2.0 * half_span_ut / 6.0);
  const int decimals = DecimalsFor(step);
  std::string out = Rect(left, top, kPlotSize, kPlotSize,
                         std::string("fill=\"#fbfcfd\" stroke=\"") + kFrame + "\"");
  std::string labels;
  for (const double t : Ticks(centre.x() - half_span_ut, centre.x() + half_span_ut, step)) {
    const double x = map.X(t);
    out += Line(x, top, x, top + kPlotSize, t == 0.0 ? kFrame : kGrid);
    labels += Text(x, top + kPlotSize + 15, Label(t, decimals), "text-anchor=\"middle\"");
  }
  for (const double t : Ticks(centre.y() - half_span_ut, centre.y() + half_span_ut, step)) {
    const double y = map.Y(t);
    out += Line(left, y, left + kPlotSize, y, t == 0.0 ? kFrame : kGrid);
    labels += Text(left - 5, y + 4, Label(t, decimals), "text-anchor=\"end\"");
  }
  const std::string h(1, kAxisNames[plane.horizontal]), v(1, kAxisNames[plane.vertical]);
  labels += Text(left + kPlotSize / 2, top + kPlotSize + 33, h + " (µT)", "text-anchor=\"middle\"");
  const double vx = left - 44, vy = top + kPlotSize / 2;
  labels +=
      Text(vx, vy, v + " (µT)",
           "text-anchor=\"middle\" transform=\"rotate(-90 " + Coord(vx) + " " + Coord(vy) + ")\"");
  labels += Text(left + kPlotSize / 2, top - 8, std::string(plane.name) + " plane",
                 "text-anchor=\"middle\" font-weight=\"600\"");
  return out + labels;
}

std::string ProjectionLegend(std::size_t shown, std::size_t finite, std::size_t outliers,
                             std::size_t outliers_shown, double radius_ut, double y) {
  std::string out;
  double x = 60;
  out += Dot(x, y - 4, kSampleColour, 7.0);
  out += Text(x + 10, y,
              "samples (" + std::to_string(shown) + " of " + std::to_string(finite) + " drawn)");
  x += 250;
  if (outliers > 0) {
    out += Dot(x, y - 4, kOutlierColour, 7.0);
    out += Text(x + 10, y,
                "outliers, left out of the fit (" + std::to_string(outliers_shown) + " of " +
                    std::to_string(outliers) + " drawn)");
    x += 330;
  }
  if (radius_ut > 0.0 && std::isfinite(radius_ut)) {
    out += Line(x - 6, y - 4, x + 14, y - 4, kCircleColour, 2.0);
    out += Text(x + 20, y, "reference circle, radius " + Label(radius_ut, 3) + " µT");
  }
  return out;
}

struct CalibratedPoints {
  std::vector<Eigen::Vector3d> inliers;
  std::vector<Eigen::Vector3d> outliers;
};

// What a panel must show: the points and the circle.
PanelBounds BoundsOf(const CalibratedPoints& points, const Plane& plane, bool circle,
                     const Eigen::Vector3d& centre_ut, double radius_ut) {
  PanelBounds bounds;
  for (const auto* set : {&points.inliers, &points.outliers}) {
    for (const Eigen::Vector3d& p : *set) bounds.Add({p[plane.horizontal], p[plane.vertical]});
  }
  if (circle) {
    const Eigen::Vector2d c(centre_ut[plane.horizontal], centre_ut[plane.vertical]);
    bounds.Add(c - Eigen::Vector2d::Constant(radius_ut));
    bounds.Add(c + Eigen::Vector2d::Constant(radius_ut));
  }
  return bounds;
}

std::vector<Eigen::Vector2d> Project(const std::vector<Eigen::Vector3d>& points,
                                     const Plane& plane) {
  std::vector<Eigen::Vector2d> projected;
  projected.reserve(points.size());
  for (const Eigen::Vector3d& p : points)
    projected.emplace_back(p[plane.horizontal], p[plane.vertical]);
  return projected;
}

// One plane: axes, the samples, the circle (radius 0: none) with a cross at its centre, and the
// outliers on top so that none hides behind the others.
std::string ProjectionPanel(const CalibratedPoints& points, const Plane& plane, double left,
                            const Eigen::Vector2d& centre, double half_span_ut, double radius_ut,
                            const Eigen::Vector3d& circle_centre_ut) {
  const PlotMapping map = SquareMapping(centre, half_span_ut, left, kPlotTop, kPlotSize);
  std::string out =
      "<g class=\"panel\">\n" + PanelAxes(map, half_span_ut, centre, plane, left, kPlotTop);
  out += DotsPath(Project(points.inliers, plane), map, kSampleColour, 2.6, "samples");
  if (radius_ut > 0.0) {
    const double cx = map.X(circle_centre_ut[plane.horizontal]);
    const double cy = map.Y(circle_centre_ut[plane.vertical]);
    out += "<circle class=\"reference\" cx=\"" + Coord(cx) + "\" cy=\"" + Coord(cy) + "\" r=\"" +
           Coord(radius_ut * map.scale) + "\" fill=\"none\" stroke=\"" + kCircleColour +
           "\" stroke-width=\"1.8\"/>\n";
    out += Line(cx - 5, cy, cx + 5, cy, kCircleColour, 1.5) +
           Line(cx, cy - 5, cx, cy + 5, kCircleColour, 1.5);
  }
  out += DotsPath(Project(points.outliers, plane), map, kOutlierColour, 3.4, "outliers");
  return out + "</g>\n";
}

// ---- Coverage colours -------------------------------------------------------------------

// A light-to-dark blue for a share 0..1 of the largest count (on a log scale).
std::string CountColour(double share) {
  const std::array<double, 3> light = {222, 235, 247}, dark = {8, 69, 148};
  char buffer[16];
  int rgb[3];
  for (int i = 0; i < 3; ++i)
    rgb[i] = static_cast<int>(std::lround(light[i] + share * (dark[i] - light[i])));
  std::snprintf(buffer, sizeof(buffer), "#%02x%02x%02x", rgb[0], rgb[1], rgb[2]);
  return buffer;
}

// Words on lines of at most width characters.
std::vector<std::string> Wrap(const std::string& text, std::size_t width) {
  std::vector<std::string> lines;
  std::string line;
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t end = text.find(' ', start);
    if (end == std::string::npos) end = text.size();
    const std::string word = text.substr(start, end - start);
    if (!line.empty() && line.size() + 1 + word.size() > width) {
      lines.push_back(line);
      line.clear();
    }
    line += (line.empty() ? "" : " ") + word;
    start = end + 1;
  }
  if (!line.empty()) lines.push_back(line);
  return lines;
}

}  // namespace

std::string XmlEscape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  const std::size_t n = text.size();
  for (std::size_t i = 0; i < n;) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c < 0x80) {
      switch (c) {
        case '&':
          out += "&amp;";
          break;
        case '<':
          out += "&lt;";
          break;
        case '>':
          out += "&gt;";
          break;
        case '"':
          out += "&quot;";
          break;
        case '\'':
          out += "&#39;";
          break;
        default:
          if (c < 0x20 && c != '\t' && c != '\n' && c != '\r') {
            out += "\xEF\xBF\xBD";
          } else {
            out += static_cast<char>(c);
          }
      }
      ++i;
      continue;
    }
    // A well-formed UTF-8 sequence of 2..4 bytes is copied; anything else is one U+FFFD.
    const int length = c >= 0xF0 && c <= 0xF4 ? 4 : c >= 0xE0 ? 3 : c >= 0xC2 && c < 0xE0 ? 2 : 0;
    bool valid = length > 0 && i + length <= n;
    for (int k = 1; valid && k < length; ++k) {
      valid = (static_cast<unsigned char>(text[i + k]) & 0xC0) == 0x80;
    }
    if (valid && length >= 3) {
      const unsigned char c1 = static_cast<unsigned char>(text[i + 1]);
      // Overlong forms, UTF-16 surrogates, beyond U+10FFFF; U+FFFE/FFFF are not XML characters.
      if ((c == 0xE0 && c1 < 0xA0) || (c == 0xED && c1 >= 0xA0) || (c == 0xF0 && c1 < 0x90) ||
          (c == 0xF4 && c1 >= 0x90) ||
          (c == 0xEF && c1 == 0xBF && static_cast<unsigned char>(text[i + 2]) >= 0xBE)) {
        valid = false;
      }
    }
    if (valid) {
      out.append(text, i, length);
      i += length;
    } else {
      out += "\xEF\xBF\xBD";
      ++i;
    }
  }
  return out;
}

PlotMapping SquareMapping(const Eigen::Vector2d& centre_ut, double half_span_ut, double left,
                          double top, double size) {
  PlotMapping map;
  map.scale = size / (2.0 * half_span_ut);
  map.x_min_ut = centre_ut.x() - half_span_ut;
  map.y_min_ut = centre_ut.y() - half_span_ut;
  map.left = left;
  map.bottom = top + size;
  return map;
}

std::vector<std::size_t> DecimatedIndices(const std::vector<Eigen::Vector3d>& samples_ut,
                                          const std::vector<uint8_t>& outlier,
                                          std::size_t max_points) {
  const bool flags = outlier.size() == samples_ut.size();
  uint64_t counts[2] = {0, 0};  // Inliers, outliers.
  for (std::size_t i = 0; i < samples_ut.size(); ++i) {
    if (Finite(samples_ut[i])) ++counts[flags && outlier[i] ? 1 : 0];
  }
  const uint64_t budget[2] = {std::min<uint64_t>(counts[0], max_points),
                              std::min<uint64_t>(counts[1], max_points / 4)};
  // The j-th sample of a kind is kept when floor(j·budget/count) steps up: exactly budget of
  // them, evenly spread (a fractional stride, so that 3,001 samples do not drop to 1,501).
  std::vector<std::size_t> indices;
  uint64_t seen[2] = {0, 0};
  for (std::size_t i = 0; i < samples_ut.size(); ++i) {
    if (!Finite(samples_ut[i])) continue;
    const int kind = flags && outlier[i] ? 1 : 0;
    const uint64_t j = seen[kind]++;
    if ((j + 1) * budget[kind] / counts[kind] > j * budget[kind] / counts[kind]) {
      indices.push_back(i);
    }
  }
  return indices;
}

std::string ProjectionsSvg(const ProjectionFigure& figure,
                           const std::vector<Eigen::Vector3d>& samples_ut,
                           const std::vector<uint8_t>& outlier, std::size_t max_points) {
  const bool flags = outlier.size() == samples_ut.size();
  std::size_t finite = 0, outliers = 0;
  for (std::size_t i = 0; i < samples_ut.size(); ++i) {
    if (!Finite(samples_ut[i])) continue;
    ++finite;
    outliers += flags && outlier[i];
  }
  // Thinned before calibrating, so that a million samples cost 3,000 matrix products.
  CalibratedPoints points;
  for (const std::size_t i : DecimatedIndices(samples_ut, outlier, max_points)) {
    const Eigen::Vector3d p = figure.calibration.Apply(samples_ut[i]);
    if (Finite(p)) (flags && outlier[i] ? points.outliers : points.inliers).push_back(p);
  }
  const double radius = figure.circle_radius_ut;
  const bool circle = radius > 0.0 && std::isfinite(radius) && Finite(figure.circle_centre_ut);

  // One scale for all three panels, so that their shapes compare; each centred on its data.
  PanelBounds bounds[3];
  double half_span = 0.0;
  for (int k = 0; k < 3; ++k) {
    bounds[k] = BoundsOf(points, kPlanes[k], circle, figure.circle_centre_ut, radius);
    if (!bounds[k].empty()) {
      half_span = std::max(half_span, (bounds[k].high - bounds[k].low).maxCoeff() / 2);
    }
  }
  half_span = half_span > 0.0 && std::isfinite(half_span) ? half_span * 1.06 : 1.0;

  std::string out = SvgOpen(kFigureWidth, kFigureHeight);
  out += Titles(kFigureWidth, figure.title, figure.subtitle);
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector2d centre = bounds[k].empty()
                                       ? Eigen::Vector2d::Zero()
                                       : Eigen::Vector2d((bounds[k].low + bounds[k].high) / 2);
    out += ProjectionPanel(points, kPlanes[k], k * kPanelWidth + kPanelLeft, centre, half_span,
                           circle ? radius : 0.0, figure.circle_centre_ut);
    if (finite == 0) {
      out += Text(k * kPanelWidth + kPanelLeft + kPlotSize / 2, kPlotTop + kPlotSize / 2,
                  "no finite samples to draw",
                  std::string("text-anchor=\"middle\" fill=\"") + kMuted + "\"");
    }
  }
  out += ProjectionLegend(points.inliers.size(), finite - outliers, outliers,
                          points.outliers.size(), circle ? radius : 0.0, kFigureHeight - 14);
  return out + "</svg>\n";
}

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
  std::string out = SvgOpen(kWidth, kHeight);
  out += Titles(kWidth, title,
                "|calibrated| " + std::string(kMinus) + " radius, over " +
                    std::to_string(histogram.samples) + " samples (outliers left out)");
  const int bins = static_cast<int>(histogram.minmax_counts.size());
  out += Rect(kLeft, kTop, kRight - kLeft, kBottom - kTop,
              std::string("fill=\"#fbfcfd\" stroke=\"") + kFrame + "\"");
  if (bins == 0) {
    out += Text((kLeft + kRight) / 2, (kTop + kBottom) / 2, "no samples",
                std::string("text-anchor=\"middle\" fill=\"") + kMuted + "\"");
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
    labels += Text(X(t), kBottom + 15, Label(t, DecimalsFor(x_step)), "text-anchor=\"middle\"");
  }
  for (const double t : Ticks(0, y_high, std::max(1.0, y_step))) {
    out += Line(kLeft, Y(t), kRight, Y(t), kGrid);
    labels += Text(kLeft - 5, Y(t) + 4, Label(t, 0), "text-anchor=\"end\"");
  }
  labels += Text((kLeft + kRight) / 2, kBottom + 34, "residual (µT)", "text-anchor=\"middle\"");
  labels += Text(
      18, (kTop + kBottom) / 2, "samples per bin",
      "text-anchor=\"middle\" transform=\"rotate(-90 18 " + Coord((kTop + kBottom) / 2) + ")\"");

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
    std::string d = "M" + Coord(X(x_low)) + " " + Coord(Y(0));
    for (int b = 0; b < bins; ++b) {
      const double y = Y((*s.counts)[b]);
      d += "V" + Coord(y) + "H" + Coord(X(x_low + (b + 1) * histogram.bin_width_ut));
    }
    d += "V" + Coord(Y(0)) + "Z";
    out += std::string("<path class=\"") + s.css_class + "\" d=\"" + d + "\" fill=\"" + s.colour +
           "\" fill-opacity=\"0.22\" stroke=\"" + s.colour + "\" stroke-width=\"1.6\"/>\n";
    labels += Rect(
        legend_x, legend_y - 10, 14, 12,
        std::string("fill=\"") + s.colour + "\" fill-opacity=\"0.35\" stroke=\"" + s.colour + "\"");
    labels += Text(legend_x + 20, legend_y, s.name);
    legend_x += 190;
  }
  labels +=
      Text(kRight, legend_y,
           "bins of " + Label(histogram.bin_width_ut, DecimalsFor(histogram.bin_width_ut)) + " µT",
           std::string("text-anchor=\"end\" fill=\"") + kMuted + "\"");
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
  std::string out = SvgOpen(kWidth, height);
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
    out += "<g class=\"cell" + std::string(n > 0 ? "" : " empty") + "\">" + "<title>cell " +
           std::to_string(cell) + ": " + std::to_string(n) + " samples (azimuth " +
           Label(azimuth, 0) + "°, z " + Label(centre.z(), 1) + ")</title>" +
           Rect(x, y, kCellWidth, kCellHeight, "fill=\"" + fill + "\" stroke=\"#ffffff\"");
    out += Text(x + kCellWidth / 2, y + kCellHeight / 2 + 4, n > 0 ? std::to_string(n) : "0",
                std::string("text-anchor=\"middle\" font-size=\"10\" fill=\"") +
                    (n == 0         ? "#c62828"
                     : share > 0.55 ? "#ffffff"
                                    : kInk) +
                    "\"");
    out += "</g>\n";
  }
  out += Rect(kLeft, kTop, kRight - kLeft, kBottom - kTop,
              std::string("fill=\"none\" stroke=\"") + kFrame + "\"");
  // Where the sensor axes point on the map: ±X and ±Y on the equator, ±Z at the edges.
  static const char* const kEquator[5] = {"+X", "+Y", "\xE2\x88\x92X", "\xE2\x88\x92Y", "+X"};
  for (int k = 0; k <= 4; ++k) {
    const double x = kLeft + k * (kRight - kLeft) / 4;
    out += Line(x, kBottom, x, kBottom + 4, kFrame);
    out += Text(x, kBottom + 16, Label(90.0 * k, 0) + "°", "text-anchor=\"middle\"");
    out += Text(x, kBottom + 30, kEquator[k],
                std::string("text-anchor=\"middle\" font-weight=\"600\" fill=\"") + kMuted + "\"");
  }
  for (int zone = 0; zone <= kCoverageZones; zone += 2) {
    const double z = -1.0 + zone * 2.0 / kCoverageZones;
    const double y = kBottom - zone * kCellHeight;
    out += Line(kLeft - 4, y, kLeft, y, kFrame);
    out += Text(kLeft - 7, y + 4, Label(z, 1), "text-anchor=\"end\"");
    const std::string pole = zone == 0 ? " \xE2\x88\x92Z" : zone == kCoverageZones ? " +Z" : "";
    out += Text(kRight + 6, y + 4, Label(std::asin(z) * 180.0 / M_PI, 0) + "°" + pole);
  }
  const double vy = (kTop + kBottom) / 2;
  out += Text(kWidth - 10, vy, "latitude",
              "text-anchor=\"middle\" transform=\"rotate(90 " + Coord(kWidth - 10) + " " +
                  Coord(vy) + ")\"");
  out += Text(22, vy, "z = sin(latitude)",
              "text-anchor=\"middle\" transform=\"rotate(-90 22 " + Coord(vy) + ")\"");
  out += Text((kLeft + kRight) / 2, kBottom + 46,
              "azimuth atan2(y, x) of the calibrated field direction", "text-anchor=\"middle\"");
  double y = kBottom + 70;
  for (const std::string& note : notes) {
    out += Text(kLeft - 40, y, note);
    y += 16;
  }
  return out + "</svg>\n";
}

ImuPlots MakeImuPlots(const ImuCalibration& imu, const std::vector<Eigen::Vector3d>& samples_ut,
                      const std::string& label) {
  ImuPlots plots;
  static const std::vector<uint8_t> kNone;
  const std::vector<uint8_t>& outlier =
      imu.fit_ok && imu.fit.outlier.size() == samples_ut.size() ? imu.fit.outlier : kNone;
  const Calibration minmax = imu.minmax.AsCalibration();
  const auto vector_label = [](const Eigen::Vector3d& v) {
    return "(" + Label(v[0], 2) + ", " + Label(v[1], 2) + ", " + Label(v[2], 2) + ")";
  };

  ProjectionFigure raw;
  raw.title = label + ": raw samples";
  raw.calibration.radius_ut = 0.0;
  if (imu.minmax_ok) {
    raw.circle_centre_ut = imu.minmax.offset_ut;
    raw.circle_radius_ut = minmax.radius_ut;
    raw.subtitle =
        "An off-centre ellipse is hard and soft iron. Circle: the min/max radius about "
        "the min/max offset " +
        vector_label(imu.minmax.offset_ut) + " µT";
  } else {
    raw.subtitle = "no reference circle: min/max could not be computed";
  }
  plots.raw = ProjectionsSvg(raw, samples_ut, outlier);
  if (!imu.minmax_ok) return plots;

  ProjectionFigure corrected;
  corrected.title = label + ": after min/max (the seed's method)";
  corrected.calibration = minmax;
  corrected.circle_radius_ut = minmax.radius_ut;
  corrected.subtitle = "Per-axis offset and scale: it cannot undo a tilted ellipse";
  plots.minmax = ProjectionsSvg(corrected, samples_ut, outlier);
  if (imu.fit_ok) {
    ProjectionFigure fitted;
    fitted.title = label + ": after the " + EllipsoidModelName(imu.fit.model) + " fit";
    fitted.calibration = imu.fit.calibration;
    fitted.circle_radius_ut = imu.fit.calibration.radius_ut;
    fitted.subtitle = "A centred circle filled evenly is a good calibration";
    plots.fit = ProjectionsSvg(fitted, samples_ut, outlier);
  }
  ResidualHistogram histogram = MakeResidualHistogram(samples_ut, outlier, minmax,
                                                      imu.fit_ok ? &imu.fit.calibration : nullptr);
  // The text report's rms, as it prints it.
  histogram.minmax_name = "min/max, rms " + FormatFixed(imu.minmax_residuals.rms_ut, 3) + " µT";
  histogram.fit_name = "fit, rms " + FormatFixed(imu.fit_residuals.rms_ut, 3) + " µT";
  plots.residuals = ResidualHistogramSvg(histogram, label + ": residuals");
  plots.coverage = CoverageMapSvg(
      imu.coverage, label + ": coverage of " + (imu.fit_ok ? "fit" : "min/max") + " directions");
  return plots;
}

}  // namespace ironfit
