// The accuracy table of the README: 50 seeds of the standard synthetic case (5,000 samples,
// 0.3 µT noise, 48 µT, axis ratios 1.1/1.0/0.92 rotated by (20, −30, 45)°) with full coverage,
// 3 % spikes, a hemisphere and a ±35° band. Not a test: tests/ellipsoid_fit_test.cc asserts
// the bounds; this prints the distribution.
//
//   build/tests/accuracy_report
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "solver/calibration_error.h"
#include "solver/ellipsoid_fit.h"
#include "solver/synthetic.h"

int main() {
  using namespace ironfit;
  const char* const kNames[] = {"full coverage", "3 % spikes", "hemisphere", "band ±35°"};
  std::printf("%-14s %22s %22s %16s %10s\n", "case", "fit max-dir median/worst",
              "min/max median/best", "rms offset err/σ", "count err");
  for (int mode = 0; mode < 4; ++mode) {
    std::vector<double> fit_error, minmax_error;
    double z2 = 0.0, count_error = 0.0;
    int nz = 0;
    for (uint64_t seed = 1; seed <= 50; ++seed) {
      SyntheticOptions o;
      o.distortion =
          DistortionFromAxes(Eigen::Vector3d(1.1, 1.0, 0.92), Eigen::Vector3d(20, -30, 45));
      o.seed = seed;
      if (mode == 1) o.outlier_fraction = 0.03;
      if (mode == 2) o.coverage = Coverage::kHemisphere;
      if (mode == 3) o.coverage = Coverage::kBand;
      const SyntheticSamples data = MakeSyntheticSamples(o);
      MinMaxCalibration minmax;
      EllipsoidFit fit;
      if (!ComputeMinMax(data.field_ut, &minmax).ok() ||
          !FitEllipsoid(data.field_ut, minmax, EllipsoidFitOptions(), &fit).ok()) {
        std::printf("seed %d: no fit\n", static_cast<int>(seed));
        continue;
      }
      fit_error.push_back(CompareToTruth(data.truth, fit.calibration).direction.max_deg);
      minmax_error.push_back(CompareToTruth(data.truth, minmax.AsCalibration()).direction.max_deg);
      for (int i = 0; i < 3; ++i) {
        const double z =
            (fit.calibration.offset_ut[i] - data.truth.offset_ut[i]) / fit.offset_stddev_ut[i];
        z2 += z * z;
        ++nz;
      }
      if (data.outliers > 0) {
        count_error = std::max(count_error, std::abs(static_cast<double>(fit.outliers) -
                                                     static_cast<double>(data.outliers)) /
                                                data.outliers);
      }
    }
    if (fit_error.empty()) continue;
    std::sort(fit_error.begin(), fit_error.end());
    std::sort(minmax_error.begin(), minmax_error.end());
    std::printf("%-14s %12.4f° / %.4f° %12.2f° / %.2f° %16.3f %9.0f %%\n", kNames[mode],
                fit_error[fit_error.size() / 2], fit_error.back(),
                minmax_error[minmax_error.size() / 2], minmax_error.front(), std::sqrt(z2 / nz),
                100 * count_error);
  }
  return 0;
}
