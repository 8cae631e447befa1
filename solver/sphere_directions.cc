#include "solver/sphere_directions.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>

#include "solver/vector_clones.h"

namespace ironfit {

namespace {

std::vector<Eigen::Vector3d> MakeFibonacciSphere(int n) {
  std::vector<Eigen::Vector3d> points;
  points.reserve(n);
  const double golden_angle = M_PI * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / n;
    const double r = std::sqrt(1.0 - z * z);
    points.emplace_back(r * std::cos(golden_angle * i), r * std::sin(golden_angle * i), z);
  }
  return points;
}

}  // namespace

const SphereLattice& FibonacciLattice(int n) {
  static std::mutex mutex;
  static std::map<int, std::unique_ptr<const SphereLattice>> lattices;
  const std::lock_guard<std::mutex> lock(mutex);
  std::unique_ptr<const SphereLattice>& lattice = lattices[n];
  if (!lattice) {
    auto made = std::make_unique<SphereLattice>();
    made->points = MakeFibonacciSphere(n);
    for (const Eigen::Vector3d& u : made->points) {
      made->x.push_back(u.x());
      made->y.push_back(u.y());
      made->z.push_back(u.z());
    }
    lattice = std::move(made);
  }
  return *lattice;
}

const std::vector<Eigen::Vector3d>& FibonacciSphere(int n) { return FibonacciLattice(n).points; }

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  // atan2 of cross and dot keeps precision for tiny angles, where acos of the dot loses it.
  return AngleDegOfParts(a.cross(b).norm(), a.dot(b));
}

namespace {

// See AtanOfNonNegative; inline here so that the loop of AnglesDeg vectorises.
inline double AtanNonNegative(double x) {
  // Cephes' atan (S. L. Moshier, Cephes Math Library 2.8, public domain): x reduced to
  // |t| ≤ tan(π/8) by atan x = π/2 + atan(−1/x) and π/4 + atan((x − 1)/(x + 1)), then
  // t + t³·P(t²)/Q(t²). Written branch-free, so that a loop of it vectorises: glibc's atan2 is
  // one call per angle, and the 6,000 angles of a fit's three direction comparisons were a third
  // of a 200-sample calibration's time. tests/sphere_directions_test.cc holds it to std::atan2.
  constexpr double kTan3PiOver8 = 2.41421356237309504880;
  constexpr double kMoreBits = 6.123233995736765886130e-17;  // π/2 − the double nearest it.
  constexpr double P[5] = {-8.750608600031904122785e-1, -1.615753718733365076637e1,
                           -7.500855792314704667340e1, -1.228866684490136173410e2,
                           -6.485021904942025371773e1};
  constexpr double Q[5] = {2.485846490142306297962e1, 1.650270098316988542046e2,
                           4.328810604912902668951e2, 4.853903996359136964868e2,
                           1.945506571482613964425e2};
  const bool beyond = x > kTan3PiOver8;
  const bool middle = !beyond && x > 0.66;
  const double base = beyond ? M_PI_2 : (middle ? M_PI_4 : 0.0);
  const double more = beyond ? kMoreBits : (middle ? 0.5 * kMoreBits : 0.0);
  const double t = beyond ? -1.0 / x : (middle ? (x - 1.0) / (x + 1.0) : x);
  const double z = t * t;
  const double p = (((P[0] * z + P[1]) * z + P[2]) * z + P[3]) * z + P[4];
  const double q = ((((z + Q[0]) * z + Q[1]) * z + Q[2]) * z + Q[3]) * z + Q[4];
  return base + (t + t * z * p / q + more);
}

// The angles, in degrees, of the pairs of vectors whose cross product has norm sine[i] and whose
// dot product is cosine[i] (atan2(sine, cosine)), for n ≤ kAngleChunk pairs.
constexpr int kAngleChunk = 256;
IRONFIT_VECTOR_CLONES void AnglesDeg(const double* sine, const double* cosine, int n,
                                     double* angle_deg) {
#pragma omp simd
  for (int i = 0; i < n; ++i) {
    // Below 90°, atan(s/c); from 90° on, 90° + atan(−c/s), whose argument stays finite.
    const bool acute = cosine[i] > 0.0;
    const double x = acute ? sine[i] / cosine[i] : -cosine[i] / sine[i];
    angle_deg[i] = ((acute ? 0.0 : M_PI_2) + AtanNonNegative(x)) * (180.0 / M_PI);
  }
  // Two zero vectors (s = c = 0) are 0° apart, as atan2 has it.
  for (int i = 0; i < n; ++i) {
    if (!(angle_deg[i] == angle_deg[i])) angle_deg[i] = AngleDegOfParts(sine[i], cosine[i]);
  }
}

// For the directions u = (x[i], y[i], z[i]) and w = RM·u + t: |u × w| and u·w. Over the
// lattice's separate coordinate arrays, so that the loop vectorises (over 3-vectors one at a
// time it was two thirds of a comparison's time).
IRONFIT_VECTOR_CLONES void SinesAndCosines(const double* x, const double* y, const double* z, int n,
                                           const Eigen::Matrix3d& RM, const Eigen::Vector3d& t,
                                           double* sine, double* cosine) {
  const double m00 = RM(0, 0), m01 = RM(0, 1), m02 = RM(0, 2), t0 = t[0];
  const double m10 = RM(1, 0), m11 = RM(1, 1), m12 = RM(1, 2), t1 = t[1];
  const double m20 = RM(2, 0), m21 = RM(2, 1), m22 = RM(2, 2), t2 = t[2];
#pragma omp simd
  for (int i = 0; i < n; ++i) {
    const double u0 = x[i], u1 = y[i], u2 = z[i];
    const double w0 = m00 * u0 + m01 * u1 + m02 * u2 + t0;
    const double w1 = m10 * u0 + m11 * u1 + m12 * u2 + t1;
    const double w2 = m20 * u0 + m21 * u1 + m22 * u2 + t2;
    const double c0 = u1 * w2 - u2 * w1, c1 = u2 * w0 - u0 * w2, c2 = u0 * w1 - u1 * w0;
    sine[i] = std::sqrt(c0 * c0 + c1 * c1 + c2 * c2);
    cosine[i] = u0 * w0 + u1 * w1 + u2 * w2;
  }
}

}  // namespace

double AtanOfNonNegative(double x) { return AtanNonNegative(x); }

double AngleDegOfParts(double sine, double cosine) {
  return std::atan2(sine, cosine) * 180.0 / M_PI;
}

DirectionDifference CompareDirections(const Calibration& reference, const Calibration& other,
                                      int directions) {
  // other.Apply(reference.Unapply(R·u)) = R·M·u + t with M = S_o·S_r⁻¹ and t = S_o·(b_r − b_o):
  // one product a direction instead of three.
  const Eigen::Matrix3d M = other.soft_iron * reference.soft_iron.inverse();
  const Eigen::Vector3d t = other.soft_iron * (reference.offset_ut - other.offset_ut);
  const Eigen::Matrix3d RM = reference.radius_ut * M;
  const SphereLattice& lattice = FibonacciLattice(directions);
  DirectionDifference difference;
  double sum_squares = 0.0;
  std::array<double, kAngleChunk> sine, cosine, angle_deg;
  for (int start = 0; start < directions; start += kAngleChunk) {
    const int n = std::min(kAngleChunk, directions - start);
    SinesAndCosines(lattice.x.data() + start, lattice.y.data() + start, lattice.z.data() + start, n,
                    RM, t, sine.data(), cosine.data());
    AnglesDeg(sine.data(), cosine.data(), n, angle_deg.data());
    for (int i = 0; i < n; ++i) {
      difference.max_deg = std::max(difference.max_deg, angle_deg[i]);
      sum_squares += angle_deg[i] * angle_deg[i];
    }
  }
  difference.rms_deg = std::sqrt(sum_squares / directions);
  return difference;
}

}  // namespace ironfit
