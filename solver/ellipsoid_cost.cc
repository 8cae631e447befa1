#include "solver/ellipsoid_cost.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <type_traits>

#include "solver/chunk_loss.h"
#include "solver/vector_clones.h"

namespace ironfit {
namespace {

// Everything per sample is templated on the model and the residual space: this loop runs over
// every sample several times per fit, and a switch per term, or Eigen's dynamic-size rank
// update, cost more than the arithmetic itself.
template <EllipsoidModel kModel>
struct ModelTraits;
template <>
struct ModelTraits<EllipsoidModel::kSphere> {
  static constexpr int kSoftIron = 1;
};
template <>
struct ModelTraits<EllipsoidModel::kDiagonal> {
  static constexpr int kSoftIron = 3;
};
template <>
struct ModelTraits<EllipsoidModel::kFull> {
  static constexpr int kSoftIron = 6;
};

// Samples are processed in chunks laid out as separate x, y, z arrays, so that the compiler
// vectorises the per-sample arithmetic across samples (Eigen cannot, for one 3-vector at a
// time): a million-sample Jacobian pass is the inner loop of the whole program. The
// `omp simd` pragmas (compiled with -fopenmp-simd: no OpenMP runtime) allow the sums to be
// vectorised, which reorders their additions.
constexpr int kChunk = 128;

template <EllipsoidModel kModel>
struct Chunk {
  static constexpr int P = 3 + ModelTraits<kModel>::kSoftIron;
  alignas(64) double residual[kChunk];
  alignas(64) double jacobian[P][kChunk];
};

// rows[j][i] = xᵀ·E_j·y (or += with kAdd) for the model's basis matrices E_j, without forming
// them. For the full model the parameters are the upper triangle in row order: (0,0) (0,1) (0,2)
// (1,1) (1,2) (2,2). Written straight to the chunk rather than to a small local array: inside an
// `omp simd` loop GCC turns every local whose address is taken into an array with one copy per
// lane, in memory: the calibrated-space Jacobian loop, with one such array, took 3 times as long,
// and the measurement-space one, with three, was not vectorised at all (4 times as long).
template <EllipsoidModel kModel, bool kAdd = false>
inline void BasisForms(double x0, double x1, double x2, double y0, double y1, double y2,
                       double (*rows)[kChunk], int i) {
  const auto put = [rows, i](int j, double value) {
    if constexpr (kAdd) {
      rows[j][i] += value;
    } else {
      rows[j][i] = value;
    }
  };
  if constexpr (kModel == EllipsoidModel::kSphere) {
    put(0, x0 * y0 + x1 * y1 + x2 * y2);
  } else if constexpr (kModel == EllipsoidModel::kDiagonal) {
    put(0, x0 * y0);
    put(1, x1 * y1);
    put(2, x2 * y2);
  } else {
    put(0, x0 * y0);
    put(1, x0 * y1 + x1 * y0);
    put(2, x0 * y2 + x2 * y0);
    put(3, x1 * y1);
    put(4, x1 * y2 + x2 * y1);
    put(5, x2 * y2);
  }
}

// What the measurement-space Jacobian takes over from the residual pass, per sample.
struct MeasurementIntermediates {
  alignas(64) double u[3][kChunk];  // u = S·d / |S·d|
  alignas(64) double g[3][kChunk];  // g = S·u
  alignas(64) double inverse_norm[kChunk];
  alignas(64) double inverse_w[kChunk];
  alignas(64) double rw[kChunk];
};

// The measurement-space Jacobian of samples[0..n), from the differences d = m − b and what the
// residual pass kept. A second pass: in one, each sample chained two square roots and two
// divisions ahead of this arithmetic, too long for the processor to overlap enough samples (a
// third slower). Always inlined, as ResidualChunk.
template <EllipsoidModel kModel>
__attribute__((always_inline)) inline void MeasurementJacobian(int n, const double* __restrict__ dx,
                                                               const double* __restrict__ dy,
                                                               const double* __restrict__ dz,
                                                               const Eigen::Matrix3d& S,
                                                               const MeasurementIntermediates& mid,
                                                               Chunk<kModel>* __restrict__ out) {
  const double s00 = S(0, 0), s01 = S(0, 1), s02 = S(0, 2);
  const double s11 = S(1, 1), s12 = S(1, 2), s22 = S(2, 2);
#pragma omp simd
  for (int i = 0; i < n; ++i) {
    const double d0 = dx[i], d1 = dy[i], d2 = dz[i];
    const double u0 = mid.u[0][i], u1 = mid.u[1][i], u2 = mid.u[2][i];
    const double g0 = mid.g[0][i], g1 = mid.g[1][i], g2 = mid.g[2][i];
    const double inverse_norm = mid.inverse_norm[i];
    const double inverse_w = mid.inverse_w[i];
    const double rw = mid.rw[i];
    // rw = r/w with w = |S·u|. With q = g/w, P = (I − u·uᵀ)/n (the derivative of u = v/|v|)
    // and a = P·S·q:  ∂w/∂b = −(S·a)ᵀ,  ∂w/∂s_j = qᵀ·E_j·u + aᵀ·E_j·d,
    // and ∂rw = (∂r − rw·∂w) / w.
    const double q0 = g0 * inverse_w, q1 = g1 * inverse_w, q2 = g2 * inverse_w;
    const double sq0 = s00 * q0 + s01 * q1 + s02 * q2;
    const double sq1 = s01 * q0 + s11 * q1 + s12 * q2;
    const double sq2 = s02 * q0 + s12 * q1 + s22 * q2;
    const double t = u0 * sq0 + u1 * sq1 + u2 * sq2;
    const double a0 = (sq0 - u0 * t) * inverse_norm;
    const double a1 = (sq1 - u1 * t) * inverse_norm;
    const double a2 = (sq2 - u2 * t) * inverse_norm;
    const double sa0 = s00 * a0 + s01 * a1 + s02 * a2;
    const double sa1 = s01 * a0 + s11 * a1 + s12 * a2;
    const double sa2 = s02 * a0 + s12 * a1 + s22 * a2;
    out->jacobian[0][i] = (rw * sa0 - g0) * inverse_w;
    out->jacobian[1][i] = (rw * sa1 - g1) * inverse_w;
    out->jacobian[2][i] = (rw * sa2 - g2) * inverse_w;
    // The forms are bilinear, so ∂rw/∂s_j = (uᵀ·E_j·d − rw·(qᵀ·E_j·u + aᵀ·E_j·d)) / w
    // = eᵀ·E_j·d + fᵀ·E_j·u with e = (u − rw·a)/w and f = −(rw/w)·q.
    const double rw_w = rw * inverse_w;
    BasisForms<kModel>((u0 - rw * a0) * inverse_w, (u1 - rw * a1) * inverse_w,
                       (u2 - rw * a2) * inverse_w, d0, d1, d2, out->jacobian + 3, i);
    BasisForms<kModel, true>(-rw_w * q0, -rw_w * q1, -rw_w * q2, u0, u1, u2, out->jacobian + 3, i);
  }
}

// Residuals (and Jacobians) of samples[0..n). An undefined residual (m = b) comes out NaN.
// Always inlined, so that it is compiled for the instruction set of each caller's clone.
template <EllipsoidModel kModel, ResidualSpace kSpace, bool kJacobian>
__attribute__((always_inline)) inline void ResidualChunk(
    const Eigen::Vector3d* __restrict__ samples, int n, double radius, const double* b,
    const Eigen::Matrix3d& S, Chunk<kModel>* __restrict__ out) {
  constexpr bool kMeasurementJacobian = kJacobian && kSpace == ResidualSpace::kMeasurement;
  const double s00 = S(0, 0), s01 = S(0, 1), s02 = S(0, 2);
  const double s11 = S(1, 1), s12 = S(1, 2), s22 = S(2, 2);
  alignas(64) double dx[kChunk], dy[kChunk], dz[kChunk];
  for (int i = 0; i < n; ++i) {
    dx[i] = samples[i][0] - b[0];
    dy[i] = samples[i][1] - b[1];
    dz[i] = samples[i][2] - b[2];
  }
  MeasurementIntermediates mid;  // Only for the measurement-space Jacobian.
  // Only scalars are declared in these loops (see BasisForms).
#pragma omp simd
  for (int i = 0; i < n; ++i) {
    const double d0 = dx[i], d1 = dy[i], d2 = dz[i];
    const double v0 = s00 * d0 + s01 * d1 + s02 * d2;  // v = S·d
    const double v1 = s01 * d0 + s11 * d1 + s12 * d2;
    const double v2 = s02 * d0 + s12 * d1 + s22 * d2;
    const double norm = std::sqrt(v0 * v0 + v1 * v1 + v2 * v2);
    const double inverse_norm = 1.0 / norm;
    const double u0 = v0 * inverse_norm, u1 = v1 * inverse_norm, u2 = v2 * inverse_norm;
    const double g0 = s00 * u0 + s01 * u1 + s02 * u2;  // g = S·u: ∂r/∂m of the plain residual
    const double g1 = s01 * u0 + s11 * u1 + s12 * u2;
    const double g2 = s02 * u0 + s12 * u1 + s22 * u2;
    const double r = norm - radius;
    if constexpr (kSpace == ResidualSpace::kCalibrated) {
      out->residual[i] = r;
      if constexpr (kJacobian) {
        // ∂r/∂b = −(S·u)ᵀ, ∂r/∂s_j = uᵀ·E_j·d.
        out->jacobian[0][i] = -g0;
        out->jacobian[1][i] = -g1;
        out->jacobian[2][i] = -g2;
        BasisForms<kModel>(u0, u1, u2, d0, d1, d2, out->jacobian + 3, i);
      }
    } else {
      const double inverse_w = 1.0 / std::sqrt(g0 * g0 + g1 * g1 + g2 * g2);
      const double rw = r * inverse_w;
      out->residual[i] = rw;
      if constexpr (kMeasurementJacobian) {
        mid.u[0][i] = u0;
        mid.u[1][i] = u1;
        mid.u[2][i] = u2;
        mid.g[0][i] = g0;
        mid.g[1][i] = g1;
        mid.g[2][i] = g2;
        mid.inverse_norm[i] = inverse_norm;
        mid.inverse_w[i] = inverse_w;
        mid.rw[i] = rw;
      }
    }
  }
  if constexpr (kMeasurementJacobian) MeasurementJacobian<kModel>(n, dx, dy, dz, S, mid, out);
}

template <EllipsoidModel kModel, ResidualSpace kSpace>
bool SingleResidual(const Eigen::Vector3d& m, double radius, const double* b,
                    const Eigen::Matrix3d& S, double* residual, double* jacobian) {
  Chunk<kModel> chunk;
  if (jacobian != nullptr) {
    ResidualChunk<kModel, kSpace, true>(&m, 1, radius, b, S, &chunk);
    for (int k = 0; k < Chunk<kModel>::P; ++k) jacobian[k] = chunk.jacobian[k][0];
  } else {
    ResidualChunk<kModel, kSpace, false>(&m, 1, radius, b, S, &chunk);
  }
  *residual = chunk.residual[0];
  return std::isfinite(*residual);
}

template <EllipsoidModel kModel, ResidualSpace kSpace>
IRONFIT_VECTOR_CLONES void ManyResiduals(const Eigen::Vector3d* samples, std::size_t n,
                                         double radius, const double* b, const Eigen::Matrix3d& S,
                                         double* residuals) {
  Chunk<kModel> chunk;
  for (std::size_t start = 0; start < n; start += kChunk) {
    const int count = static_cast<int>(std::min<std::size_t>(kChunk, n - start));
    ResidualChunk<kModel, kSpace, false>(samples + start, count, radius, b, S, &chunk);
    std::copy(chunk.residual, chunk.residual + count, residuals + start);
  }
}

// sums[k] = Σᵢ x[i]·y[k][i] for k < kCount ≤ 4, in one pass over the chunk: x[i] is loaded once
// for all, and the independent chains of additions overlap (H and g take 30% less time than with
// one sum per pass). Always inlined, for the same reason as ResidualChunk.
template <int kCount>
__attribute__((always_inline)) inline void DotProducts(const double* x, const double* const* y,
                                                       int n, double* sums) {
  static_assert(kCount >= 1 && kCount <= 4, "one to four sums");
  // Unused sums keep a valid pointer and are never computed.
  const double* y0 = y[0];
  const double* y1 = y[kCount > 1 ? 1 : 0];
  const double* y2 = y[kCount > 2 ? 2 : 0];
  const double* y3 = y[kCount > 3 ? 3 : 0];
  double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
#pragma omp simd reduction(+ : s0, s1, s2, s3)
  for (int i = 0; i < n; ++i) {
    s0 += x[i] * y0[i];
    if constexpr (kCount > 1) s1 += x[i] * y1[i];
    if constexpr (kCount > 2) s2 += x[i] * y2[i];
    if constexpr (kCount > 3) s3 += x[i] * y3[i];
  }
  sums[0] = s0;
  sums[1] = s1;
  sums[2] = s2;
  sums[3] = s3;
}

// Σ ρ(rᵢ²), and with H not null also H += Σ ρ'·JᵢᵀJᵢ (upper triangle, row-major P×P) and
// g += Σ ρ'·rᵢ·Jᵢ.
template <EllipsoidModel kModel, ResidualSpace kSpace, bool kJacobian>
IRONFIT_VECTOR_CLONES bool AccumulateChunks(const Eigen::Vector3d* samples, std::size_t count,
                                            const uint8_t* excluded, double radius,
                                            const double* offset, const double* soft_iron,
                                            const ChunkLoss* loss, double* cost, double* H,
                                            double* gradient) {
  constexpr int P = Chunk<kModel>::P;
  const Eigen::Matrix3d S = SoftIronFromParameters(kModel, soft_iron);
  Chunk<kModel> chunk;
  alignas(64) double weight[kChunk];
  double sum = 0.0;
  for (std::size_t start = 0; start < count; start += kChunk) {
    const int n = static_cast<int>(std::min<std::size_t>(kChunk, count - start));
    ResidualChunk<kModel, kSpace, kJacobian>(samples + start, n, radius, offset, S, &chunk);
    if (excluded != nullptr) {
      // Outliers contribute nothing: zero residual and zero Jacobian (not a zero weight, which
      // would keep a NaN of theirs).
      for (int i = 0; i < n; ++i) {
        if (!excluded[start + i]) continue;
        chunk.residual[i] = 0.0;
        if constexpr (kJacobian) {
          for (int a = 0; a < P; ++a) chunk.jacobian[a][i] = 0.0;
        }
      }
    }
    double* r = chunk.residual;
    if (loss != nullptr) {
      sum += loss->EvaluateChunk(r, n, weight);
    } else {
#pragma omp simd reduction(+ : sum)
      for (int i = 0; i < n; ++i) sum += r[i] * r[i];
    }
    if constexpr (kJacobian) {
      // Row a of H (columns c ≥ a) and g[a] are the sums of ρ'·J_a times J_c and times r: r is
      // taken as one more row of J, g as one more column of H, up to four columns per pass.
      const double* rows[P + 1];
      for (int a = 0; a < P; ++a) rows[a] = chunk.jacobian[a];
      rows[P] = r;
      alignas(64) double weighted[kChunk];
      for (int a = 0; a < P; ++a) {
        const double* x = chunk.jacobian[a];  // ρ'·J_a: J_a itself without a loss (ρ' = 1)
        if (loss != nullptr) {
#pragma omp simd
          for (int i = 0; i < n; ++i) weighted[i] = weight[i] * x[i];
          x = weighted;
        }
        for (int c = a; c <= P; c += 4) {
          const int columns = std::min(4, P + 1 - c);
          double sums[4];
          switch (columns) {
            case 1:
              DotProducts<1>(x, rows + c, n, sums);
              break;
            case 2:
              DotProducts<2>(x, rows + c, n, sums);
              break;
            case 3:
              DotProducts<3>(x, rows + c, n, sums);
              break;
            default:
              DotProducts<4>(x, rows + c, n, sums);
              break;
          }
          for (int k = 0; k < columns; ++k) {
            (c + k < P ? H[a * P + c + k] : gradient[a]) += sums[k];
          }
        }
      }
    }
  }
  *cost = sum;
  return std::isfinite(sum);
}

template <EllipsoidModel kModel, ResidualSpace kSpace>
bool Accumulate(const Eigen::Vector3d* samples, std::size_t count, const uint8_t* excluded,
                double radius, const double* offset, const double* soft_iron, const ChunkLoss* loss,
                double* cost, double* H, double* gradient) {
  return H != nullptr
             ? AccumulateChunks<kModel, kSpace, true>(samples, count, excluded, radius, offset,
                                                      soft_iron, loss, cost, H, gradient)
             : AccumulateChunks<kModel, kSpace, false>(samples, count, excluded, radius, offset,
                                                       soft_iron, loss, cost, H, gradient);
}

// Calls Op::Run<model, space>(args...) for a model and residual space known at run time: one
// switch here instead of one per kernel.
template <typename Op, typename... Args>
auto Dispatch(EllipsoidModel model, ResidualSpace space, Args&&... args) {
  auto in_space = [&](auto model_constant) {
    constexpr EllipsoidModel kModel = decltype(model_constant)::value;
    return space == ResidualSpace::kCalibrated
               ? Op::template Run<kModel, ResidualSpace::kCalibrated>(args...)
               : Op::template Run<kModel, ResidualSpace::kMeasurement>(args...);
  };
  switch (model) {
    case EllipsoidModel::kSphere:
      return in_space(std::integral_constant<EllipsoidModel, EllipsoidModel::kSphere>());
    case EllipsoidModel::kDiagonal:
      return in_space(std::integral_constant<EllipsoidModel, EllipsoidModel::kDiagonal>());
    case EllipsoidModel::kFull:
      break;
  }
  return in_space(std::integral_constant<EllipsoidModel, EllipsoidModel::kFull>());
}

struct SingleResidualOp {
  template <EllipsoidModel kModel, ResidualSpace kSpace, typename... Args>
  static bool Run(Args&&... args) {
    return SingleResidual<kModel, kSpace>(args...);
  }
};
struct ManyResidualsOp {
  template <EllipsoidModel kModel, ResidualSpace kSpace, typename... Args>
  static void Run(Args&&... args) {
    ManyResiduals<kModel, kSpace>(args...);
  }
};
struct AccumulateOp {
  template <EllipsoidModel kModel, ResidualSpace kSpace, typename... Args>
  static bool Run(Args&&... args) {
    return Accumulate<kModel, kSpace>(args...);
  }
};

constexpr int kMaxParameters = 9;
using ParameterVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxParameters, 1>;
using ParameterMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor,
                                      kMaxParameters, kMaxParameters>;

}  // namespace

bool EvaluateEllipsoidResidual(const Eigen::Vector3d& m_ut, double radius_ut, EllipsoidModel model,
                               ResidualSpace space, const double* offset, const double* soft_iron,
                               double* residual, double* jacobian) {
  return Dispatch<SingleResidualOp>(model, space, m_ut, radius_ut, offset,
                                    SoftIronFromParameters(model, soft_iron), residual, jacobian);
}

void EvaluateEllipsoidResiduals(const Eigen::Vector3d* samples_ut, std::size_t n, double radius_ut,
                                EllipsoidModel model, ResidualSpace space, const double* offset,
                                const double* soft_iron, double* residuals) {
  Dispatch<ManyResidualsOp>(model, space, samples_ut, n, radius_ut, offset,
                            SoftIronFromParameters(model, soft_iron), residuals);
}

EllipsoidBlockCost::EllipsoidBlockCost(const Eigen::Vector3d* samples_ut, std::size_t count,
                                       double radius_ut, EllipsoidModel model, ResidualSpace space,
                                       const ceres::LossFunction* loss, const uint8_t* excluded)
    : samples_ut_(samples_ut),
      count_(count),
      radius_ut_(radius_ut),
      model_(model),
      space_(space),
      excluded_(excluded) {
  // Ceres' own losses, and any other, one residual at a time; ours a chunk at a time.
  loss_ = dynamic_cast<const ChunkLoss*>(loss);
  if (loss_ == nullptr && loss != nullptr) {
    adapter_ = std::make_unique<PerResidualLoss>(loss);
    loss_ = adapter_.get();
  }
  set_num_residuals(ParameterCount(model) + 1);
  mutable_parameter_block_sizes()->push_back(3);
  mutable_parameter_block_sizes()->push_back(SoftIronParameterCount(model));
}

bool EllipsoidBlockCost::Evaluate(double const* const* parameters, double* residuals,
                                  double** jacobians) const {
  const int p = ParameterCount(model_);
  double cost = 0.0;  // C = Σ ρ(rᵢ²)
  if (jacobians == nullptr) {
    // Only the cost is needed: any residual vector with |f|² = C will do.
    if (!Dispatch<AccumulateOp>(model_, space_, samples_ut_, count_, excluded_, radius_ut_,
                                parameters[0], parameters[1], loss_, &cost, nullptr, nullptr)) {
      return false;
    }
    for (int i = 0; i < p; ++i) residuals[i] = 0.0;
    residuals[p] = std::sqrt(cost);
    return true;
  }

  const int k = p - 3;
  std::lock_guard<std::mutex> lock(cache_mutex_);
  const bool cached = cache_valid_ &&
                      std::equal(parameters[0], parameters[0] + 3, cache_parameters_) &&
                      std::equal(parameters[1], parameters[1] + k, cache_parameters_ + 3);
  if (!cached) {
    cache_valid_ = false;
    if (!EvaluateCompressed(parameters, cache_residuals_, cache_jacobians_[0],
                            cache_jacobians_[1])) {
      return false;
    }
    std::copy(parameters[0], parameters[0] + 3, cache_parameters_);
    std::copy(parameters[1], parameters[1] + k, cache_parameters_ + 3);
    cache_valid_ = true;
  }
  std::copy(cache_residuals_, cache_residuals_ + p + 1, residuals);
  if (jacobians[0] != nullptr) {
    std::copy(cache_jacobians_[0], cache_jacobians_[0] + 3 * (p + 1), jacobians[0]);
  }
  if (jacobians[1] != nullptr) {
    std::copy(cache_jacobians_[1], cache_jacobians_[1] + k * (p + 1), jacobians[1]);
  }
  return true;
}

bool EllipsoidBlockCost::EvaluateCompressed(double const* const* parameters, double* residuals,
                                            double* jacobian_offset,
                                            double* jacobian_soft_iron) const {
  const int p = ParameterCount(model_);
  double cost = 0.0;
  ParameterMatrix H = ParameterMatrix::Zero(p, p);
  ParameterVector gradient = ParameterVector::Zero(p);
  if (!Dispatch<AccumulateOp>(model_, space_, samples_ut_, count_, excluded_, radius_ut_,
                              parameters[0], parameters[1], loss_, &cost, H.data(),
                              gradient.data())) {
    return false;
  }
  H.triangularView<Eigen::StrictlyLower>() = H.transpose();
  if (!H.allFinite() || !gradient.allFinite()) return false;

  // H = Lᵀ·L; residual z solves Lᵀ·z = g. Cholesky where H is positive definite, else the
  // eigen-decomposition with the null space dropped (g lies in H's range).
  ParameterMatrix L(p, p);
  ParameterVector z(p);
  Eigen::LLT<ParameterMatrix> llt(H);
  if (llt.info() == Eigen::Success) {
    L = llt.matrixU();
    z = llt.matrixU().transpose().solve(gradient);
  } else {
    Eigen::SelfAdjointEigenSolver<ParameterMatrix> eigen(H);
    const double largest = std::max(eigen.eigenvalues().maxCoeff(), 0.0);
    for (int k = 0; k < p; ++k) {
      const double lambda = eigen.eigenvalues()[k];
      const double root = lambda > 1e-14 * largest ? std::sqrt(lambda) : 0.0;
      L.row(k) = root * eigen.eigenvectors().col(k).transpose();
      z[k] = root > 0.0 ? eigen.eigenvectors().col(k).dot(gradient) / root : 0.0;
    }
  }
  for (int i = 0; i < p; ++i) residuals[i] = z[i];
  residuals[p] = std::sqrt(std::max(0.0, cost - z.squaredNorm()));

  // Row-major Jacobians: block 0 is the offset's 3 columns, block 1 the soft iron's.
  const int k = p - 3;
  for (int row = 0; row <= p; ++row) {
    for (int c = 0; c < 3; ++c) jacobian_offset[row * 3 + c] = row < p ? L(row, c) : 0.0;
    for (int c = 0; c < k; ++c) jacobian_soft_iron[row * k + c] = row < p ? L(row, 3 + c) : 0.0;
  }
  return true;
}

}  // namespace ironfit
