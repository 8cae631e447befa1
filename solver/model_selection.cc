#include "solver/model_selection.h"

#include <cmath>
#include <cstdio>

namespace ironfit {

// The χ² survival function in closed form for whole k, since none of the project's libraries
// offers the incomplete gamma function: for even k a Poisson sum, for odd k erfc plus the
// half-integer terms.
double ChiSquareSurvival(double x, int k) {
  if (!(x > 0.0)) return 1.0;
  const double h = x / 2.0;
  double sum = 0.0;
  if (k % 2 == 0) {
    double term = 1.0;
    for (int i = 0; i < k / 2; ++i) {
      if (i > 0) term *= h / i;
      sum += term;
    }
    return std::min(1.0, std::exp(-h) * sum);
  }
  // Q(k/2, h) = erfc(√h) + e^(−h) Σ_{i=1}^{(k−1)/2} h^(i−1/2) / Γ(i + 1/2)
  double term = std::sqrt(h) / std::tgamma(1.5);
  for (int i = 1; i <= (k - 1) / 2; ++i) {
    if (i > 1) term *= h / (i - 0.5);
    sum += term;
  }
  return std::min(1.0, std::erfc(std::sqrt(h)) + std::exp(-h) * sum);
}

namespace {

// One candidate per model, none yet determined.
ModelSelection EmptySelection(const EllipsoidModel (&models)[3]) {
  ModelSelection selection;
  for (EllipsoidModel model : models) {
    ModelCandidate candidate;
    candidate.model = model;
    selection.candidates.push_back(candidate);
  }
  return selection;
}

}  // namespace

Status FitAutoModel(const std::vector<Eigen::Vector3d>& samples_ut, const MinMaxCalibration& start,
                    const EllipsoidFitOptions& options, EllipsoidFit* fit,
                    ModelSelection* selection) {
  const EllipsoidModel models[3] = {EllipsoidModel::kSphere, EllipsoidModel::kDiagonal,
                                    EllipsoidModel::kFull};
  *selection = EmptySelection(models);

  // The richest determined model, robustly: its inliers are the common sample set.
  EllipsoidFit reference;
  Status status;
  int reference_index = -1;
  for (int i = 2; i >= 0; --i) {
    EllipsoidFitOptions reference_options = options;
    reference_options.model = models[i];
    reference_options.suggest_auto_model = false;  // The user gave --model=auto.
    status = FitEllipsoid(samples_ut, start, reference_options, &reference);
    if (status.ok()) {
      reference_index = i;
      break;
    }
    selection->candidates[i].reason = status.message();
    if (status.code() != Status::Code::kUndetermined) return status;
  }
  if (reference_index < 0) return status;
  selection->reference = models[reference_index];
  ModelCandidate& rich = selection->candidates[reference_index];
  rich.determined = true;
  rich.rss = reference.rss;

  std::vector<Eigen::Vector3d> inliers;
  inliers.reserve(reference.used);
  for (std::size_t i = 0; i < samples_ut.size(); ++i) {
    if (!reference.outlier[i]) inliers.push_back(samples_ut[i]);
  }
  const double sigma2 = reference.sigma_ut * reference.sigma_ut;
  EllipsoidFitOptions plain = options;
  plain.loss = RobustLoss::kNone;
  plain.suggest_auto_model = false;

  selection->chosen = models[reference_index];
  EllipsoidFit chosen_fit = reference;
  for (int i = 0; i < reference_index; ++i) {
    ModelCandidate& candidate = selection->candidates[i];
    plain.model = models[i];
    EllipsoidFit simple;
    const Status simple_status = FitEllipsoid(inliers, start, plain, &simple);
    if (!simple_status.ok()) {
      candidate.reason = simple_status.message();
      continue;
    }
    candidate.determined = true;
    candidate.rss = simple.rss;
    const int extra = ParameterCount(models[reference_index]) - ParameterCount(models[i]);
    candidate.p_value = ChiSquareSurvival((simple.rss - reference.rss) / sigma2, extra);
    char text[160];
    std::snprintf(text, sizeof(text), "%s against %s: p = %.3g with %d degrees of freedom",
                  EllipsoidModelName(models[i]).c_str(),
                  EllipsoidModelName(models[reference_index]).c_str(), candidate.p_value, extra);
    candidate.reason = text;
    if (candidate.p_value >= kRejectPValue) {
      selection->chosen = models[i];
      chosen_fit = simple;
      chosen_fit.outlier = reference.outlier;
      chosen_fit.outliers = reference.outliers;
      chosen_fit.loss_scale_ut = reference.loss_scale_ut;
      chosen_fit.loss = reference.loss;
      // And the rule that made them outliers, so that `apply` marks the same samples.
      chosen_fit.robust_calibration = reference.robust_calibration;
      chosen_fit.outlier_threshold_ut = reference.outlier_threshold_ut;
      chosen_fit.residual_space = reference.residual_space;
      break;
    }
  }
  *fit = std::move(chosen_fit);
  return Status::Ok();
}

}  // namespace ironfit
