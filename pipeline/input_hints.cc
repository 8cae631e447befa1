#include "pipeline/input_hints.h"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "sensors/sensor_registry.h"
#include "solver/select_nth.h"

namespace ironfit {
namespace {

constexpr double kTypicalFieldUt = 48.0;  // See UnitCandidates.

// The counts sensors of the registry, each with its µT per LSB at its power-on default range.
std::vector<std::pair<std::string, double>> KnownChipScales() {
  std::vector<std::pair<std::string, double>> chips;
  for (const SensorSpec& spec : SensorTable()) {
    if (spec.model == SensorModel::kGeneric || spec.default_range >= spec.ranges.size()) continue;
    chips.emplace_back(spec.name, spec.ranges[spec.default_range].ut_per_lsb);
  }
  return chips;
}

bool InEarthRange(double field_ut) { return field_ut >= kEarthMinUt && field_ut <= kEarthMaxUt; }

// A sphere through `points` by linear least squares (|q|² = 2c·q + k, R² = k + |c|², q the
// points about their mean, which keeps the 4×4 normal equations well conditioned): no
// iteration, and what the test needs, which compares residuals of one and of two spheres
// alike. Returns the sum of squared geometric residuals |p − c| − R.
double SphereRss(const std::vector<Eigen::Vector3d>& points, Eigen::Vector3d* centre,
                 double* radius) {
  // Sums of scalars in loops that vectorise (compiled with -fopenmp-simd): with a 4 × 4 outer
  // product per point this was a twentieth of a 2,000-sample calibration.
  static_assert(sizeof(Eigen::Vector3d) == 3 * sizeof(double), "points are read as x, y, z, …");
  const double* xyz = reinterpret_cast<const double*>(points.data());
  const int n = static_cast<int>(points.size());
  double sx = 0.0, sy = 0.0, sz = 0.0;
#pragma omp simd reduction(+ : sx, sy, sz)
  for (int i = 0; i < n; ++i) {
    sx += xyz[3 * i];
    sy += xyz[3 * i + 1];
    sz += xyz[3 * i + 2];
  }
  const Eigen::Vector3d mean = Eigen::Vector3d(sx, sy, sz) / static_cast<double>(n);
  // Σ row·rowᵀ and Σ row·|q|² for row = (2q, 1).
  double xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0, x1 = 0, y1 = 0, z1 = 0;
  double xr = 0, yr = 0, zr = 0, r1 = 0;
#pragma omp simd reduction(+ : xx, xy, xz, yy, yz, zz, x1, y1, z1, xr, yr, zr, r1)
  for (int i = 0; i < n; ++i) {
    const double qx = xyz[3 * i] - mean.x(), qy = xyz[3 * i + 1] - mean.y(),
                 qz = xyz[3 * i + 2] - mean.z();
    const double ax = 2.0 * qx, ay = 2.0 * qy, az = 2.0 * qz;
    const double q2 = qx * qx + qy * qy + qz * qz;
    xx += ax * ax;
    xy += ax * ay;
    xz += ax * az;
    yy += ay * ay;
    yz += ay * az;
    zz += az * az;
    x1 += ax;
    y1 += ay;
    z1 += az;
    xr += ax * q2;
    yr += ay * q2;
    zr += az * q2;
    r1 += q2;
  }
  Eigen::Matrix4d normal;
  normal << xx, xy, xz, x1, xy, yy, yz, y1, xz, yz, zz, z1, x1, y1, z1, static_cast<double>(n);
  const Eigen::Vector4d right(xr, yr, zr, r1);
  const Eigen::Vector4d x = normal.ldlt().solve(right);
  *centre = mean + x.head<3>();
  *radius = std::sqrt(std::max(0.0, x[3] + x.head<3>().squaredNorm()));
  const double cx = centre->x(), cy = centre->y(), cz = centre->z(), r = *radius;
  double rss = 0.0;
#pragma omp simd reduction(+ : rss)
  for (int i = 0; i < n; ++i) {
    const double dx = xyz[3 * i] - cx, dy = xyz[3 * i + 1] - cy, dz = xyz[3 * i + 2] - cz;
    const double residual = std::sqrt(dx * dx + dy * dy + dz * dz) - r;
    rss += residual * residual;
  }
  return rss;
}

std::string UnitHint(const ImuCalibration& result, const ImuSamples& imu, const SensorChain& chain,
                     const HintContext& context) {
  const double radius_ut = SensorRadiusUt(result, imu.field_ut);
  if (!(radius_ut > 0.0) || InEarthRange(radius_ut)) return "";
  const std::string start =
      fmt::format("the field's radius is {:.4g} µT as read, outside Earth's {:g}–{:g} µT",
                  radius_ut, kEarthMinUt, kEarthMaxUt);
  if (context.unit_declared) {
    return start + ", in the unit the file declares: a magnet or steel close to the sensor?";
  }
  // The radius in the file's own numbers: what every candidate scales.
  const double values_radius =
      radius_ut / chain.adjustment().mean() / chain.sensitivity_ut_per_lsb();
  const std::vector<UnitCandidate> candidates = UnitCandidates(values_radius);
  if (candidates.empty()) {
    return start + fmt::format(
                       " ({:.4g} in the file's numbers), and no unit or known chip puts it "
                       "inside: give --input_scale as the µT per value, or --sensor",
                       values_radius);
  }
  std::string options;
  for (const UnitCandidate& c : candidates) {
    options += fmt::format("{}{} ({}: {:.1f} µT)", options.empty() ? "" : "; or ", c.what, c.flag,
                           c.field_ut);
  }
  const std::string without =
      context.sensor_flags.empty() ? "" : " instead of the sensor flags given";
  return start + ": the values are likely " + options + without;
}

std::string ColumnHint(const HintContext& context, const std::optional<TwoSpheres>& two) {
  std::string evidence;
  if (two) {
    evidence = fmt::format(
        "alternate rows sit on two spheres (centres {:.3g} µT apart, radii {:.4g} and {:.4g} "
        "µT; residual rms {:.3g} µT fitted apart, {:.3g} µT together)",
        two->centre_distance_ut, two->radii_ut[0], two->radii_ut[1], two->two_rms_ut,
        two->one_rms_ut);
  }
  if (!context.suspected_imu_column.empty()) {
    const std::string& column = context.suspected_imu_column;
    return fmt::format(
        "column {} has {} distinct values{}: is it a sensor id? give --imu_column={} to fit "
        "each sensor on its own",
        column, context.suspected_imu_values, evidence.empty() ? "" : ", and " + evidence, column);
  }
  if (evidence.empty()) return "";
  return evidence +
         ": two sensors interleaved? if a column names the sensor, give --imu_column=COLUMN to "
         "fit each on its own";
}

}  // namespace

double SensorRadiusUt(const ImuCalibration& result, const std::vector<Eigen::Vector3d>& field_ut) {
  if (result.fit_ok) {
    const double det = result.fit.calibration.soft_iron.determinant();
    if (det > 0.0) return result.fit.calibration.radius_ut / std::cbrt(det);
  }
  if (!result.minmax_ok) return 0.0;
  std::vector<double> norms_ut;
  norms_ut.reserve(field_ut.size());
  for (const Eigen::Vector3d& m : field_ut) norms_ut.push_back(m.norm());
  return std::max(result.minmax.scale_ut.mean(), Median(std::move(norms_ut)));
}

std::vector<UnitCandidate> UnitCandidates(double values_radius) {
  struct Scale {
    std::string what;
    std::string flag;
    double ut_per_value;
  };
  std::vector<Scale> scales = {{"in µT", "--input_scale=1", 1.0},
                               {"in gauss", "--input_scale=100", 100.0},
                               {"in mG or 0.1 µT", "--input_scale=0.1", 0.1},
                               {"in nT", "--input_scale=0.001", 0.001},
                               {"in tesla", "--input_scale=1e6", 1e6}};
  for (const auto& [name, ut_per_lsb] : KnownChipScales()) {
    scales.push_back(
        {"counts of the " + name + " at its default range", "--sensor=" + name, ut_per_lsb});
  }
  std::vector<UnitCandidate> candidates;
  for (const Scale& scale : scales) {
    const double field_ut = values_radius * scale.ut_per_value;
    if (InEarthRange(field_ut)) candidates.push_back({scale.what, scale.flag, field_ut});
  }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const UnitCandidate& a, const UnitCandidate& b) {
                     return std::abs(std::log(a.field_ut / kTypicalFieldUt)) <
                            std::abs(std::log(b.field_ut / kTypicalFieldUt));
                   });
  return candidates;
}

std::optional<TwoSpheres> InterleavedSpheres(const ImuSamples& imu) {
  // In the sensor's space, not calibrated: the one fit of two sensors can be anything, while
  // one sensor's soft iron of a few % leaves both halves the same ellipsoid.
  // Pairs of consecutive samples, evenly spread over at most kMaxSamples: two spheres show in a
  // few thousand samples as well as in a million, at a fraction of the cost.
  constexpr std::size_t kMaxSamples = 20000;
  const std::size_t pair_step = std::max<std::size_t>(1, imu.field_ut.size() / kMaxSamples);
  std::vector<Eigen::Vector3d> halves[2], all;
  const std::size_t kept = imu.field_ut.size() / pair_step + 2;
  all.reserve(kept);
  for (std::vector<Eigen::Vector3d>& half : halves) half.reserve(kept / 2 + 1);
  for (std::size_t i = 0; i < imu.field_ut.size(); ++i) {
    if ((i / 2) % pair_step != 0) continue;
    halves[imu.RowOf(i) % 2].push_back(imu.field_ut[i]);
    all.push_back(imu.field_ut[i]);
  }
  // A sphere has 4 parameters: each half needs several times as many samples.
  constexpr std::size_t kMinHalf = 20;
  if (halves[0].size() < kMinHalf || halves[1].size() < kMinHalf) return std::nullopt;
  TwoSpheres two;
  Eigen::Vector3d centre, centres[2];
  double radius = 0.0;
  const double one_rss = SphereRss(all, &centre, &radius);
  const double two_rss = SphereRss(halves[0], &centres[0], &two.radii_ut[0]) +
                         SphereRss(halves[1], &centres[1], &two.radii_ut[1]);
  const double n = static_cast<double>(all.size());
  two.one_rms_ut = std::sqrt(one_rss / n);
  two.two_rms_ut = std::sqrt(two_rss / n);
  two.centre_distance_ut = (centres[0] - centres[1]).norm();
  // Below 1e-9 of the radius the residuals are rounding, whose ratio means nothing.
  if (!(two.one_rms_ut > 1e-9 * radius) || !(two.two_rms_ut <= 0.5 * two.one_rms_ut)) {
    return std::nullopt;
  }
  return two;
}

RmsInputCauses InputCausesOfRms(const ImuCalibration& result, const ImuSamples& imu,
                                const SensorChain& chain, const HintContext& context) {
  const std::optional<TwoSpheres> two = InterleavedSpheres(imu);
  return {UnitHint(result, imu, chain, context), two ? ColumnHint(context, two) : ""};
}

std::vector<std::string> InputHints(const ImuCalibration& result, const ImuSamples& imu,
                                    const SensorChain& chain, const HintContext& context) {
  std::vector<std::string> hints;
  for (const std::string& hint :
       {UnitHint(result, imu, chain, context), ColumnHint(context, InterleavedSpheres(imu))}) {
    if (!hint.empty()) hints.push_back(hint);
  }
  return hints;
}

}  // namespace ironfit
