// The full ellipsoid fit as the named stages of ellipsoid_fit.h, in that order. In the manner
// of Ceres' examples: the model is EllipsoidModel (ellipsoid_model.h), its cost the residual of
// ellipsoid_cost.h, the solves are ellipsoid_solve.h's; what is here is the order of the
// stages and why each is there.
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

#include "common/stage_timer.h"
#include "solver/direction_uncertainty.h"
#include "solver/ellipsoid_solve.h"
#include "solver/equal_values.h"
#include "solver/positive_definite.h"
#include "solver/robust_start.h"

namespace ironfit {
namespace {

// The largest ratio of all samples to warm-start samples (see LeastSquaresStage).
constexpr std::size_t kOneStepRatio = 64;
// The robust stage's first pass (RobustFits).
constexpr std::size_t kFirstPassSamples = 250;
// The Newton decrement, in σ̂², below which the steps have reached the optimum (NewtonSteps),
// and how many steps they may take before Levenberg–Marquardt takes over.
constexpr double kMaxNewtonDecrement = 1e-4;
constexpr int kMaxNewtonSteps = 3;

using Vector = Eigen::VectorXd;

// What the stages share: the inputs, and the fit as far as it has come.
struct FitInProgress {
  FitInProgress(const std::vector<Eigen::Vector3d>& samples_ut, const MinMaxCalibration& start,
                const EllipsoidFitOptions& fit_options)
      : samples(samples_ut),
        options(fit_options),
        model(fit_options.model),
        n_parameters(ParameterCount(fit_options.model)),
        model_name(EllipsoidModelName(fit_options.model)),
        radius(start.average_ut),
        start_minmax(start),
        theta(n_parameters) {
    theta.head(3) = start.offset_ut;
    theta.tail(n_parameters - 3) = SoftIronToParameters(model, start.AsCalibration().soft_iron);
    result.model = model;
    result.loss = options.loss;
    result.residual_space = options.residual_space;
    result.internal_radius_ut = radius;
    result.outlier.assign(samples.size(), 0);
  }

  const std::vector<Eigen::Vector3d>& samples;
  const EllipsoidFitOptions& options;
  const EllipsoidModel model;
  const int n_parameters;
  const std::string model_name;
  // The parameters are fitted at the min/max radius; RadiusConvention rescales at the end.
  const double radius;
  const MinMaxCalibration start_minmax;
  // An even subsample of at most warm_start_samples (PlaneCheck), and a scattered one of at
  // most robust_samples (RobustStage).
  std::vector<Eigen::Vector3d> subsample;
  std::vector<Eigen::Vector3d> robust_subsample;
  Vector theta;
  int iterations = 0;
  SolveResult solved;  // The last least-squares solve, with covariance.
  EllipsoidFit result;
  StageTimer timer{"FitEllipsoid"};
};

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

// Smallest singular value of the Jacobian once its columns have unit norm.
double Conditioning(const Eigen::MatrixXd& information) {
  const Eigen::VectorXd d = information.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd normalized = d.asDiagonal() * information * d.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(normalized, Eigen::EigenvaluesOnly);
  return std::sqrt(std::max(0.0, eigen.eigenvalues().minCoeff()));
}

// Replaces S by its positive-definite form (positive_definite.h), which gives the same
// residuals; true when S was not positive definite. A non-finite S is left as it is, for
// LeastSquaresOrOneStep to refuse.
bool MakePositiveDefinite(EllipsoidModel model, Vector* theta) {
  const EllipsoidParameters p = ToParameters(model, *theta);
  const Eigen::Matrix3d S = SoftIronFromParameters(model, p.soft_iron);
  if (!S.allFinite() || IsPositiveDefinite(S)) return false;
  theta->tail(SoftIronParameterCount(model)) = SoftIronToParameters(model, PositiveDefiniteForm(S));
  return true;
}

// What to do when the data do not determine the model; --model=auto only where the user did not
// give it already (EllipsoidFitOptions::suggest_auto_model).
std::string Advice(const FitInProgress& fit) {
  if (fit.model == EllipsoidModel::kSphere) return "turn the device about more axes";
  return std::string(
             "turn the device about another axis so that the field is seen from all "
             "sides") +
         (fit.options.suggest_auto_model
              ? ", or use --model=auto to fit only what the data determine"
              : "");
}

// "(x, y, z)" of a unit vector, for a message.
std::string AxisText(const Eigen::Vector3d& axis) {
  char text[96];
  std::snprintf(text, sizeof(text), "(%.2f, %.2f, %.2f)", axis.x(), axis.y(), axis.z());
  return text;
}

// Twice as many samples as parameters: fewer leave no degrees of freedom for σ̂.
Status CheckEnoughSamples(std::size_t samples, EllipsoidModel model) {
  const int n_parameters = ParameterCount(model);
  if (samples >= static_cast<std::size_t>(2 * n_parameters)) return Status::Ok();
  return Status::Undetermined("the " + EllipsoidModelName(model) + " model has " +
                              std::to_string(n_parameters) + " parameters and needs at least " +
                              std::to_string(2 * n_parameters) + " samples, not " +
                              std::to_string(samples) + ": record more, or use --model=sphere");
}

// Stage 1. A plane (a device turned about one axis) leaves the ellipsoid's extent across it
// free for every model; say so before a fit wanders along that freedom. A plane shows in the
// spread of the samples themselves: across it only the noise is left. (Not in min/max-calibrated
// directions: min/max divides by that axis' tiny range and blows the plane back up.) An even
// subsample shows it as well as all samples do.
Status PlaneCheck(FitInProgress* fit) {
  // The robust stage only has to find the outliers and the noise scale: a subsample of
  // warm_start_samples does, and the plane check takes the same one.
  fit->subsample = EvenSubsample(fit->samples, fit->options.warm_start_samples);
  // Judged on the samples near the start (NearStart), so that a few gross values, whose
  // scatter is hundreds of times the field's, do not decide whether the field spans 3-D.
  std::vector<Eigen::Vector3d> subsample = NearStart(fit->subsample, fit->start_minmax);
  if (subsample.size() < static_cast<std::size_t>(2 * fit->n_parameters)) {
    subsample = fit->subsample;
  }
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& m : subsample) mean += m;
  mean /= static_cast<double>(subsample.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& m : subsample) scatter += (m - mean) * (m - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(scatter);
  const double largest = eigen.eigenvalues()[2];
  const double min_ratio = fit->options.min_scatter_ratio;
  if (largest > 0.0 && !(eigen.eigenvalues()[1] >= min_ratio * largest)) {
    // Across two directions only noise: the samples are strung along one line.
    return Status::Undetermined(
        "the samples lie near one line, along " + AxisText(eigen.eigenvectors().col(2)) +
        ": the field hardly changed direction, and no model is determined; turn the device "
        "about all three axes while recording");
  }
  if (!(eigen.eigenvalues()[0] >= min_ratio * largest) || !(largest > 0.0)) {
    return Status::Undetermined(
        "the samples lie near one plane, normal " + AxisText(eigen.eigenvectors().col(0)) +
        ": the device was turned about one axis only, and no model is determined; turn it "
        "about another axis too");
  }
  fit->timer.Stage("plane check");
  return Status::Ok();
}

// The readings the noise scale comes from: distinct ones. A device left resting gives
// thousands of identical samples, whose zero residuals would make the median absolute
// deviation 0 and every moving sample an outlier.
// In the order first seen (only their residuals' median is read).
Status DistinctReadings(const FitInProgress& fit, std::vector<Eigen::Vector3d>* distinct) {
  EqualValueCounts<Eigen::Vector3d> counts(fit.robust_subsample.size());
  for (const Eigen::Vector3d& m : fit.robust_subsample) counts.Add(m);
  distinct->clear();
  distinct->reserve(counts.distinct());
  counts.ForEach([distinct](const Eigen::Vector3d& m, std::size_t) { distinct->push_back(m); });
  if (distinct->size() >= static_cast<std::size_t>(2 * fit.n_parameters)) return Status::Ok();
  return Status::Undetermined("only " + std::to_string(distinct->size()) +
                              " distinct readings: the device did not move; " + Advice(fit));
}

// Stage 2, the fits: from the min/max start on the subsample, with the loss scale from the
// median absolute residual, refitted once with the scale of the robust fit's own residuals.
// Returns the robust standard deviation of the second fit's residuals.
Status RobustFits(const std::vector<Eigen::Vector3d>& distinct, FitInProgress* fit,
                  double* sigma_ut) {
  const EllipsoidFitOptions& options = fit->options;
  const double sigma_floor = 1e-9 * fit->radius;
  std::vector<double> residuals;
  // The first pass only brings theta near the robust optimum, where the second reads its loss
  // scale: kFirstPassSamples of the subsample do (their fit's error is a small fraction of σ,
  // which moves a median of residuals by less still), at a quarter of the cost.
  const std::vector<Eigen::Vector3d> first_pass =
      EvenSubsample(fit->robust_subsample, kFirstPassSamples);
  for (int pass = 0; pass < 2; ++pass) {
    Residuals(distinct, fit->radius, fit->model, options.residual_space, fit->theta,
              options.num_threads, &residuals);
    const double sigma = std::max(RobustSigma(residuals, fit->n_parameters), sigma_floor);
    const std::unique_ptr<ChunkLoss> loss = MakeLoss(options.loss, sigma);
    const SolveResult solved =
        Solve(pass == 0 ? first_pass : fit->robust_subsample, fit->radius, options, loss.get(),
              false, options.max_iterations, &fit->theta, nullptr, SolveTolerance::kScreening);
    fit->iterations += solved.iterations;
    if (!solved.usable) {
      return Status::Undetermined("the robust " + fit->model_name + " fit failed (" +
                                  solved.message + "): " + Advice(*fit));
    }
  }
  fit->timer.Stage("robust fits");
  Residuals(distinct, fit->radius, fit->model, options.residual_space, fit->theta,
            options.num_threads, &residuals);
  *sigma_ut = std::max(RobustSigma(residuals, fit->n_parameters), sigma_floor);
  return Status::Ok();
}

// Stage 2, the rejection: samples beyond outlier_sigmas robust standard deviations of the
// robust fit are outliers and leave the fit; the rule is kept so that others can apply it.
Status RejectOutliers(double sigma_ut, FitInProgress* fit) {
  EllipsoidFit& result = fit->result;
  const std::size_t total = fit->samples.size();
  result.loss_scale_ut = sigma_ut;
  result.outlier_threshold_ut = fit->options.outlier_sigmas * sigma_ut;
  const EllipsoidParameters robust = ToParameters(fit->model, fit->theta);
  result.robust_calibration.offset_ut = fit->theta.head(3);
  result.robust_calibration.soft_iron = SoftIronFromParameters(fit->model, robust.soft_iron);
  result.robust_calibration.radius_ut = fit->radius;
  result.outliers =
      MarkOutliers(fit->samples, fit->radius, fit->model, fit->options.residual_space, robust,
                   result.outlier_threshold_ut, fit->options.num_threads, &result.outlier);
  if (2 * result.outliers > total) {
    return Status::Undetermined(
        std::to_string(result.outliers) + " of " + std::to_string(total) +
        " samples lie far off the robust fit: more outliers than data, so no ellipsoid is "
        "supported by the samples; check the sensor chain and record again");
  }
  if (total - result.outliers < static_cast<std::size_t>(2 * fit->n_parameters)) {
    return Status::Undetermined("only " + std::to_string(total - result.outliers) +
                                " samples are left after rejecting " +
                                std::to_string(result.outliers) + " outliers: " + Advice(*fit));
  }
  return Status::Ok();
}

// Stage 2: with a robust loss, the robust fits and the outliers they show; without one,
// nothing is an outlier.
Status RobustStage(FitInProgress* fit) {
  if (fit->options.loss == RobustLoss::kNone) return Status::Ok();
  fit->robust_subsample = ScatteredSubsample(fit->samples, fit->options.robust_samples);
  std::vector<Eigen::Vector3d> distinct;
  Status status = DistinctReadings(*fit, &distinct);
  double sigma_ut = 0.0;
  if (status.ok()) status = RobustFits(distinct, fit, &sigma_ut);
  if (status.ok()) status = RejectOutliers(sigma_ut, fit);
  return status;
}

// Stage 3, the warm start beyond warm_start_samples: least squares iterated to the end on an
// even subsample of warm_samples of the samples used.
void WarmStart(std::size_t warm_samples, FitInProgress* fit) {
  const std::vector<Eigen::Vector3d>& samples = fit->samples;
  std::vector<Eigen::Vector3d> used_subsample;
  used_subsample.reserve(warm_samples + 1);
  const double stride = static_cast<double>(samples.size()) / warm_samples;
  for (double x = 0.0; x < samples.size(); x += stride) {
    const std::size_t i = static_cast<std::size_t>(x);
    if (!fit->result.outlier[i]) used_subsample.push_back(samples[i]);
  }
  fit->iterations += Solve(used_subsample, fit->radius, fit->options, nullptr, false,
                           fit->options.max_iterations, &fit->theta)
                         .iterations;
}

// Stage 3, the Newton steps: Gauss–Newton steps from the warm start (or the robust fit) over all
// samples used, at most kMaxNewtonSteps; linearised where each lands, the Newton decrement
// gᵀH⁻¹g left there, in units of σ̂², is the distance to the optimum in standard errors squared.
// Below kMaxNewtonDecrement it is under 1 % of a standard error, and the last step is the answer,
// with the cost, JᵀJ and covariance where it landed; fit->solved.converged says whether it was.
// A step that raises the cost ends them unconverged, theta where it was.
void NewtonSteps(std::size_t used_count, FitInProgress* fit) {
  // Without covariance until the answer is known: only the last linearisation needs one.
  SolveResult at =
      Linearize(fit->samples, fit->radius, fit->options, fit->theta, false, &fit->result.outlier);
  for (int k = 0; k <= kMaxNewtonSteps && at.usable; ++k) {
    const double sigma2 = 2.0 * at.cost / (used_count - fit->n_parameters);
    const double decrement = at.gradient.dot(at.information.ldlt().solve(at.gradient)) / sigma2;
    VLOG(1) << "Newton decrement after " << k << " steps: " << decrement << " σ²";
    if (!std::isfinite(decrement)) break;
    if (decrement < kMaxNewtonDecrement) {
      // A covariance refused (J near singular) leaves it to Levenberg–Marquardt, as before.
      at.converged = AddCovariance(&at);
      break;
    }
    Vector step;
    if (k == kMaxNewtonSteps || !NewtonStep(at, &step)) break;
    Vector theta = fit->theta + step;
    MakePositiveDefinite(fit->model, &theta);
    SolveResult landed =
        Linearize(fit->samples, fit->radius, fit->options, theta, false, &fit->result.outlier);
    if (!landed.usable || !(landed.cost <= at.cost)) break;
    fit->theta = theta;
    fit->iterations += 1;
    at = std::move(landed);
  }
  fit->result.one_step = at.converged;
  fit->solved = std::move(at);
}

// Stage 3 without the one step: Levenberg–Marquardt over all samples used, to the end; once
// more from the positive-definite form of S when it ended with an indefinite one.
void LevenbergMarquardt(FitInProgress* fit) {
  const EllipsoidFitOptions& options = fit->options;
  fit->solved = Solve(fit->samples, fit->radius, options, nullptr, true, options.max_iterations,
                      &fit->theta, &fit->result.outlier);
  fit->iterations += fit->solved.iterations;
  if (fit->solved.usable && MakePositiveDefinite(fit->model, &fit->theta)) {
    fit->solved = Solve(fit->samples, fit->radius, options, nullptr, true, options.max_iterations,
                        &fit->theta, &fit->result.outlier);
    fit->iterations += fit->solved.iterations;
  }
}

// Stage 3: plain least squares on the samples used, with covariance. Beyond the warm-start size
// the subsample's least-squares solution is √N-consistent, and one Gauss–Newton step from it
// over all samples is as efficient as iterating to the end (Le Cam's one-step estimator); within
// it the robust fit is as near, and one or two steps from it reach the optimum.
Status LeastSquaresOrOneStep(FitInProgress* fit) {
  // The Newton decrement the one step leaves grows about as (N / subsample)²; at a ratio of 64
  // it is near 1e-5 σ², far below what matters.
  const std::size_t warm_samples =
      std::max(fit->options.warm_start_samples, fit->samples.size() / kOneStepRatio);
  const std::size_t used_count = fit->samples.size() - fit->result.outliers;
  const bool warm_start = used_count > warm_samples;
  if (warm_start) WarmStart(warm_samples, fit);
  fit->timer.Stage("outliers and least squares warm start");
  // Within the warm-start size the robust fit is the start of the one step: a fit to the same
  // inliers (or a subsample of them) with a loss that is least squares near zero, a small
  // fraction of a standard error from the least-squares optimum, where one step lands within
  // the Newton decrement's bound (Levenberg–Marquardt took 3 or 4 Jacobians to see it had
  // converged). Without a robust stage theta is still the min/max start: no step from there.
  const bool one_step = warm_start || fit->options.loss != RobustLoss::kNone;
  if (one_step) NewtonSteps(used_count, fit);
  // No robust fit to step from, or the step left too large a Newton decrement:
  // Levenberg–Marquardt to the end.
  if (!one_step || !fit->solved.usable || !fit->solved.converged) LevenbergMarquardt(fit);
  if (!fit->solved.usable || !fit->theta.allFinite()) {
    return Status::Undetermined("the " + fit->model_name + " fit failed (" + fit->solved.message +
                                "): " + Advice(*fit));
  }
  fit->timer.Stage("final least squares with covariance");
  EllipsoidFit& result = fit->result;
  result.iterations = fit->iterations;
  result.used = used_count;
  result.rss = 2.0 * fit->solved.cost;
  result.sigma_ut = std::sqrt(result.rss / (result.used - fit->n_parameters));
  result.converged = fit->solved.converged;
  return Status::Ok();
}

// Stage 4: whether the data determine the model: a well-conditioned Jacobian, a converged fit,
// a regular covariance (JᵀJ)⁻¹·σ̂², and directions known to max_direction_uncertainty_deg.
Status Determinacy(FitInProgress* fit) {
  const EllipsoidFitOptions& options = fit->options;
  const std::string& name = fit->model_name;
  EllipsoidFit& result = fit->result;
  result.conditioning = Conditioning(fit->solved.information);
  if (!(result.conditioning >= options.min_conditioning)) {
    char buffer[64];
    std::snprintf(buffer, sizeof(buffer), "%.2g", result.conditioning);
    return Status::Undetermined(
        "the samples do not determine the " + name + " model (conditioning " + buffer + ", needs " +
        std::to_string(options.min_conditioning).substr(0, 6) +
        "): they lie near a plane, a single circle or a small cap; " + Advice(*fit));
  }
  if (!result.converged) {
    return Status::Undetermined("the " + name + " fit did not converge (" + fit->solved.message +
                                ")");
  }
  if (!fit->solved.covariance_ok) {
    return Status::Undetermined("the " + name +
                                " fit's covariance is singular: the data do not determine it; " +
                                Advice(*fit));
  }
  result.parameters = fit->theta;
  result.covariance = fit->solved.covariance * (result.sigma_ut * result.sigma_ut);
  result.direction_uncertainty =
      DirectionUncertainty(fit->model, fit->theta, fit->radius, result.covariance);
  if (!(result.direction_uncertainty.max_deg <= options.max_direction_uncertainty_deg)) {
    char buffer[160];
    std::snprintf(buffer, sizeof(buffer),
                  "the data determine the %s model's directions only to ±%.2g° (1σ, worst "
                  "direction; the limit is %.2g°): ",
                  name.c_str(), result.direction_uncertainty.max_deg,
                  options.max_direction_uncertainty_deg);
    return Status::Undetermined(buffer + std::string("record more samples over more orientations") +
                                (options.suggest_auto_model ? ", or use --model=auto" : ""));
  }
  return Status::Ok();
}

// The factor c of the radius convention (ellipsoid_fit.h) and its gradient ∂c/∂θ: field_ut over
// the fitted radius, or (det S)^(−1/3) for det S = 1.
Status RadiusFactor(const FitInProgress& fit, const Eigen::Matrix3d& S, double* c,
                    Eigen::RowVectorXd* dc) {
  *dc = Eigen::RowVectorXd::Zero(fit.n_parameters);
  if (fit.options.field_ut > 0.0) {
    *c = fit.options.field_ut / fit.radius;
    return Status::Ok();
  }
  const double det = S.determinant();
  if (!(det > 0.0)) {
    return Status::Undetermined("the fitted soft-iron matrix is singular: " + Advice(fit));
  }
  *c = std::cbrt(1.0 / det);
  // ∂det/∂s_j = det·tr(S⁻¹E_j), so ∂c/∂s_j = −c/3·tr(S⁻¹E_j).
  const Eigen::Matrix3d S_inverse = S.inverse();
  for (int j = 0; j < SoftIronParameterCount(fit.model); ++j) {
    (*dc)[3 + j] = -*c / 3.0 * (S_inverse * SoftIronBasis(fit.model, j)).trace();
  }
  return Status::Ok();
}

// Stage 5: the radius convention, with the covariance carried through its Jacobian.
Status RadiusConvention(FitInProgress* fit) {
  const EllipsoidModel model = fit->model;
  const int n = fit->n_parameters;
  const double field_ut = fit->options.field_ut;
  const Vector& theta = fit->theta;
  EllipsoidFit& result = fit->result;
  const EllipsoidParameters p = ToParameters(model, theta);
  const Eigen::Matrix3d S = SoftIronFromParameters(model, p.soft_iron);
  const int k = SoftIronParameterCount(model);
  double c = 0.0;
  Eigen::RowVectorXd dc;  // ∂c/∂θ
  const Status status = RadiusFactor(*fit, S, &c, &dc);
  if (!status.ok()) return status;
  // Output parameters: b, c·s, c·radius.
  Eigen::MatrixXd T = Eigen::MatrixXd::Zero(n + 1, n);
  T.topLeftCorner(3, 3).setIdentity();
  for (int j = 0; j < k; ++j) {
    T.row(3 + j) = theta[3 + j] * dc;
    T(3 + j, 3 + j) += c;
  }
  T.row(n) = fit->radius * dc;
  const Eigen::MatrixXd output_covariance = T * result.covariance * T.transpose();
  result.calibration.offset_ut = theta.head(3);
  result.calibration.soft_iron = c * S;
  result.calibration.radius_ut = field_ut > 0.0 ? field_ut : c * fit->radius;
  for (int i = 0; i < 3; ++i) result.offset_stddev_ut[i] = std::sqrt(output_covariance(i, i));
  double s_stddev[6];
  for (int j = 0; j < k; ++j) s_stddev[j] = std::sqrt(output_covariance(3 + j, 3 + j));
  result.soft_iron_stddev = SoftIronFromParameters(model, s_stddev);
  // With det S = 1 the sphere model's S is exactly I.
  if (model == EllipsoidModel::kSphere && field_ut == 0.0) result.soft_iron_stddev.setZero();
  result.radius_stddev_ut = field_ut > 0.0 ? 0.0 : std::sqrt(output_covariance(n, n));
  return Status::Ok();
}

// Stage 6: whatever happened inside Ceres and Eigen, a calibration with a NaN, an infinity or a
// soft iron that is not positive definite is never handed out as one.
Status Finiteness(FitInProgress* fit) {
  const EllipsoidFit& result = fit->result;
  const Calibration& out = result.calibration;
  if (!out.offset_ut.allFinite() || !out.soft_iron.allFinite() || !std::isfinite(out.radius_ut) ||
      !(out.radius_ut > 0.0) || !result.offset_stddev_ut.allFinite() ||
      !result.soft_iron_stddev.allFinite() || !std::isfinite(result.radius_stddev_ut) ||
      !std::isfinite(result.sigma_ut)) {
    return Status::Undetermined(
        "the " + fit->model_name +
        " fit produced a value that is not a finite number: " + Advice(*fit));
  }
  if (!IsPositiveDefinite(out.soft_iron)) {
    return Status::Undetermined(
        "the " + fit->model_name +
        " fit's soft-iron matrix is not positive definite: " + Advice(*fit));
  }
  return Status::Ok();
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

Status EllipsoidFitOptions::Check() const {
  if (!(field_ut >= 0.0) || !std::isfinite(field_ut)) {
    return Status::BadInput("--field_ut must be a positive field in µT");
  }
  if (!(outlier_sigmas > 0.0)) return Status::BadInput("the outlier threshold must be positive");
  CHECK_GT(warm_start_samples, 0u);
  CHECK_GT(robust_samples, 0u);
  CHECK_GT(block_samples, 0u);
  CHECK_GT(num_threads, 0);
  CHECK_GT(max_iterations, 0);
  return Status::Ok();
}

Status FitEllipsoid(const std::vector<Eigen::Vector3d>& samples_ut, const MinMaxCalibration& start,
                    const EllipsoidFitOptions& options, EllipsoidFit* fit) {
  Status status = options.Check();
  if (status.ok()) status = CheckEnoughSamples(samples_ut.size(), options.model);
  if (!status.ok()) return status;
  FitInProgress in_progress(samples_ut, start, options);
  for (Status (*stage)(FitInProgress*) : {PlaneCheck, RobustStage, LeastSquaresOrOneStep,
                                          Determinacy, RadiusConvention, Finiteness}) {
    status = stage(&in_progress);
    if (!status.ok()) return status;
  }
  *fit = std::move(in_progress.result);
  return Status::Ok();
}

}  // namespace ironfit
