// The Ceres problems behind FitEllipsoid (internal to the solver): Levenberg–Marquardt over
// blocks of samples, and the linearisation over all of them for a Gauss–Newton step, with the
// information matrix and the covariance.
#ifndef IRONFIT_SOLVER_ELLIPSOID_SOLVE_H_
#define IRONFIT_SOLVER_ELLIPSOID_SOLVE_H_

#include <ceres/loss_function.h>

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "solver/ellipsoid_fit.h"

namespace ironfit {

// The parameter blocks Ceres optimises: offset and soft iron, at a fixed radius.
struct EllipsoidParameters {
  double offset[3];
  double soft_iron[6];
};
EllipsoidParameters ToParameters(EllipsoidModel model, const Eigen::VectorXd& theta);
Eigen::VectorXd FromParameters(EllipsoidModel model, const EllipsoidParameters& p);

struct SolveResult {
  bool usable = false;
  bool converged = false;
  int iterations = 0;
  double cost = 0.0;            // ½ Σ ρ(r²) at the returned parameters.
  Eigen::MatrixXd information;  // JᵀJ (with covariance or from Linearize).
  Eigen::VectorXd gradient;     // Jᵀf (with covariance or from Linearize).
  Eigen::MatrixXd covariance;   // (JᵀJ)⁻¹ (only with covariance).
  bool covariance_ok = false;
  // The compressed J itself, kept by Linearize without covariance for AddCovariance.
  Eigen::MatrixXd jacobian;
  std::string message;
};

// How far a solve iterates. kOptimum: to tolerances far below any sensor's noise
// (TightSilentSolverOptions), for every result a user reads. kScreening: until the cost and the
// parameters change by less than kScreeningTolerance (relative), for the robust stage, whose
// result only sorts samples into outliers and not at five noise σ and sets a loss scale: a
// millionth of the parameters moves no sample across that threshold, and the last iterations
// to 1e-12 were most of a 2,000-sample fit's time.
enum class SolveTolerance { kOptimum, kScreening };
constexpr double kScreeningTolerance = 1e-6;

// Levenberg–Marquardt over the samples from theta (updated in place), for at most
// max_iterations iterations; with_covariance adds JᵀJ, Jᵀf and (JᵀJ)⁻¹ at the solution.
// Samples flagged in excluded (when given) take no part.
SolveResult Solve(const std::vector<Eigen::Vector3d>& samples, double radius,
                  const EllipsoidFitOptions& options, const ceres::LossFunction* loss,
                  bool with_covariance, int max_iterations, Eigen::VectorXd* theta,
                  const std::vector<uint8_t>* excluded = nullptr,
                  SolveTolerance tolerance = SolveTolerance::kOptimum);

// Plain least squares linearised at theta, in one pass over the samples: cost ½|f|², g = Jᵀf,
// H = JᵀJ, and with with_covariance H⁻¹. A Gauss–Newton step is then −H⁻¹g
// (NewtonStep) and gᵀH⁻¹g its Newton decrement; usable is false when the cost is not finite.
// Half the passes of a Ceres iteration, which evaluates the Jacobian before and after its step
// and the cost at the candidate.
SolveResult Linearize(const std::vector<Eigen::Vector3d>& samples, double radius,
                      const EllipsoidFitOptions& options, const Eigen::VectorXd& theta,
                      bool with_covariance, const std::vector<uint8_t>* excluded);

// −H⁻¹g of a linearisation; false when H is singular or the step not finite.
bool NewtonStep(const SolveResult& linearized, Eigen::VectorXd* step);

// H⁻¹ of a linearisation made without covariance, from the J it kept: for the one that turned
// out to be the answer, so that the others need no decomposition. Returns covariance_ok.
bool AddCovariance(SolveResult* linearized);

}  // namespace ironfit

#endif  // IRONFIT_SOLVER_ELLIPSOID_SOLVE_H_
