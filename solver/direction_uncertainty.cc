// DirectionUncertainty as polynomials in u: every entry of A(u) is a constant, a linear and a
// quadratic form of u (d is linear in u), whose coefficients are made once per fit; each
// direction then costs about 80 multiplications, in a loop over the lattice's coordinate
// arrays that vectorises. Forming J and J·C·Jᵀ per direction, even with fixed-size blocks, was
// a tenth of a 200-sample calibration's time.
#include "solver/direction_uncertainty.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "solver/vector_clones.h"

namespace ironfit {
namespace {

// The entries A_00, A_11, A_22, A_01, A_02, A_12, each as
// constant + linear·u + quadratic·(u0², u1², u2², u0·u1, u0·u2, u1·u2).
constexpr int kPairs = 6;
constexpr int kPairRow[kPairs] = {0, 1, 2, 0, 0, 1};
constexpr int kPairColumn[kPairs] = {0, 1, 2, 1, 2, 2};

struct EntryPolynomials {
  double constant[kPairs];
  double linear[kPairs][3];
  double quadratic[kPairs][6];
};

// With R_a the 3 × k matrix whose column j is row a of E_j, (J_s)_aj = R_a[:, j]ᵀ·d, so
//   (J_s·C_ss·J_sᵀ)_ab = dᵀ·R_a·C_ss·R_bᵀ·d,  (G·J_sᵀ)_ab = (R_b·G_aᵀ)ᵀ·d  with G = −S·C_bs,
// and d = T·u with T = radius·S⁻¹ turns both into forms of u.
EntryPolynomials MakeEntryPolynomials(EllipsoidModel model, const Eigen::Matrix3d& S, double radius,
                                      const Eigen::MatrixXd& covariance) {
  const int k = SoftIronParameterCount(model);
  const Eigen::Matrix3d C_bb = covariance.topLeftCorner<3, 3>();
  const Eigen::MatrixXd C_bs = covariance.block(0, 3, 3, k);
  const Eigen::MatrixXd C_ss = covariance.block(3, 3, k, k);
  const Eigen::Matrix3d T = radius * S.inverse();
  const Eigen::Matrix3d A_bb = S * C_bb * S.transpose();
  const Eigen::MatrixXd G = -S * C_bs;
  Eigen::MatrixXd R[3];
  for (int a = 0; a < 3; ++a) {
    R[a] = Eigen::MatrixXd(3, k);
    for (int j = 0; j < k; ++j) R[a].col(j) = SoftIronBasis(model, j).row(a).transpose();
  }
  EntryPolynomials entries;
  for (int p = 0; p < kPairs; ++p) {
    const int a = kPairRow[p], b = kPairColumn[p];
    entries.constant[p] = A_bb(a, b);
    const Eigen::Vector3d linear =
        T.transpose() * (R[b] * G.row(a).transpose() + R[a] * G.row(b).transpose());
    const Eigen::Matrix3d Q = T.transpose() * (R[a] * C_ss * R[b].transpose()) * T;
    const Eigen::Matrix3d Q_sym = 0.5 * (Q + Q.transpose());  // Only it enters uᵀ·Q·u.
    for (int i = 0; i < 3; ++i) entries.linear[p][i] = linear[i];
    const double quadratic[6] = {Q_sym(0, 0),     Q_sym(1, 1),     Q_sym(2, 2),
                                 2 * Q_sym(0, 1), 2 * Q_sym(0, 2), 2 * Q_sym(1, 2)};
    std::copy(quadratic, quadratic + 6, entries.quadratic[p]);
  }
  return entries;
}

// The largest and the sum of squares of the angles (degrees) over n directions.
IRONFIT_VECTOR_CLONES void AngleMoments(const EntryPolynomials& e, const double* x, const double* y,
                                        const double* z, int n, double radius, double* max_deg,
                                        double* sum_squares) {
  const double to_deg = 180.0 / M_PI / radius;
  double largest = 0.0, sum = 0.0;
#pragma omp simd reduction(max : largest) reduction(+ : sum)
  for (int i = 0; i < n; ++i) {
    const double u0 = x[i], u1 = y[i], u2 = z[i];
    const double uu[6] = {u0 * u0, u1 * u1, u2 * u2, u0 * u1, u0 * u2, u1 * u2};
    const auto entry = [&](int p) {
      return e.constant[p] + e.linear[p][0] * u0 + e.linear[p][1] * u1 + e.linear[p][2] * u2 +
             e.quadratic[p][0] * uu[0] + e.quadratic[p][1] * uu[1] + e.quadratic[p][2] * uu[2] +
             e.quadratic[p][3] * uu[3] + e.quadratic[p][4] * uu[4] + e.quadratic[p][5] * uu[5];
    };
    const double a00 = entry(0), a11 = entry(1), a22 = entry(2);
    const double a01 = entry(3), a02 = entry(4), a12 = entry(5);
    const double variance =
        a00 + a11 + a22 -
        (uu[0] * a00 + uu[1] * a11 + uu[2] * a22 + 2.0 * (uu[3] * a01 + uu[4] * a02 + uu[5] * a12));
    const double angle = std::sqrt(std::max(0.0, variance)) * to_deg;
    largest = std::max(largest, angle);
    sum += angle * angle;
  }
  *max_deg = largest;
  *sum_squares = sum;
}

}  // namespace

DirectionDifference DirectionUncertainty(EllipsoidModel model, const Eigen::VectorXd& theta,
                                         double radius, const Eigen::MatrixXd& covariance,
                                         int directions) {
  const Eigen::Matrix3d S = SoftIronFromParameters(model, theta.data() + 3);
  const EntryPolynomials entries = MakeEntryPolynomials(model, S, radius, covariance);
  const SphereLattice& lattice = FibonacciLattice(directions);
  DirectionDifference result;
  double sum_squares = 0.0;
  AngleMoments(entries, lattice.x.data(), lattice.y.data(), lattice.z.data(), directions, radius,
               &result.max_deg, &sum_squares);
  result.rms_deg = std::sqrt(sum_squares / directions);
  return result;
}

}  // namespace ironfit
