#include "solver/ellipsoid_cost.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>

namespace ironfit {
namespace {

constexpr int kMaxParameters = 9;
using ParameterVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxParameters, 1>;
using ParameterMatrix =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxParameters, kMaxParameters>;

// xᵀ·E_j·y for the model's basis matrix E_j, without forming E_j.
double BasisForm(EllipsoidModel model, int j, const Eigen::Vector3d& x, const Eigen::Vector3d& y) {
  switch (model) {
    case EllipsoidModel::kSphere:
      return x.dot(y);
    case EllipsoidModel::kDiagonal:
      return x[j] * y[j];
    case EllipsoidModel::kFull:
      break;
  }
  // Upper triangle in row order: (0,0) (0,1) (0,2) (1,1) (1,2) (2,2).
  static constexpr int kRow[6] = {0, 0, 0, 1, 1, 2};
  static constexpr int kCol[6] = {0, 1, 2, 1, 2, 2};
  const int a = kRow[j];
  const int b = kCol[j];
  return a == b ? x[a] * y[a] : x[a] * y[b] + x[b] * y[a];
}

}  // namespace

bool EvaluateEllipsoidResidual(const Eigen::Vector3d& m_ut, double radius_ut, EllipsoidModel model,
                               ResidualSpace space, const double* offset, const double* soft_iron,
                               double* residual, double* jacobian) {
  const Eigen::Matrix3d S = SoftIronFromParameters(model, soft_iron);
  const Eigen::Vector3d d = m_ut - Eigen::Vector3d(offset[0], offset[1], offset[2]);
  const Eigen::Vector3d v = S * d;
  const double n = v.norm();
  if (!(n > 0.0) || !std::isfinite(n)) return false;
  const Eigen::Vector3d u = v / n;
  const Eigen::Vector3d g = S * u;  // Gradient of the plain residual with respect to m.
  const double r = n - radius_ut;
  const int k = SoftIronParameterCount(model);
  if (space == ResidualSpace::kCalibrated) {
    *residual = r;
    if (jacobian != nullptr) {
      // ∂r/∂b = −(S·u)ᵀ, ∂r/∂s_j = uᵀ·E_j·d.
      for (int i = 0; i < 3; ++i) jacobian[i] = -g[i];
      for (int j = 0; j < k; ++j) jacobian[3 + j] = BasisForm(model, j, u, d);
    }
    return true;
  }
  const double w = g.norm();
  if (!(w > 0.0)) return false;
  const double rw = r / w;
  *residual = rw;
  if (jacobian == nullptr) return true;
  // rw = r/w with w = |S·u|. With q = g/w and P = (I − u·uᵀ)/n (the derivative of u = v/|v|),
  // and a = P·S·q:  ∂w/∂b = −(S·a)ᵀ,  ∂w/∂s_j = qᵀ·E_j·u + aᵀ·E_j·d,
  // and ∂rw = (∂r − rw·∂w) / w.
  const Eigen::Vector3d q = g / w;
  const Eigen::Vector3d sq = S * q;
  const Eigen::Vector3d a = (sq - u * u.dot(sq)) / n;
  const Eigen::Vector3d sa = S * a;
  for (int i = 0; i < 3; ++i) jacobian[i] = (-g[i] + rw * sa[i]) / w;
  for (int j = 0; j < k; ++j) {
    const double dr = BasisForm(model, j, u, d);
    const double dw = BasisForm(model, j, q, u) + BasisForm(model, j, a, d);
    jacobian[3 + j] = (dr - rw * dw) / w;
  }
  return true;
}

EllipsoidBlockCost::EllipsoidBlockCost(const Eigen::Vector3d* samples_ut, std::size_t count,
                                       double radius_ut, EllipsoidModel model, ResidualSpace space,
                                       const ceres::LossFunction* loss)
    : samples_ut_(samples_ut),
      count_(count),
      radius_ut_(radius_ut),
      model_(model),
      space_(space),
      loss_(loss) {
  set_num_residuals(ParameterCount(model) + 1);
  mutable_parameter_block_sizes()->push_back(3);
  mutable_parameter_block_sizes()->push_back(SoftIronParameterCount(model));
}

bool EllipsoidBlockCost::Evaluate(double const* const* parameters, double* residuals,
                                  double** jacobians) const {
  const int p = ParameterCount(model_);
  const double* offset = parameters[0];
  const double* soft_iron = parameters[1];
  double cost = 0.0;  // C = Σ ρ(rᵢ²)
  double rho[3] = {0.0, 1.0, 0.0};

  if (jacobians == nullptr) {
    // Only the cost is needed: any residual vector with |f|² = C will do.
    for (std::size_t i = 0; i < count_; ++i) {
      double r;
      if (!EvaluateEllipsoidResidual(samples_ut_[i], radius_ut_, model_, space_, offset, soft_iron,
                                     &r, nullptr)) {
        return false;
      }
      if (loss_ != nullptr) {
        loss_->Evaluate(r * r, rho);
        cost += rho[0];
      } else {
        cost += r * r;
      }
    }
    for (int i = 0; i < p; ++i) residuals[i] = 0.0;
    residuals[p] = std::sqrt(cost);
    return std::isfinite(cost);
  }

  ParameterMatrix H = ParameterMatrix::Zero(p, p);
  ParameterVector gradient = ParameterVector::Zero(p);
  double jacobian[kMaxParameters];
  for (std::size_t i = 0; i < count_; ++i) {
    double r;
    if (!EvaluateEllipsoidResidual(samples_ut_[i], radius_ut_, model_, space_, offset, soft_iron,
                                   &r, jacobian)) {
      return false;
    }
    double scale = 1.0;
    if (loss_ != nullptr) {
      loss_->Evaluate(r * r, rho);
      cost += rho[0];
      scale = std::sqrt(rho[1]);
    } else {
      cost += r * r;
    }
    const Eigen::Map<const ParameterVector> J(jacobian, p);
    H.selfadjointView<Eigen::Upper>().rankUpdate(J, scale * scale);
    gradient += (scale * scale * r) * J;
  }
  H.triangularView<Eigen::StrictlyLower>() = H.transpose();
  if (!std::isfinite(cost) || !H.allFinite()) return false;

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
    for (int c = 0; c < 3; ++c) {
      if (jacobians[0] != nullptr) jacobians[0][row * 3 + c] = row < p ? L(row, c) : 0.0;
    }
    for (int c = 0; c < k; ++c) {
      if (jacobians[1] != nullptr) jacobians[1][row * k + c] = row < p ? L(row, 3 + c) : 0.0;
    }
  }
  return true;
}

}  // namespace ironfit
