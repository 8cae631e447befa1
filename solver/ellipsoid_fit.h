// The full ellipsoid fit: hard-iron offset b and symmetric positive-definite soft iron S such
// that S·(m − b) lies on a sphere, by Ceres Levenberg–Marquardt from the min/max start
// (docs/method.md). FitEllipsoid runs these stages of ellipsoid_fit.cc in order; each is there
// for a reason, and the first that fails ends the fit with kUndetermined and what to do.
// Before them, options.Check() and CheckEnoughSamples (twice as many samples as parameters).
//  1. PlaneCheck: samples near one plane or one line leave every model free across it; said
//     before a fit wanders along that freedom. On the samples of an even subsample of
//     warm_start_samples that lie near the start (NearStart, robust_start.h).
//  2. RobustStage: on a scattered subsample of robust_samples, so that the iterations over a
//  million samples are only
//     the last one or two: a robust loss (Cauchy or Huber), its scale from the median absolute
//     residual of the distinct readings, refitted once with the scale of the robust fit's own
//     residuals (RobustFits); then samples beyond outlier_sigmas robust standard deviations
//     are outliers and leave the fit (RejectOutliers).
//  3. LeastSquaresOrOneStep: plain least squares on the remaining samples, the efficient
//     estimate under Gaussian noise, with the covariance (JᵀJ)⁻¹·σ̂² from Ceres and
//     σ̂² = RSS/(N − p). Beyond the warm-start size, iterated to the end on a subsample of
//     max(warm_start_samples, N/64) (WarmStart) and finished by one Gauss–Newton step over all
//     samples (Le Cam's one-step estimator); within it, from the robust fit. NewtonSteps takes
//     up to 3 steps, until the Newton decrement left is below 1e-4 σ̂² (one or two on every
//     bundled recording); otherwise, and without a robust stage, Levenberg–Marquardt over all
//     samples.
//  4. Determinacy: the checks that the data determine the model (conditioning, convergence,
//     a regular covariance, the direction uncertainty).
//  5. RadiusConvention: below, with the covariance carried through its Jacobian.
//  6. Finiteness: no NaN, infinity or indefinite soft iron is handed out as a calibration.
//
// Radius: with field_ut given, radius_ut = field_ut and S carries the scale. Otherwise S is
// normalised to det S = 1 (as MATLAB's magcal does), so S is a pure shape and radius_ut is the
// field in the sensor's own µT scale (the geometric mean of the ellipsoid's semi-axes).
#ifndef IRONFIT_SOLVER_ELLIPSOID_FIT_H_
#define IRONFIT_SOLVER_ELLIPSOID_FIT_H_

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "common/parallel_for.h"
#include "common/status.h"
#include "solver/calibration.h"
#include "solver/ellipsoid_cost.h"
#include "solver/ellipsoid_model.h"
#include "solver/minmax.h"
#include "solver/robust_loss.h"
#include "solver/sphere_directions.h"

namespace ironfit {

struct EllipsoidFitOptions {
  EllipsoidModel model = EllipsoidModel::kFull;
  RobustLoss loss = RobustLoss::kCauchy;
  ResidualSpace residual_space = ResidualSpace::kMeasurement;
  double field_ut = 0.0;        // 0: estimate the radius (det S = 1).
  double outlier_sigmas = 5.0;  // Rejection threshold in robust standard deviations.
  std::size_t warm_start_samples = 10000;
  // The robust stage's solves: a subsample of at most this many, scattered over the file
  // (RobustStage). They only find the noise scale and the outliers, which a thousand samples
  // do as well as ten thousand; the least squares after them use every sample.
  std::size_t robust_samples = 1000;
  std::size_t block_samples = 2048;     // Samples per Ceres residual block.
  int num_threads = ParallelThreads();  // The process-wide setting (--threads).
  int max_iterations = 200;
  // The smallest singular value of the Jacobian with unit-norm columns below which the model
  // is not determined by the data (see ellipsoid_fit.cc for how it was chosen).
  double min_conditioning = 1e-3;
  // Samples whose scatter matrix has its smallest eigenvalue below this share of its largest
  // lie near one plane: (σ/R)² ≈ 1e-4 for a plane with 0.3 µT noise at 48 µT, 0.005 for a ±5°
  // band, 1/4..1 for the whole sphere under soft iron of axis ratio up to 2.
  double min_scatter_ratio = 1e-3;
  // Above this 1σ direction uncertainty (max over the sphere, degrees) the data do not
  // determine the calibration well enough to use it.
  double max_direction_uncertainty_deg = 2.0;
  // Whether a failure may advise --model=auto: not when the user gave it (FitAutoModel).
  bool suggest_auto_model = true;

  Status Check() const;
};

struct EllipsoidFit {
  EllipsoidModel model = EllipsoidModel::kFull;
  RobustLoss loss = RobustLoss::kCauchy;
  ResidualSpace residual_space = ResidualSpace::kMeasurement;
  Calibration calibration;  // In the radius convention above.
  Eigen::Vector3d offset_stddev_ut = Eigen::Vector3d::Zero();
  Eigen::Matrix3d soft_iron_stddev = Eigen::Matrix3d::Zero();  // Per entry; 0 where fixed.
  double radius_stddev_ut = 0.0;                               // 0 when field_ut was given.
  // The fitted residual's estimated standard deviation, sqrt(RSS / (N − p)), in µT (of the
  // measured field for measurement-space residuals).
  double sigma_ut = 0.0;
  double rss = 0.0;            // Sum of squared fitted residuals over the samples used.
  double loss_scale_ut = 0.0;  // The robust standard deviation; 0 without a robust loss.
  std::size_t used = 0;
  std::size_t outliers = 0;
  std::vector<uint8_t> outlier;  // Per input sample: 1 if rejected.
  // The rule that made them outliers, so that other samples (or a later `ironfit apply`) are
  // judged the same way: a residual in residual_space under robust_calibration (the robust
  // fit, at internal_radius_ut) beyond outlier_threshold_ut, or undefined (OutliersByRule).
  // Without a robust loss the threshold is infinite: nothing is an outlier.
  Calibration robust_calibration;
  double outlier_threshold_ut = std::numeric_limits<double>::infinity();
  bool converged = false;
  int iterations = 0;
  // Finished by Gauss–Newton steps over all samples (NewtonSteps), not Levenberg–Marquardt.
  bool one_step = false;
  // Smallest singular value of the column-normalised Jacobian, 0..1 (1: orthogonal columns).
  double conditioning = 0.0;
  // What the fit's own uncertainty leaves in the calibrated direction (1σ, over the sphere).
  DirectionDifference direction_uncertainty;
  // Internal parameters [b, s] at fixed radius internal_radius_ut, and their covariance.
  Eigen::VectorXd parameters;
  Eigen::MatrixXd covariance;
  double internal_radius_ut = 0.0;
};

// 1 for each sample that the rule of a fit (EllipsoidFit::robust_calibration and
// outlier_threshold_ut) makes an outlier; returns how many.
std::size_t OutliersByRule(const std::vector<Eigen::Vector3d>& samples_ut,
                           const Calibration& robust_calibration, ResidualSpace space,
                           double threshold_ut, int threads, std::vector<uint8_t>* outlier);

// Fits options.model to the samples, starting from a min/max calibration: their robust start
// (robust_start.h) in CalibrateImu; the classic min/max of clean samples works as well.
// kUndetermined with the reason and what to do when the data cannot determine the model.
Status FitEllipsoid(const std::vector<Eigen::Vector3d>& samples_ut, const MinMaxCalibration& start,
                    const EllipsoidFitOptions& options, EllipsoidFit* fit);

}  // namespace ironfit

#endif  // IRONFIT_SOLVER_ELLIPSOID_FIT_H_
