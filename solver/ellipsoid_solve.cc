#include "solver/ellipsoid_solve.h"

#include <ceres/ceres.h>
#include <glog/logging.h>

#include <Eigen/Cholesky>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

#include "solver/ellipsoid_cost.h"
#include "solver/solver_options.h"

namespace ironfit {
namespace {

// One residual block per options.block_samples samples (ellipsoid_cost.h), on the parameter
// blocks of p, which must outlive the problem.
void AddSampleBlocks(const std::vector<Eigen::Vector3d>& samples, double radius,
                     const EllipsoidFitOptions& options, const ceres::LossFunction* loss,
                     const std::vector<uint8_t>* excluded, EllipsoidParameters* p,
                     ceres::Problem* problem) {
  for (std::size_t begin = 0; begin < samples.size(); begin += options.block_samples) {
    const std::size_t count = std::min(options.block_samples, samples.size() - begin);
    const uint8_t* excluded_begin =
        excluded != nullptr && !excluded->empty() ? excluded->data() + begin : nullptr;
    problem->AddResidualBlock(
        new EllipsoidBlockCost(samples.data() + begin, count, radius, options.model,
                               options.residual_space, loss, excluded_begin),
        nullptr, p->offset, p->soft_iron);
  }
}

// Ceres evaluates residual blocks in parallel, one at a time per thread: more threads than
// blocks only start threads that wait (2,000 samples are one block), and each Solve starts its
// pool anew, a fixed cost that was a fifth of a small fit's time.
int ThreadsFor(std::size_t samples, const EllipsoidFitOptions& options) {
  const std::size_t blocks = (samples + options.block_samples - 1) / options.block_samples;
  return static_cast<int>(std::max<std::size_t>(
      1, std::min<std::size_t>(static_cast<std::size_t>(options.num_threads), blocks)));
}

ceres::Problem::Options ProblemOptions() {
  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  return problem_options;
}

// (JᵀJ)⁻¹ = V·Σ⁻²·Vᵀ from the SVD of J, as Ceres' dense-SVD covariance computes it, and refused
// where it refuses it: a singular value below √1e-14 of the largest (ceres/covariance.h,
// min_reciprocal_condition_number). Not ceres::Covariance itself: it builds J from the blocks
// once more for the same decomposition, which was a twelfth of a 200-sample calibration. (The
// eigen-decomposition of JᵀJ, cheaper still, would square J's condition number.)
bool InvertInformation(const Eigen::MatrixXd& jacobian, Eigen::MatrixXd* covariance) {
  constexpr double kMinReciprocalCondition = 1e-14;
  if (!jacobian.allFinite() || jacobian.rows() < jacobian.cols()) return false;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(jacobian, Eigen::ComputeThinV);
  const Eigen::VectorXd& sigma = svd.singularValues();  // Descending.
  const double smallest = sigma[sigma.size() - 1];
  if (!(smallest > 0.0) || !(smallest >= std::sqrt(kMinReciprocalCondition) * sigma[0])) {
    return false;
  }
  *covariance = svd.matrixV() * sigma.array().square().inverse().matrix().asDiagonal() *
                svd.matrixV().transpose();
  return true;
}

// JᵀJ and Jᵀf at the problem's parameters, from the compressed Jacobian: exactly the per-sample
// problem's (ellipsoid_cost.h), in one pass over the samples; and with with_covariance (JᵀJ)⁻¹ from
// InvertInformation. Returns the cost ½|f|².
double AddInformation(std::size_t samples, const EllipsoidFitOptions& options, bool with_covariance,
                      ceres::Problem* problem, SolveResult* result) {
  double cost = 0.0;
  ceres::CRSMatrix crs;
  std::vector<double> gradient;
  ceres::Problem::EvaluateOptions evaluate_options;
  evaluate_options.num_threads = ThreadsFor(samples, options);
  problem->Evaluate(evaluate_options, &cost, nullptr, &gradient, &crs);
  result->gradient = Eigen::Map<const Eigen::VectorXd>(gradient.data(), gradient.size());
  Eigen::MatrixXd jacobian = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int row = 0; row < crs.num_rows; ++row) {
    for (int k = crs.rows[row]; k < crs.rows[row + 1]; ++k)
      jacobian(row, crs.cols[k]) = crs.values[k];
  }
  result->information = jacobian.transpose() * jacobian;
  if (!with_covariance) {
    result->jacobian = std::move(jacobian);
    return cost;
  }
  result->covariance_ok = InvertInformation(jacobian, &result->covariance);
  return cost;
}

}  // namespace

EllipsoidParameters ToParameters(EllipsoidModel model, const Eigen::VectorXd& theta) {
  EllipsoidParameters p{};
  for (int i = 0; i < 3; ++i) p.offset[i] = theta[i];
  for (int j = 0; j < SoftIronParameterCount(model); ++j) p.soft_iron[j] = theta[3 + j];
  return p;
}

Eigen::VectorXd FromParameters(EllipsoidModel model, const EllipsoidParameters& p) {
  Eigen::VectorXd theta(ParameterCount(model));
  for (int i = 0; i < 3; ++i) theta[i] = p.offset[i];
  for (int j = 0; j < SoftIronParameterCount(model); ++j) theta[3 + j] = p.soft_iron[j];
  return theta;
}

SolveResult Solve(const std::vector<Eigen::Vector3d>& samples, double radius,
                  const EllipsoidFitOptions& options, const ceres::LossFunction* loss,
                  bool with_covariance, int max_iterations, Eigen::VectorXd* theta,
                  const std::vector<uint8_t>* excluded, SolveTolerance tolerance) {
  EllipsoidParameters p = ToParameters(options.model, *theta);
  ceres::Problem problem(ProblemOptions());
  AddSampleBlocks(samples, radius, options, loss, excluded, &p, &problem);
  ceres::Solver::Options solver_options =
      TightSilentSolverOptions(max_iterations, ThreadsFor(samples.size(), options));
  if (tolerance == SolveTolerance::kScreening) {
    solver_options.function_tolerance = kScreeningTolerance;
    solver_options.parameter_tolerance = kScreeningTolerance;
    // The robust stage's steps on the normal equations: a 9 × 9 Cholesky per step costs a
    // fraction of dense QR of every block's rows (which are already the Cholesky factors of
    // their JᵀJ, ellipsoid_cost.h). The solves whose results are read keep dense QR, which
    // still solves a damped step where a near-singular JᵀJ (a plane, a cap) defeats Cholesky.
    solver_options.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  }
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);

  VLOG(1) << "solve over " << samples.size() << " samples: " << summary.iterations.size() - 1
          << " iterations, " << summary.num_residual_evaluations << " cost and "
          << summary.num_jacobian_evaluations << " Jacobian evaluations, "
          << summary.total_time_in_seconds << " s";
  VLOG(2) << summary.FullReport();
  SolveResult result;
  result.iterations = std::max(0, static_cast<int>(summary.iterations.size()) - 1);
  result.converged = summary.termination_type == ceres::CONVERGENCE;
  result.usable = summary.IsSolutionUsable();
  result.cost = summary.final_cost;
  result.message = summary.message;
  *theta = FromParameters(options.model, p);
  if (result.usable && with_covariance)
    AddInformation(samples.size(), options, true, &problem, &result);
  return result;
}

SolveResult Linearize(const std::vector<Eigen::Vector3d>& samples, double radius,
                      const EllipsoidFitOptions& options, const Eigen::VectorXd& theta,
                      bool with_covariance, const std::vector<uint8_t>* excluded) {
  EllipsoidParameters p = ToParameters(options.model, theta);
  ceres::Problem problem(ProblemOptions());
  AddSampleBlocks(samples, radius, options, nullptr, excluded, &p, &problem);
  SolveResult result;
  result.cost = AddInformation(samples.size(), options, with_covariance, &problem, &result);
  result.usable = std::isfinite(result.cost);
  result.converged = false;  // The caller judges from the Newton decrement.
  result.message = result.usable ? "linearised" : "the cost is not finite";
  return result;
}

bool AddCovariance(SolveResult* linearized) {
  linearized->covariance_ok = InvertInformation(linearized->jacobian, &linearized->covariance);
  return linearized->covariance_ok;
}

bool NewtonStep(const SolveResult& linearized, Eigen::VectorXd* step) {
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(linearized.information);
  *step = -ldlt.solve(linearized.gradient);
  return ldlt.info() == Eigen::Success && step->allFinite();
}

}  // namespace ironfit
