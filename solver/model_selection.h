// --model=auto: the simplest model that the data do not reject.
//
// The richest model the data determine (full, else diagonal, else sphere) is fitted robustly;
// its inliers are then fitted by every simpler model. A simpler model is rejected when the
// likelihood-ratio statistic (RSS_simple − RSS_rich) / σ̂²_rich, which is χ² with the difference
// in parameter count as degrees of freedom when the simpler model is true, has a p-value
// below kRejectPValue. The chosen model is the simplest one not rejected.
#ifndef IRONFIT_SOLVER_MODEL_SELECTION_H_
#define IRONFIT_SOLVER_MODEL_SELECTION_H_

#include <string>
#include <vector>

#include "solver/ellipsoid_fit.h"

namespace ironfit {

inline constexpr double kRejectPValue = 1e-3;

struct ModelCandidate {
  EllipsoidModel model = EllipsoidModel::kFull;
  bool determined = false;
  std::string reason;    // Why not determined, or why rejected.
  double rss = 0.0;      // On the common inliers.
  double p_value = 1.0;  // Against the richest determined model.
};

struct ModelSelection {
  EllipsoidModel chosen = EllipsoidModel::kFull;
  EllipsoidModel reference = EllipsoidModel::kFull;
  std::vector<ModelCandidate> candidates;  // sphere, diagonal, full.
};

// P(X ≥ x) for X ~ χ² with k degrees of freedom.
double ChiSquareSurvival(double x, int k);

// options.model is ignored. On success fit is the chosen model's fit, with the outliers of the
// reference fit.
Status FitAutoModel(const std::vector<Eigen::Vector3d>& samples_ut, const MinMaxCalibration& start,
                    const EllipsoidFitOptions& options, EllipsoidFit* fit,
                    ModelSelection* selection);

}  // namespace ironfit

#endif  // IRONFIT_SOLVER_MODEL_SELECTION_H_
