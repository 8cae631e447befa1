#include "solver/ellipsoid_fit.h"

#include <ceres/ceres.h>
#include <glog/logging.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>

#include "common/parallel_for.h"
#include "common/stage_timer.h"
#include "solver/ellipsoid_solve.h"

namespace ironfit {
namespace {

// Robust loss scale per robust standard deviation: the usual 95 %-efficiency constants.
constexpr double kCauchyScale = 2.3849;
constexpr double kHuberScale = 1.345;
// The largest ratio of all samples to warm-start samples (see FitEllipsoid).
constexpr std::size_t kOneStepRatio = 64;
// Median absolute deviation to standard deviation for Gaussian residuals.
constexpr double kMadToSigma = 1.4826;

using Vector = Eigen::VectorXd;

// Residuals of the samples at theta; +∞ where undefined (a sample at the centre), which makes
// it an outlier rather than a reason to stop.
void Residuals(const std::vector<Eigen::Vector3d>& samples, double radius, EllipsoidModel model,
               ResidualSpace space, const Vector& theta, int threads,
               std::vector<double>* residuals) {
  const EllipsoidParameters p = ToParameters(model, theta);
  residuals->resize(samples.size());
  ParallelFor(samples.size(), threads, [&](int, std::size_t begin, std::size_t end) {
    EvaluateEllipsoidResiduals(samples.data() + begin, end - begin, radius, model, space, p.offset,
                               p.soft_iron, residuals->data() + begin);
    for (std::size_t i = begin; i < end; ++i) {
      if (std::isnan((*residuals)[i])) (*residuals)[i] = std::numeric_limits<double>::infinity();
    }
  });
}

// Flags the samples whose residual under (model, p) is beyond threshold, or undefined;
// returns how many. In chunks, so that no array of all residuals is needed.
std::size_t MarkOutliers(const std::vector<Eigen::Vector3d>& samples, double radius,
                         EllipsoidModel model, ResidualSpace space, const EllipsoidParameters& p,
                         double threshold, int threads, std::vector<uint8_t>* outlier) {
  outlier->resize(samples.size());
  const int workers = ParallelForThreads(samples.size(), threads);
  std::vector<std::size_t> counts(workers, 0);
  ParallelFor(samples.size(), threads, [&](int t, std::size_t begin, std::size_t end) {
    constexpr std::size_t kChunk = 1024;
    double residuals[kChunk];
    for (std::size_t start = begin; start < end; start += kChunk) {
      const std::size_t n = std::min(kChunk, end - start);
      EvaluateEllipsoidResiduals(samples.data() + start, n, radius, model, space, p.offset,
                                 p.soft_iron, residuals);
      for (std::size_t i = 0; i < n; ++i) {
        const bool out = !(std::abs(residuals[i]) <= threshold);  // NaN is out too.
        (*outlier)[start + i] = out;
        counts[t] += out;
      }
    }
  });
  std::size_t total = 0;
  for (std::size_t c : counts) total += c;
  return total;
}

// kMadToSigma · median |r − median r|: a standard deviation that outliers do not move.
// Residuals of a fit of p parameters are smaller than the noise by about sqrt((N − p)/N),
// which at N = 20 would make a 5σ threshold a 3.7σ one; the factor undoes that.
double RobustSigma(std::vector<double> r, int parameters) {
  const double n = static_cast<double>(r.size());
  const double dof = n > parameters ? std::sqrt(n / (n - parameters)) : 1.0;
  const auto median = [](std::vector<double>* v) {
    auto middle = v->begin() + v->size() / 2;
    std::nth_element(v->begin(), middle, v->end());
    return *middle;
  };
  const double center = median(&r);
  for (double& x : r) x = std::abs(x - center);
  return kMadToSigma * median(&r) * dof;
}

std::unique_ptr<ceres::LossFunction> MakeLoss(RobustLoss loss, double sigma) {
  switch (loss) {
    case RobustLoss::kCauchy:
      return std::make_unique<ceres::CauchyLoss>(kCauchyScale * sigma);
    case RobustLoss::kHuber:
      return std::make_unique<ceres::HuberLoss>(kHuberScale * sigma);
    case RobustLoss::kNone:
      break;
  }
  return nullptr;
}

// Every stride-th sample, for the warm start.
std::vector<Eigen::Vector3d> Subsample(const std::vector<Eigen::Vector3d>& samples,
                                       std::size_t target) {
  if (samples.size() <= target) return samples;
  std::vector<Eigen::Vector3d> subsample;
  subsample.reserve(target);
  const double stride = static_cast<double>(samples.size()) / target;
  for (std::size_t i = 0; i < target; ++i) {
    subsample.push_back(samples[static_cast<std::size_t>(i * stride)]);
  }
  return subsample;
}

// Smallest singular value of the Jacobian once its columns have unit norm.
double Conditioning(const Eigen::MatrixXd& information) {
  const Eigen::VectorXd d = information.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd normalized = d.asDiagonal() * information * d.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(normalized, Eigen::EigenvaluesOnly);
  return std::sqrt(std::max(0.0, eigen.eigenvalues().minCoeff()));
}

// 1σ direction uncertainty over the sphere: for each calibrated direction u, the covariance
// of c = S·(m − b) projected perpendicular to u, as an angle.
DirectionDifference DirectionUncertainty(EllipsoidModel model, const Vector& theta, double radius,
                                         const Eigen::MatrixXd& covariance) {
  const EllipsoidParameters p = ToParameters(model, theta);
  const Eigen::Matrix3d S = SoftIronFromParameters(model, p.soft_iron);
  const Eigen::Matrix3d S_inverse = S.inverse();
  const int n = ParameterCount(model);
  DirectionDifference result;
  double sum = 0.0;
  const std::vector<Eigen::Vector3d> directions = FibonacciSphere(500);
  for (const Eigen::Vector3d& u : directions) {
    const Eigen::Vector3d d = S_inverse * (radius * u);  // m − b
    Eigen::MatrixXd J(3, n);
    J.leftCols(3) = -S;
    for (int j = 0; j < n - 3; ++j) J.col(3 + j) = SoftIronBasis(model, j) * d;
    const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - u * u.transpose();
    const double variance = (P * J * covariance * J.transpose() * P).trace();
    const double angle = std::sqrt(std::max(0.0, variance)) / radius * 180.0 / M_PI;
    result.max_deg = std::max(result.max_deg, angle);
    sum += angle * angle;
  }
  result.rms_deg = std::sqrt(sum / directions.size());
  return result;
}

// Replaces S by the positive-definite root of S², which gives the same |S·d| for every d.
bool MakePositiveDefinite(EllipsoidModel model, Vector* theta) {
  EllipsoidParameters p = ToParameters(model, *theta);
  const Eigen::Matrix3d S = SoftIronFromParameters(model, p.soft_iron);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(S);
  if (eigen.eigenvalues().minCoeff() > 0.0) return false;
  const Eigen::Matrix3d root = eigen.eigenvectors() * eigen.eigenvalues().cwiseAbs().asDiagonal() *
                               eigen.eigenvectors().transpose();
  theta->tail(SoftIronParameterCount(model)) = SoftIronToParameters(model, root);
  return true;
}

std::string Advice(EllipsoidModel model) {
  return model == EllipsoidModel::kSphere
             ? "turn the device about more axes"
             : "turn the device about another axis so that the field is seen from all sides, "
               "or use --model=auto to fit only what the data determine";
}

}  // namespace

std::size_t OutliersByRule(const std::vector<Eigen::Vector3d>& samples_ut,
                           const Calibration& robust_calibration, ResidualSpace space,
                           double threshold_ut, int threads, std::vector<uint8_t>* outlier) {
  // Any model's matrix is a full one: the general kernel gives the same residuals.
  Eigen::VectorXd theta(ParameterCount(EllipsoidModel::kFull));
  theta.head(3) = robust_calibration.offset_ut;
  theta.tail(6) = SoftIronToParameters(EllipsoidModel::kFull, robust_calibration.soft_iron);
  return MarkOutliers(samples_ut, robust_calibration.radius_ut, EllipsoidModel::kFull, space,
                      ToParameters(EllipsoidModel::kFull, theta), threshold_ut, threads, outlier);
}

std::string RobustLossName(RobustLoss loss) {
  switch (loss) {
    case RobustLoss::kNone:
      return "none";
    case RobustLoss::kHuber:
      return "huber";
    case RobustLoss::kCauchy:
      break;
  }
  return "cauchy";
}

bool ParseRobustLoss(const std::string& name, RobustLoss* loss) {
  for (RobustLoss l : {RobustLoss::kNone, RobustLoss::kCauchy, RobustLoss::kHuber}) {
    if (name == RobustLossName(l)) {
      *loss = l;
      return true;
    }
  }
  return false;
}

Status EllipsoidFitOptions::Check() const {
  if (!(field_ut >= 0.0) || !std::isfinite(field_ut)) {
    return Status::BadInput("--field_ut must be a positive field in µT");
  }
  if (!(outlier_sigmas > 0.0)) return Status::BadInput("the outlier threshold must be positive");
  CHECK_GT(warm_start_samples, 0u);
  CHECK_GT(block_samples, 0u);
  CHECK_GT(num_threads, 0);
  CHECK_GT(max_iterations, 0);
  return Status::Ok();
}

Status FitEllipsoid(const std::vector<Eigen::Vector3d>& samples_ut, const MinMaxCalibration& start,
                    const EllipsoidFitOptions& options, EllipsoidFit* fit) {
  Status status = options.Check();
  if (!status.ok()) return status;
  const EllipsoidModel model = options.model;
  const int n_parameters = ParameterCount(model);
  const std::string model_name = EllipsoidModelName(model);
  // Twice as many samples as parameters: fewer leave no degrees of freedom for σ̂.
  if (samples_ut.size() < static_cast<std::size_t>(2 * n_parameters)) {
    return Status::Undetermined(
        "the " + model_name + " model has " + std::to_string(n_parameters) +
        " parameters and needs at least " + std::to_string(2 * n_parameters) + " samples, not " +
        std::to_string(samples_ut.size()) + ": record more, or use --model=sphere");
  }

  // A plane (a device turned about one axis) leaves the ellipsoid's extent across it free
  // for every model; say so before a fit wanders along that freedom.
  StageTimer timer("FitEllipsoid");
  // One Gauss–Newton step from the subsample's solution leaves a Newton decrement that grows
  // about as (N / subsample)²; at a ratio of 64 it is near 1e-5 σ², far below what matters.
  const std::size_t warm_samples =
      std::max(options.warm_start_samples, samples_ut.size() / kOneStepRatio);
  // The robust stage only has to find the outliers and the noise scale: a subsample of
  // warm_start_samples does; the least-squares warm start below takes warm_samples.
  const std::vector<Eigen::Vector3d> subsample = Subsample(samples_ut, options.warm_start_samples);
  {
    // A plane shows in the spread of the samples themselves: across it only the noise is left.
    // (Not in min/max-calibrated directions: min/max divides by that axis' tiny range and blows
    // the plane back up.) An even subsample shows it as well as all samples do.
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& m : subsample) mean += m;
    mean /= static_cast<double>(subsample.size());
    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
    for (const Eigen::Vector3d& m : subsample) scatter += (m - mean) * (m - mean).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(scatter);
    const double largest = eigen.eigenvalues()[2];
    if (largest > 0.0 && !(eigen.eigenvalues()[1] >= options.min_scatter_ratio * largest)) {
      // Across two directions only noise: the samples are strung along one line.
      const Eigen::Vector3d along = eigen.eigenvectors().col(2);
      char axis[96];
      std::snprintf(axis, sizeof(axis), "(%.2f, %.2f, %.2f)", along.x(), along.y(), along.z());
      return Status::Undetermined(
          std::string("the samples lie near one line, along ") + axis +
          ": the field hardly changed direction, and no model is determined; turn the device "
          "about all three axes while recording");
    }
    if (!(eigen.eigenvalues()[0] >= options.min_scatter_ratio * largest) || !(largest > 0.0)) {
      const Eigen::Vector3d normal = eigen.eigenvectors().col(0);
      char axis[96];
      std::snprintf(axis, sizeof(axis), "(%.2f, %.2f, %.2f)", normal.x(), normal.y(), normal.z());
      return Status::Undetermined(
          std::string("the samples lie near one plane, normal ") + axis +
          ": the device was turned about one axis only, and no model is determined; turn it "
          "about another axis too");
    }
  }
  timer.Stage("plane check");
  EllipsoidFit result;
  result.model = model;
  result.loss = options.loss;
  result.residual_space = options.residual_space;
  // Fit at the min/max radius: the radius convention is applied at the end (step 4).
  const double radius = start.average_ut;
  result.internal_radius_ut = radius;
  Vector theta(n_parameters);
  theta.head(3) = start.offset_ut;
  theta.tail(n_parameters - 3) = SoftIronToParameters(model, start.AsCalibration().soft_iron);

  int iterations = 0;
  std::vector<double> residuals;
  result.outlier.assign(samples_ut.size(), 0);

  // 1 and 2: warm start, robust.
  if (options.loss != RobustLoss::kNone) {
    const double sigma_floor = 1e-9 * radius;
    // The noise scale comes from distinct readings: a device left resting gives thousands of
    // identical samples, whose zero residuals would make the median absolute deviation 0 and
    // every moving sample an outlier.
    std::vector<Eigen::Vector3d> distinct = subsample;
    std::sort(distinct.begin(), distinct.end(),
              [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
                return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
              });
    distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
    if (distinct.size() < static_cast<std::size_t>(2 * n_parameters)) {
      return Status::Undetermined("only " + std::to_string(distinct.size()) +
                                  " distinct readings: the device did not move; " + Advice(model));
    }
    for (int pass = 0; pass < 2; ++pass) {
      Residuals(distinct, radius, model, options.residual_space, theta, options.num_threads,
                &residuals);
      const double sigma = std::max(RobustSigma(residuals, n_parameters), sigma_floor);
      const std::unique_ptr<ceres::LossFunction> loss = MakeLoss(options.loss, sigma);
      const SolveResult solved =
          Solve(subsample, radius, options, loss.get(), false, options.max_iterations, &theta);
      iterations += solved.iterations;
      if (!solved.usable) {
        return Status::Undetermined("the robust " + model_name + " fit failed (" + solved.message +
                                    "): " + Advice(model));
      }
    }
    timer.Stage("robust fits");
    Residuals(distinct, radius, model, options.residual_space, theta, options.num_threads,
              &residuals);
    result.loss_scale_ut = std::max(RobustSigma(residuals, n_parameters), sigma_floor);
    result.outlier_threshold_ut = options.outlier_sigmas * result.loss_scale_ut;
    const EllipsoidParameters robust = ToParameters(model, theta);
    result.robust_calibration.offset_ut = theta.head(3);
    result.robust_calibration.soft_iron = SoftIronFromParameters(model, robust.soft_iron);
    result.robust_calibration.radius_ut = radius;
    result.outliers =
        MarkOutliers(samples_ut, radius, model, options.residual_space, robust,
                     result.outlier_threshold_ut, options.num_threads, &result.outlier);
    if (2 * result.outliers > samples_ut.size()) {
      return Status::Undetermined(
          std::to_string(result.outliers) + " of " + std::to_string(samples_ut.size()) +
          " samples lie far off the robust fit: more outliers than data, so no ellipsoid is "
          "supported by the samples; check the sensor chain and record again");
    }
    if (samples_ut.size() - result.outliers < static_cast<std::size_t>(2 * n_parameters)) {
      return Status::Undetermined("only " + std::to_string(samples_ut.size() - result.outliers) +
                                  " samples are left after rejecting " +
                                  std::to_string(result.outliers) + " outliers: " + Advice(model));
    }
  }

  // 3: least squares on the samples used, with covariance. Beyond warm_start_samples the
  // subsample's least-squares solution is √N-consistent, and one Gauss–Newton step from it over
  // all samples is as efficient as iterating to the end (Le Cam's one-step estimator); the
  // Newton decrement below checks that the step left nothing of statistical size.
  const std::size_t used_count = samples_ut.size() - result.outliers;
  const bool one_step = used_count > warm_samples;
  if (one_step) {
    std::vector<Eigen::Vector3d> used_subsample;
    used_subsample.reserve(warm_samples + 1);
    const double stride = static_cast<double>(samples_ut.size()) / warm_samples;
    for (double x = 0.0; x < samples_ut.size(); x += stride) {
      const std::size_t i = static_cast<std::size_t>(x);
      if (!result.outlier[i]) used_subsample.push_back(samples_ut[i]);
    }
    iterations +=
        Solve(used_subsample, radius, options, nullptr, false, options.max_iterations, &theta)
            .iterations;
  }
  timer.Stage("outliers and least squares warm start");
  SolveResult solved;
  if (one_step) {
    // One Gauss–Newton step from the warm start; linearised again where it lands, the Newton
    // decrement gᵀH⁻¹g left there, in units of σ̂², is the distance to the optimum in standard
    // errors squared. Below 1e-4 it is under 1 % of a standard error, and the step is the
    // answer, with the cost, JᵀJ and covariance where it landed.
    const SolveResult at_start =
        Linearize(samples_ut, radius, options, theta, false, &result.outlier);
    Vector step;
    if (at_start.usable && NewtonStep(at_start, &step)) {
      theta += step;
      MakePositiveDefinite(model, &theta);
      solved = Linearize(samples_ut, radius, options, theta, true, &result.outlier);
      iterations += 1;
    }
    if (solved.usable && solved.covariance_ok) {
      const double sigma2 = 2.0 * solved.cost / (used_count - n_parameters);
      const double decrement =
          solved.gradient.dot(solved.information.ldlt().solve(solved.gradient)) / sigma2;
      solved.converged = std::isfinite(decrement) && decrement < 1e-4;
      result.one_step = solved.converged;
      VLOG(1) << "one-step Newton decrement " << decrement << " σ²";
    }
  }
  if (!one_step || !solved.usable || !solved.converged) {
    // Fewer samples than the subsample, or the subsample was too small a part of the data for
    // one step: Levenberg–Marquardt to the end.
    solved = Solve(samples_ut, radius, options, nullptr, true, options.max_iterations, &theta,
                   &result.outlier);
    iterations += solved.iterations;
    if (solved.usable && MakePositiveDefinite(model, &theta)) {
      solved = Solve(samples_ut, radius, options, nullptr, true, options.max_iterations, &theta,
                     &result.outlier);
      iterations += solved.iterations;
    }
  }
  if (!solved.usable || !theta.allFinite()) {
    return Status::Undetermined("the " + model_name + " fit failed (" + solved.message +
                                "): " + Advice(model));
  }
  timer.Stage("final least squares with covariance");
  result.iterations = iterations;
  result.used = used_count;
  result.rss = 2.0 * solved.cost;
  result.sigma_ut = std::sqrt(result.rss / (result.used - n_parameters));
  result.converged = solved.converged;
  result.conditioning = Conditioning(solved.information);
  if (!(result.conditioning >= options.min_conditioning)) {
    char buffer[64];
    std::snprintf(buffer, sizeof(buffer), "%.2g", result.conditioning);
    return Status::Undetermined(
        "the samples do not determine the " + model_name + " model (conditioning " + buffer +
        ", needs " + std::to_string(options.min_conditioning).substr(0, 6) +
        "): they lie near a plane, a single circle or a small cap; " + Advice(model));
  }
  if (!result.converged) {
    return Status::Undetermined("the " + model_name + " fit did not converge (" + solved.message +
                                ")");
  }
  if (!solved.covariance_ok) {
    return Status::Undetermined("the " + model_name +
                                " fit's covariance is singular: the data do not determine it; " +
                                Advice(model));
  }
  result.parameters = theta;
  result.covariance = solved.covariance * (result.sigma_ut * result.sigma_ut);
  result.direction_uncertainty = DirectionUncertainty(model, theta, radius, result.covariance);
  if (!(result.direction_uncertainty.max_deg <= options.max_direction_uncertainty_deg)) {
    char buffer[160];
    std::snprintf(buffer, sizeof(buffer),
                  "the data determine the %s model's directions only to ±%.2g° (1σ, worst "
                  "direction; the limit is %.2g°): ",
                  model_name.c_str(), result.direction_uncertainty.max_deg,
                  options.max_direction_uncertainty_deg);
    return Status::Undetermined(buffer + std::string("record more samples over more "
                                                     "orientations, or use --model=auto"));
  }

  // 4: the radius convention, with the covariance carried through its Jacobian.
  const EllipsoidParameters p = ToParameters(model, theta);
  const Eigen::Matrix3d S = SoftIronFromParameters(model, p.soft_iron);
  const int k = SoftIronParameterCount(model);
  double c;
  Eigen::RowVectorXd dc = Eigen::RowVectorXd::Zero(n_parameters);  // ∂c/∂θ
  if (options.field_ut > 0.0) {
    c = options.field_ut / radius;
  } else {
    const double det = S.determinant();
    if (!(det > 0.0)) {
      return Status::Undetermined("the fitted soft-iron matrix is singular: " + Advice(model));
    }
    c = std::cbrt(1.0 / det);
    // ∂det/∂s_j = det·tr(S⁻¹E_j), so ∂c/∂s_j = −c/3·tr(S⁻¹E_j).
    const Eigen::Matrix3d S_inverse = S.inverse();
    for (int j = 0; j < k; ++j) {
      dc[3 + j] = -c / 3.0 * (S_inverse * SoftIronBasis(model, j)).trace();
    }
  }
  // Output parameters: b, c·s, c·radius.
  Eigen::MatrixXd T = Eigen::MatrixXd::Zero(n_parameters + 1, n_parameters);
  T.topLeftCorner(3, 3).setIdentity();
  for (int j = 0; j < k; ++j) {
    T.row(3 + j) = theta[3 + j] * dc;
    T(3 + j, 3 + j) += c;
  }
  T.row(n_parameters) = radius * dc;
  const Eigen::MatrixXd output_covariance = T * result.covariance * T.transpose();
  result.calibration.offset_ut = theta.head(3);
  result.calibration.soft_iron = c * S;
  result.calibration.radius_ut = options.field_ut > 0.0 ? options.field_ut : c * radius;
  for (int i = 0; i < 3; ++i) result.offset_stddev_ut[i] = std::sqrt(output_covariance(i, i));
  double s_stddev[6];
  for (int j = 0; j < k; ++j) s_stddev[j] = std::sqrt(output_covariance(3 + j, 3 + j));
  result.soft_iron_stddev = SoftIronFromParameters(model, s_stddev);
  // With det S = 1 the sphere model's S is exactly I.
  if (model == EllipsoidModel::kSphere && options.field_ut == 0.0)
    result.soft_iron_stddev.setZero();
  result.radius_stddev_ut =
      options.field_ut > 0.0 ? 0.0 : std::sqrt(output_covariance(n_parameters, n_parameters));
  // Whatever happened inside Ceres and Eigen, a calibration with a NaN, an infinity or a soft
  // iron that is not positive definite is never handed out as one.
  const Calibration& out = result.calibration;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(out.soft_iron, Eigen::EigenvaluesOnly);
  if (!out.offset_ut.allFinite() || !out.soft_iron.allFinite() || !std::isfinite(out.radius_ut) ||
      !(out.radius_ut > 0.0) || !result.offset_stddev_ut.allFinite() ||
      !result.soft_iron_stddev.allFinite() || !std::isfinite(result.radius_stddev_ut) ||
      !std::isfinite(result.sigma_ut)) {
    return Status::Undetermined(
        "the " + model_name +
        " fit produced a value that is not a finite number: " + Advice(model));
  }
  if (!(eigen.eigenvalues().minCoeff() > 0.0)) {
    return Status::Undetermined(
        "the " + model_name + " fit's soft-iron matrix is not positive definite: " + Advice(model));
  }
  *fit = std::move(result);
  return Status::Ok();
}

}  // namespace ironfit
