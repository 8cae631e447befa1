// What the user most likely meant, as warnings of an IMU's calibration: a field far outside
// Earth's names the unit or chip that would put it inside, with the flag to give; a column that
// looks like a sensor id, or alternate rows that sit on two different spheres, name
// --imu_column.
#ifndef IRONFIT_PIPELINE_INPUT_HINTS_H_
#define IRONFIT_PIPELINE_INPUT_HINTS_H_

#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/imu_samples.h"
#include "sensors/sensor_chain.h"
#include "solver/imu_calibration.h"

namespace ironfit {

// Earth's total field at the surface lies within these (the World Magnetic Model's extremes are
// about 22 and 67 µT); a radius outside is a wrong unit, a wrong chip, or a magnet.
inline constexpr double kEarthMinUt = 20.0;
inline constexpr double kEarthMaxUt = 70.0;

// What the hints need to know of the file and the flags.
struct HintContext {
  std::string suspected_imu_column;  // SampleTable's, when --imu_column was not given.
  std::size_t suspected_imu_values = 0;
  bool unit_declared = false;             // The format declared its unit: no unit to guess.
  std::vector<std::string> sensor_flags;  // FitSettings::sensor_flags.
};

// The field's radius in µT as read, in the sensor's own scale: the fit's radius over
// det(S)^(1/3), which is the geometric mean of the ellipsoid's semi-axes with or without
// --field_ut. Without a fit, the larger of min/max's average half-range and the samples'
// median |m|: a small cap (a common reason there is no fit) has half-ranges far below the
// radius, while |m| keeps its size, which is all a unit needs. 0 when neither was made.
double SensorRadiusUt(const ImuCalibration& result, const std::vector<Eigen::Vector3d>& field_ut);

// One way of reading the file's values that puts the field inside Earth's range.
struct UnitCandidate {
  std::string what;  // "gauss", "counts of the ak8963 at its default range".
  std::string flag;  // "--input_scale=100", "--sensor=ak8963".
  double field_ut = 0.0;
};

// Every candidate for a radius of `values_radius` in the file's own numbers, most likely first
// (closest to 48 µT on a log scale: the field where most people live, Europe, North America and
// East Asia, is 45-55 µT).
std::vector<UnitCandidate> UnitCandidates(double values_radius);

// Two sensors interleaved row by row: alternate rows of the IMU's samples fitted with a sphere
// each.
struct TwoSpheres {
  double one_rms_ut = 0.0;  // One sphere through every sample.
  double two_rms_ut = 0.0;  // A sphere for the even rows and one for the odd rows.
  double centre_distance_ut = 0.0;
  Eigen::Vector2d radii_ut = Eigen::Vector2d::Zero();
};
// Set when the two spheres leave at most half the residual rms of one. For one sensor the
// ratio is 1 − O(1/n), whatever its noise (both halves sample the same surface); two sensors
// with offsets d apart leave one sphere a residual of about |d|/(2√3) and two spheres their
// noise.
std::optional<TwoSpheres> InterleavedSpheres(const ImuSamples& imu);

// The hints that explain a failed rms gate, each empty when it does not apply: the unit hint
// (the radius is outside Earth's field) and the interleaved-spheres evidence (two sensors).
struct RmsInputCauses {
  std::string wrong_chain;
  std::string two_sensors;
};
RmsInputCauses InputCausesOfRms(const ImuCalibration& result, const ImuSamples& imu,
                                const SensorChain& chain, const HintContext& context);

// The warnings for `result`, to append to its warnings.
std::vector<std::string> InputHints(const ImuCalibration& result, const ImuSamples& imu,
                                    const SensorChain& chain, const HintContext& context);

}  // namespace ironfit

#endif  // IRONFIT_PIPELINE_INPUT_HINTS_H_
