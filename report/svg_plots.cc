#include "report/svg_plots.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "report/svg_draw.h"
#include "report/text_table.h"
#include "report/xml_writer.h"

namespace ironfit {
namespace {

using namespace svg;  // NOLINT: the drawing vocabulary of this file.

constexpr char kSampleColour[] = "#3a7bbf";
constexpr char kOutlierColour[] = "#d62728";
constexpr char kCircleColour[] = "#e8730c";

bool Finite(const Eigen::Vector3d& v) { return v.allFinite(); }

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
  return XmlElement("path")
             .Attr("class", css_class)
             .Attr("fill", "none")
             .Attr("stroke", colour)
             .Attr("stroke-width", Coord(width))
             .Attr("stroke-linecap", "round")
             .Attr("d", d)
             .Str() +
         "\n";
}

std::string PanelAxes(const PlotMapping& map, double half_span_ut, const Eigen::Vector2d& centre,
                      const Plane& plane, double left, double top) {
  const double step = NiceCeil(2.0 * half_span_ut / 6.0);
  const int decimals = DecimalsFor(step);
  std::string out =
      Rect(left, top, kPlotSize, kPlotSize, {{"fill", "#fbfcfd"}, {"stroke", kFrame}});
  std::string labels;
  for (const double t : Ticks(centre.x() - half_span_ut, centre.x() + half_span_ut, step)) {
    const double x = map.X(t);
    out += Line(x, top, x, top + kPlotSize, t == 0.0 ? kFrame : kGrid);
    labels += Text(x, top + kPlotSize + 15, Label(t, decimals), {{"text-anchor", "middle"}});
  }
  for (const double t : Ticks(centre.y() - half_span_ut, centre.y() + half_span_ut, step)) {
    const double y = map.Y(t);
    out += Line(left, y, left + kPlotSize, y, t == 0.0 ? kFrame : kGrid);
    labels += Text(left - 5, y + 4, Label(t, decimals), {{"text-anchor", "end"}});
  }
  const std::string h(1, kAxisNames[plane.horizontal]), v(1, kAxisNames[plane.vertical]);
  labels +=
      Text(left + kPlotSize / 2, top + kPlotSize + 33, h + " (µT)", {{"text-anchor", "middle"}});
  const double vx = left - 44, vy = top + kPlotSize / 2;
  labels += Text(vx, vy, v + " (µT)", Turned(-90, vx, vy));
  labels += Text(left + kPlotSize / 2, top - 8, std::string(plane.name) + " plane",
                 {{"text-anchor", "middle"}, {"font-weight", "600"}});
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
    out += XmlElement("circle")
               .Attr("class", "reference")
               .Attr("cx", Coord(cx))
               .Attr("cy", Coord(cy))
               .Attr("r", Coord(radius_ut * map.scale))
               .Attr("fill", "none")
               .Attr("stroke", kCircleColour)
               .Attr("stroke-width", "1.8")
               .Str() +
           "\n";
    out += Line(cx - 5, cy, cx + 5, cy, kCircleColour, 1.5) +
           Line(cx, cy - 5, cx, cy + 5, kCircleColour, 1.5);
  }
  out += DotsPath(Project(points.outliers, plane), map, kOutlierColour, 3.4, "outliers");
  return out + "</g>\n";
}

}  // namespace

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

  std::string out = Open(kFigureWidth, kFigureHeight);
  out += Titles(kFigureWidth, figure.title, figure.subtitle);
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector2d centre = bounds[k].empty()
                                       ? Eigen::Vector2d::Zero()
                                       : Eigen::Vector2d((bounds[k].low + bounds[k].high) / 2);
    out += ProjectionPanel(points, kPlanes[k], k * kPanelWidth + kPanelLeft, centre, half_span,
                           circle ? radius : 0.0, figure.circle_centre_ut);
    if (finite == 0) {
      out += Text(k * kPanelWidth + kPanelLeft + kPlotSize / 2, kPlotTop + kPlotSize / 2,
                  "no finite samples to draw", {{"text-anchor", "middle"}, {"fill", kMuted}});
    }
  }
  out += ProjectionLegend(points.inliers.size(), finite - outliers, outliers,
                          points.outliers.size(), circle ? radius : 0.0, kFigureHeight - 14);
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
  corrected.title = label + ": after the classic min/max method";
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
