// The robust losses of the fit (robust_loss.h), evaluated over a chunk of residuals at once.
//
// The block cost (ellipsoid_cost.h) applies the loss per sample: with Ceres' own losses that is
// one virtual call and one std::log per sample per evaluation, which was most of the robust
// stage's time beside the Jacobian itself. These are Ceres' Cauchy and Huber losses
// (ceres/loss_function.h: the same formulas, ρ' clamped at the smallest normal double as
// there), also over a whole chunk in a loop that vectorises, with a logarithm written for it.
#ifndef IRONFIT_SOLVER_CHUNK_LOSS_H_
#define IRONFIT_SOLVER_CHUNK_LOSS_H_

#include <ceres/loss_function.h>

namespace ironfit {

class ChunkLoss : public ceres::LossFunction {
 public:
  // Σᵢ ρ(rᵢ²) over r[0..n), returned, and ρ'(rᵢ²) into weight[i]. A NaN residual gives a NaN
  // sum, as it does one residual at a time.
  virtual double EvaluateChunk(const double* r, int n, double* weight) const = 0;
};

// ρ(s) = a²·log(1 + s/a²).
class CauchyChunkLoss final : public ChunkLoss {
 public:
  explicit CauchyChunkLoss(double a) : b_(a * a), c_(1.0 / (a * a)) {}
  void Evaluate(double s, double rho[3]) const override;
  double EvaluateChunk(const double* r, int n, double* weight) const override;

 private:
  const double b_, c_;
};

// ρ(s) = s up to a², 2a·√s − a² beyond.
class HuberChunkLoss final : public ChunkLoss {
 public:
  explicit HuberChunkLoss(double a) : a_(a), b_(a * a) {}
  void Evaluate(double s, double rho[3]) const override;
  double EvaluateChunk(const double* r, int n, double* weight) const override;

 private:
  const double a_, b_;
};

// Any other Ceres loss (not owned), one residual at a time.
class PerResidualLoss final : public ChunkLoss {
 public:
  explicit PerResidualLoss(const ceres::LossFunction* loss) : loss_(loss) {}
  void Evaluate(double s, double rho[3]) const override { loss_->Evaluate(s, rho); }
  double EvaluateChunk(const double* r, int n, double* weight) const override;

 private:
  const ceres::LossFunction* loss_;
};

// log x for x ≥ 1, +∞ and NaN as std::log has them; branch-free, so that a loop of it
// vectorises, and within an ulp or two of std::log (tests/chunk_loss_test.cc).
double LogOfAtLeastOne(double x);

}  // namespace ironfit

#endif  // IRONFIT_SOLVER_CHUNK_LOSS_H_
