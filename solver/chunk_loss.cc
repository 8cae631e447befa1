#include "solver/chunk_loss.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "solver/vector_clones.h"

namespace ironfit {
namespace {

// Cephes' log (S. L. Moshier, Cephes Math Library 2.8, public domain): x = f·2^e with f in
// [√½, √2), log x = e·ln 2 + log f, log f = z − z²/2 + z³·P(z)/Q(z) with z = f − 1, ln 2 split
// in two so that e·ln 2 adds exactly. Written without frexp or branches, so that a loop of it
// vectorises: the exponent is read from the bits and made a double by the 2⁵² trick (AVX2 has
// no 64-bit integer to double conversion). Only for x ≥ 1, where there are no subnormals.
inline double LogAtLeastOne(double x) {
  constexpr double P[6] = {1.01875663804580931796e-4, 4.97494994976747001425e-1,
                           4.70579119878881725854e0,  1.44989225341610930846e1,
                           1.79368678507819816313e1,  7.70838733755885391666e0};
  constexpr double Q[5] = {1.12873587189167450590e1, 4.52279145837532221105e1,
                           8.29875266912776603211e1, 7.11544750618563894466e1,
                           2.31251620126765340583e1};
  constexpr double kLn2High = 0.693359375;
  constexpr double kLn2Low = -2.121944400546905827679e-4;
  constexpr double kTwoTo52 = 4503599627370496.0;
  uint64_t bits;
  std::memcpy(&bits, &x, sizeof(bits));
  // f in [1, 2), and the unbiased exponent as a double.
  const uint64_t f_bits = (bits & 0x000fffffffffffffull) | 0x3ff0000000000000ull;
  const uint64_t e_bits = (bits >> 52) | 0x4330000000000000ull;
  double f, e;
  std::memcpy(&f, &f_bits, sizeof(f));
  std::memcpy(&e, &e_bits, sizeof(e));
  e -= kTwoTo52 + 1023.0;
  // Into [√½, √2).
  const bool high = f >= M_SQRT2;  // As Cephes: x < √½ keeps f = 2x, else halves.
  f = high ? 0.5 * f : f;
  e = high ? e + 1.0 : e;
  const double z = f - 1.0;
  const double z2 = z * z;
  const double p = ((((P[0] * z + P[1]) * z + P[2]) * z + P[3]) * z + P[4]) * z + P[5];
  const double q = ((((z + Q[0]) * z + Q[1]) * z + Q[2]) * z + Q[3]) * z + Q[4];
  double y = z * (z2 * p / q);
  y += e * kLn2Low;
  y -= 0.5 * z2;
  const double log = (z + y) + e * kLn2High;
  // +∞ stays +∞ and NaN stays NaN (both fail the comparison).
  return x < std::numeric_limits<double>::infinity() ? log : x;
}

IRONFIT_VECTOR_CLONES double CauchyChunk(const double* r, int n, double b, double c,
                                         double* weight) {
  double sum = 0.0;
#pragma omp simd reduction(+ : sum)
  for (int i = 0; i < n; ++i) {
    const double one_plus = 1.0 + r[i] * r[i] * c;
    sum += b * LogAtLeastOne(one_plus);
    weight[i] = std::max(std::numeric_limits<double>::min(), 1.0 / one_plus);
  }
  return sum;
}

IRONFIT_VECTOR_CLONES double HuberChunk(const double* r, int n, double a, double b,
                                        double* weight) {
  double sum = 0.0;
#pragma omp simd reduction(+ : sum)
  for (int i = 0; i < n; ++i) {
    const double s = r[i] * r[i];
    const double root = std::sqrt(s);
    const bool beyond = s > b;
    sum += beyond ? 2.0 * a * root - b : s;
    weight[i] = beyond ? std::max(std::numeric_limits<double>::min(), a / root) : 1.0;
  }
  return sum;
}

}  // namespace

double LogOfAtLeastOne(double x) { return LogAtLeastOne(x); }

void CauchyChunkLoss::Evaluate(double s, double rho[3]) const {
  const double sum = 1.0 + s * c_;
  const double inverse = 1.0 / sum;
  rho[0] = b_ * LogAtLeastOne(sum);
  rho[1] = std::max(std::numeric_limits<double>::min(), inverse);
  rho[2] = -c_ * (inverse * inverse);
}

double CauchyChunkLoss::EvaluateChunk(const double* r, int n, double* weight) const {
  return CauchyChunk(r, n, b_, c_, weight);
}

void HuberChunkLoss::Evaluate(double s, double rho[3]) const {
  if (s > b_) {
    const double root = std::sqrt(s);
    rho[0] = 2.0 * a_ * root - b_;
    rho[1] = std::max(std::numeric_limits<double>::min(), a_ / root);
    rho[2] = -rho[1] / (2.0 * s);
  } else {
    rho[0] = s;
    rho[1] = 1.0;
    rho[2] = 0.0;
  }
}

double HuberChunkLoss::EvaluateChunk(const double* r, int n, double* weight) const {
  return HuberChunk(r, n, a_, b_, weight);
}

double PerResidualLoss::EvaluateChunk(const double* r, int n, double* weight) const {
  double sum = 0.0;
  double rho[3];
  for (int i = 0; i < n; ++i) {
    loss_->Evaluate(r[i] * r[i], rho);
    sum += rho[0];
    weight[i] = rho[1];
  }
  return sum;
}

}  // namespace ironfit
