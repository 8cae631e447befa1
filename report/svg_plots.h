// Self-contained SVG plots of one IMU's calibration: the samples projected on the XY, XZ and YZ
// planes (raw, min/max-corrected, fit-corrected) against their reference circle, a histogram
// of residuals, and a map of orientation coverage.
//
// Written by hand: Debian packages no C++ library that writes SVG plots, and what is needed
// here (points, circles, rectangles, text) is a few hundred lines. Every document is
// standalone XML (xmlns, text escaped by report/xml_writer.h) that opens in a browser or
// inlines into HTML. The projections are svg_plots.cc; the histogram and the coverage map
// svg_figures.cc.
#ifndef IRONFIT_REPORT_SVG_PLOTS_H_
#define IRONFIT_REPORT_SVG_PLOTS_H_

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "report/xml_writer.h"  // XmlEscape, for the plots' callers.
#include "solver/calibration.h"
#include "solver/coverage.h"
#include "solver/imu_calibration.h"

namespace ironfit {

// Points drawn per panel at most; more samples are thinned evenly, so that an SVG of a million
// samples stays small (about 150 KB for three panels).
inline constexpr std::size_t kMaxPlotPoints = 3000;

// Data (µT) to SVG user units with one scale on both axes, y pointing up: equal aspect.
struct PlotMapping {
  double scale = 1.0;  // SVG units per µT.
  double x_min_ut = 0.0;
  double y_min_ut = 0.0;
  double left = 0.0;    // SVG x of x_min_ut.
  double bottom = 0.0;  // SVG y of y_min_ut.

  double X(double x_ut) const { return left + (x_ut - x_min_ut) * scale; }
  double Y(double y_ut) const { return bottom - (y_ut - y_min_ut) * scale; }
};

// The mapping of the square centre_ut ± half_span_ut onto the square box at (left, top) with
// side size.
PlotMapping SquareMapping(const Eigen::Vector2d& centre_ut, double half_span_ut, double left,
                          double top, double size);

// Indices of the finite samples to draw, evenly spread, in order: min(n, max_points) of the n
// not flagged in outlier (1 = outlier; empty or of another size: none), plus up to
// max_points / 4 of the outliers, so that a few are never thinned away.
std::vector<std::size_t> DecimatedIndices(const std::vector<Eigen::Vector3d>& samples_ut,
                                          const std::vector<uint8_t>& outlier,
                                          std::size_t max_points);

// One figure of three panels (XY, XZ, YZ) of calibration.Apply(m) for the samples, each with
// the circle of radius circle_radius_ut about circle_centre_ut (projected) and µT axes.
// Outliers are drawn in red on top of the others. A radius ≤ 0 or not finite draws no circle.
struct ProjectionFigure {
  std::string title;
  std::string subtitle;     // What the circle is, e.g. its radius and centre.
  Calibration calibration;  // Identity with zero offset for the raw samples.
  Eigen::Vector3d circle_centre_ut = Eigen::Vector3d::Zero();
  double circle_radius_ut = 0.0;
};
std::string ProjectionsSvg(const ProjectionFigure& figure,
                           const std::vector<Eigen::Vector3d>& samples_ut,
                           const std::vector<uint8_t>& outlier,
                           std::size_t max_points = kMaxPlotPoints);

// Residuals |calibrated| − radius of the finite samples not flagged as outliers, binned on one
// grid for min/max and the fit (fit_counts empty without a fit).
struct ResidualHistogram {
  double first_edge_ut = 0.0;
  double bin_width_ut = 1.0;
  std::vector<int> minmax_counts;
  std::vector<int> fit_counts;
  std::size_t samples = 0;              // Counted in each series.
  std::string minmax_name = "min/max";  // In the legend.
  std::string fit_name = "fit";
};
ResidualHistogram MakeResidualHistogram(const std::vector<Eigen::Vector3d>& samples_ut,
                                        const std::vector<uint8_t>& outlier,
                                        const Calibration& minmax, const Calibration* fit,
                                        int max_bins = 60);
std::string ResidualHistogramSvg(const ResidualHistogram& histogram, const std::string& title);

// The 100 coverage cells on a cylindrical equal-area map (azimuth across, z = sin(latitude) up,
// so every cell is a rectangle of the same area), shaded by sample count, empty cells marked,
// and coverage.missing as text below.
std::string CoverageMapSvg(const Coverage100& coverage, const std::string& title);

// Every plot of one IMU; a string is empty where there is nothing to draw (no fit, min/max
// failed). samples_ut is the vector given to CalibrateImu (the fit's outlier flags index it;
// flags of another length are ignored). label names the IMU in the titles, e.g. "IMU 0".
struct ImuPlots {
  std::string raw;
  std::string minmax;
  std::string fit;
  std::string residuals;
  std::string coverage;
};
ImuPlots MakeImuPlots(const ImuCalibration& imu, const std::vector<Eigen::Vector3d>& samples_ut,
                      const std::string& label);

}  // namespace ironfit

#endif  // IRONFIT_REPORT_SVG_PLOTS_H_
