// Keeping only the samples that add something: a sample is kept when it lies farther than a
// spacing from every sample kept before it, as ArduPilot's CompassCalibrator keeps a sample only
// when it is far enough from the others (AP_CompassCalibrator accept_sample). A device left
// resting repeats one reading; kept, those readings would weigh one direction as if it had been
// visited many times and make the fit's uncertainty look smaller than it is.
//
// ArduPilot compares a new sample with every one kept; here a grid of cubes of the spacing's
// size finds the kept samples near it (the 27 cubes around its own), so the test is exact and
// costs the same at 10 or 10,000 kept. At 2 µT a whole sphere of Earth's field (4π·50² µT²)
// holds at most about 9,000 samples. `ironfit live` keeps its samples so (--spacing_ut=2), and
// `ironfit fit --spacing_ut` does the same to a file, in file order, which gives a recording of
// a live run the calibration live made.
#ifndef IRONFIT_SOLVER_SAMPLE_SPACING_H_
#define IRONFIT_SOLVER_SAMPLE_SPACING_H_

#include <Eigen/Core>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace ironfit {

class SampleSpacing {
 public:
  // spacing_ut > 0; a spacing of 0 keeps every sample.
  explicit SampleSpacing(double spacing_ut) : spacing_ut_(spacing_ut) {}

  // Whether field_ut is farther than the spacing from every sample kept so far; if so it is
  // kept (remembered for the next ones). A value that is not finite is never kept.
  bool Keep(const Eigen::Vector3d& field_ut);

  std::size_t kept() const { return kept_ut_.size(); }
  // The kept samples, in the order they were kept.
  const std::vector<Eigen::Vector3d>& kept_ut() const { return kept_ut_; }

 private:
  int64_t CubeKey(const Eigen::Vector3d& field_ut, int dx, int dy, int dz) const;

  double spacing_ut_;
  std::vector<Eigen::Vector3d> kept_ut_;
  std::unordered_map<int64_t, std::vector<uint32_t>> cubes_;  // Kept samples by cube.
};

}  // namespace ironfit

#endif  // IRONFIT_SOLVER_SAMPLE_SPACING_H_
