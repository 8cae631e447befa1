// AlignToAccelerometer (solver/accel_alignment.h): the quasi-static samples, a linear start,
// Ceres' least squares on the dip residual, and what the orientations leave undetermined.
#include "solver/accel_alignment.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

#include "solver/select_nth.h"
#include "solver/solver_options.h"

namespace ironfit {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

// The quasi-static samples as unit vectors: down ĝ = −a/|a| and the calibrated field ĉ.
struct StaticSamples {
  std::vector<Eigen::Vector3d> down;
  std::vector<Eigen::Vector3d> field;
};

// r_i = ĝ_i·exp([ω]×)·Q₀ĉ_i − sin δ for a block of samples; direction = Q₀ĉ, so that ω = 0
// at the start and ω is the rotation vector of a rotation in accelerometer coordinates
// (applied after Q₀). The rotation matrix is made once per block: per sample it would be most
// of the work, and a residual block per sample most of Ceres' (a sample each took 24 ms for
// 5,000 samples, in blocks of kBlockSamples 8.5 ms).
struct DipResiduals {
  DipResiduals(std::vector<Eigen::Vector3d> down, std::vector<Eigen::Vector3d> direction)
      : down(std::move(down)), direction(std::move(direction)) {}
  template <typename T>
  bool operator()(const T* omega, const T* dip, T* residual) const {
    T rotation[9];  // Column-major.
    ceres::AngleAxisToRotationMatrix(omega, rotation);
    const T sin_dip = ceres::sin(dip[0]);
    for (std::size_t i = 0; i < down.size(); ++i) {
      T product = -sin_dip;
      for (int row = 0; row < 3; ++row) {
        const T rotated = rotation[row] * direction[i].x() + rotation[row + 3] * direction[i].y() +
                          rotation[row + 6] * direction[i].z();
        product += down[i](row) * rotated;
      }
      residual[i] = product;
    }
    return true;
  }
  std::vector<Eigen::Vector3d> down;
  std::vector<Eigen::Vector3d> direction;
};
constexpr std::size_t kBlockSamples = 256;

Status CheckInputs(const std::vector<Eigen::Vector3d>& calibrated_ut,
                   const std::vector<Eigen::Vector3d>& accel,
                   const std::vector<Eigen::Vector3d>& gyro_dps) {
  if (accel.size() != calibrated_ut.size()) {
    return Status::BadInput("the alignment needs one accelerometer reading per field sample (" +
                            std::to_string(accel.size()) + " for " +
                            std::to_string(calibrated_ut.size()) + ")");
  }
  if (!gyro_dps.empty() && gyro_dps.size() != calibrated_ut.size()) {
    return Status::BadInput("the alignment needs no gyroscope or one reading per sample (" +
                            std::to_string(gyro_dps.size()) + " for " +
                            std::to_string(calibrated_ut.size()) + ")");
  }
  for (std::size_t i = 0; i < calibrated_ut.size(); ++i) {
    const bool finite = calibrated_ut[i].allFinite() && accel[i].allFinite() &&
                        (gyro_dps.empty() || gyro_dps[i].allFinite());
    if (!finite) {
      return Status::BadInput("sample " + std::to_string(i + 1) +
                              " has a value that is not a finite number");
    }
    if (!(calibrated_ut[i].norm() > 0.0)) {
      return Status::BadInput("sample " + std::to_string(i + 1) + " has a zero calibrated field");
    }
  }
  return Status::Ok();
}

// The samples at rest: |a| within gravity_tolerance of its median and, with a gyroscope, a
// rate within max_rate_dps. Fills the counts of the alignment.
Status SelectStatic(const std::vector<Eigen::Vector3d>& calibrated_ut,
                    const std::vector<Eigen::Vector3d>& accel,
                    const std::vector<Eigen::Vector3d>& gyro_dps, const AlignmentOptions& options,
                    StaticSamples* samples, AccelAlignment* alignment) {
  alignment->samples_total = accel.size();
  if (accel.empty()) return Status::Ok();
  std::vector<double> norms(accel.size());
  for (std::size_t i = 0; i < accel.size(); ++i) norms[i] = accel[i].norm();
  const double gravity = Median(norms);
  if (!(gravity > 0.0)) return Status::BadInput("the accelerometer reads zero in most samples");
  for (std::size_t i = 0; i < accel.size(); ++i) {
    if (!(std::abs(norms[i] / gravity - 1.0) <= options.gravity_tolerance)) {
      ++alignment->rejected_accel;
    } else if (!gyro_dps.empty() && !(gyro_dps[i].norm() <= options.max_rate_dps)) {
      ++alignment->rejected_gyro;
    } else {
      samples->down.push_back(-accel[i] / norms[i]);
      samples->field.push_back(calibrated_ut[i].normalized());
    }
  }
  alignment->samples_used = samples->down.size();
  return Status::Ok();
}

// The residual variance of a rotation with its best dip: the variance of ĝ·Q·ĉ.
double DipVariance(const StaticSamples& samples, const Eigen::Matrix3d& rotation) {
  double sum = 0.0;
  double sum_squares = 0.0;
  for (std::size_t i = 0; i < samples.down.size(); ++i) {
    const double product = samples.down[i].dot(rotation * samples.field[i]);
    sum += product;
    sum_squares += product * product;
  }
  const double n = static_cast<double>(samples.down.size());
  return sum_squares / n - (sum / n) * (sum / n);
}

// Where the least squares start: ĝᵀ·M·ĉ = s is linear in the 9 entries of M and s, so the
// right singular vector of the smallest singular value of the rows [ĝ ⊗ ĉ, −1] gives M up to
// scale (M = αQ when Q is determined), projected onto the nearest rotation. Written by hand:
// a 10×10 eigenproblem. Where the orientations leave the linear problem free, the identity
// may be better: the start with the smaller residual variance wins.
Eigen::Matrix3d LinearStart(const StaticSamples& samples) {
  Eigen::Matrix<double, 10, 10> normal = Eigen::Matrix<double, 10, 10>::Zero();
  for (std::size_t i = 0; i < samples.down.size(); ++i) {
    Eigen::Matrix<double, 10, 1> row;
    for (int j = 0; j < 3; ++j) {
      for (int k = 0; k < 3; ++k) row(3 * j + k) = samples.down[i](j) * samples.field[i](k);
    }
    row(9) = -1.0;
    normal += row * row.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 10, 10>> eigen(normal);
  const Eigen::Matrix<double, 10, 1> solution = eigen.eigenvectors().col(0);
  Eigen::Matrix3d m;
  for (int j = 0; j < 3; ++j) {
    for (int k = 0; k < 3; ++k) m(j, k) = solution(3 * j + k);
  }
  if (m.determinant() < 0.0) m = -m;
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d fix = Eigen::Matrix3d::Identity();
  fix(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
  const Eigen::Matrix3d rotation = svd.matrixU() * fix * svd.matrixV().transpose();
  const Eigen::Matrix3d identity = Eigen::Matrix3d::Identity();
  if (!rotation.allFinite()) return identity;
  return DipVariance(samples, rotation) < DipVariance(samples, identity) ? rotation : identity;
}

double MeanDip(const StaticSamples& samples, const Eigen::Matrix3d& rotation) {
  double sum = 0.0;
  for (std::size_t i = 0; i < samples.down.size(); ++i) {
    sum += samples.down[i].dot(rotation * samples.field[i]);
  }
  return std::asin(std::clamp(sum / samples.down.size(), -1.0, 1.0));
}

// The problem at rotation Q₀ = start: one residual block per kBlockSamples samples, ω = 0.
void BuildProblem(const StaticSamples& samples, const Eigen::Matrix3d& start, double* omega,
                  double* dip, ceres::Problem* problem) {
  for (std::size_t begin = 0; begin < samples.down.size(); begin += kBlockSamples) {
    const std::size_t end = std::min(samples.down.size(), begin + kBlockSamples);
    std::vector<Eigen::Vector3d> down(samples.down.begin() + begin, samples.down.begin() + end);
    std::vector<Eigen::Vector3d> direction;
    for (std::size_t i = begin; i < end; ++i) direction.push_back(start * samples.field[i]);
    problem->AddResidualBlock(
        new ceres::AutoDiffCostFunction<DipResiduals, ceres::DYNAMIC, 3, 1>(
            new DipResiduals(std::move(down), std::move(direction)), static_cast<int>(end - begin)),
        nullptr, omega, dip);
  }
}

// Ceres' Levenberg–Marquardt from start; returns the rotation and sets *dip (radians).
Eigen::Matrix3d Solve(const StaticSamples& samples, const Eigen::Matrix3d& start,
                      const AlignmentOptions& options, double* dip, AccelAlignment* alignment) {
  double omega[3] = {0.0, 0.0, 0.0};
  ceres::Problem problem;
  BuildProblem(samples, start, omega, dip, &problem);
  const ceres::Solver::Options solver_options =
      TightSilentSolverOptions(options.max_iterations);  // Dense QR: 4 columns.
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);
  alignment->iterations = summary.iterations.empty() ? 0 : summary.iterations.size() - 1;
  const Eigen::Vector3d rotation_vector(omega[0], omega[1], omega[2]);
  const double angle = rotation_vector.norm();
  const Eigen::Matrix3d step =
      angle > 0.0 ? Eigen::AngleAxisd(angle, rotation_vector / angle).toRotationMatrix()
                  : Eigen::Matrix3d::Identity();
  return step * start;
}

// The information JᵀJ (4×4: ω, δ) and the covariance (JᵀJ)⁻¹ from Ceres at ω = 0 about the
// solution. False when Ceres finds the Jacobian rank-deficient.
bool Linearize(const StaticSamples& samples, const Eigen::Matrix3d& rotation, double dip,
               Eigen::Matrix4d* information, Eigen::Matrix4d* covariance) {
  double omega[3] = {0.0, 0.0, 0.0};
  ceres::Problem problem;
  BuildProblem(samples, rotation, omega, &dip, &problem);
  ceres::CRSMatrix crs;
  problem.Evaluate(ceres::Problem::EvaluateOptions(), nullptr, nullptr, nullptr, &crs);
  information->setZero();
  for (int row = 0; row < crs.num_rows; ++row) {
    Eigen::Vector4d jacobian = Eigen::Vector4d::Zero();
    for (int k = crs.rows[row]; k < crs.rows[row + 1]; ++k) jacobian(crs.cols[k]) = crs.values[k];
    *information += jacobian * jacobian.transpose();
  }
  ceres::Covariance::Options covariance_options;
  covariance_options.algorithm_type = ceres::DENSE_SVD;
  ceres::Covariance ceres_covariance(covariance_options);
  const std::vector<std::pair<const double*, const double*>> blocks = {
      {omega, omega}, {omega, &dip}, {&dip, &dip}};
  if (!ceres_covariance.Compute(blocks, &problem)) return false;
  Eigen::Matrix<double, 4, 4, Eigen::RowMajor> c;
  if (!ceres_covariance.GetCovarianceMatrix({omega, &dip}, c.data())) return false;
  *covariance = c;
  return covariance->allFinite();
}

// How to name a rotation axis (in magnetometer coordinates) in a reason: "the magnetometer's
// y axis" and "y" when it is within 20° of one, its components and "that axis" otherwise.
struct AxisWords {
  std::string name;
  std::string pronoun;
};
AxisWords NameAxis(const Eigen::Vector3d& axis) {
  int largest = 0;
  axis.cwiseAbs().maxCoeff(&largest);
  if (std::abs(axis(largest)) >= std::cos(20.0 / kRadToDeg)) {
    const std::string letter(1, "xyz"[largest]);
    return {"the magnetometer's " + letter + " axis", letter};
  }
  char text[96];
  std::snprintf(text, sizeof(text), "the axis (%.2f, %.2f, %.2f) of the magnetometer", axis.x(),
                axis.y(), axis.z());
  return {text, "that axis"};
}

// The rotation information left when δ is fitted too (the Schur complement), its weakest
// axis in accelerometer coordinates, and its rms sensitivity per sample.
struct WeakestAxis {
  Eigen::Vector3d axis;
  double sensitivity = 0.0;
};
WeakestAxis FindWeakestAxis(const Eigen::Matrix4d& information, std::size_t samples) {
  const Eigen::Matrix3d rotation_information =
      information.topLeftCorner<3, 3>() -
      information.topRightCorner<3, 1>() * information.bottomLeftCorner<1, 3>() / information(3, 3);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(rotation_information);
  WeakestAxis weakest;
  weakest.axis = eigen.eigenvectors().col(0);
  weakest.sensitivity = std::sqrt(std::max(0.0, eigen.eigenvalues()(0)) / samples);
  return weakest;
}

// The reason the orientations do not determine Q, or "" when they do.
std::string UndeterminedReason(const AlignmentOptions& options, bool covariance_ok,
                               const WeakestAxis& weakest, double noise_rad,
                               const AccelAlignment& alignment) {
  const AxisWords axis = NameAxis(alignment.rotation.transpose() * weakest.axis);
  const std::string advice = ": the board was never turned so that " + axis.pronoun +
                             " pointed east or west while held still; hold it still in "
                             "orientations where each axis in turn points east or west";
  char ratio[160];
  std::snprintf(ratio, sizeof(ratio),
                " (it moves the dip %.2g times as much as the noise does, at least %.2g needed)",
                weakest.sensitivity / noise_rad, options.min_sensitivity_to_noise);
  if (!covariance_ok || !(weakest.sensitivity >= options.min_sensitivity_to_noise * noise_rad)) {
    return "the rotation about " + axis.name + " is not determined" + ratio + advice;
  }
  if (!(alignment.rotation_stddev_deg <= options.max_rotation_stddev_deg)) {
    char text[160];
    std::snprintf(text, sizeof(text),
                  "the rotation is determined only to %.3g° (1σ, at most %.3g° allowed), least "
                  "well about ",
                  alignment.rotation_stddev_deg, options.max_rotation_stddev_deg);
    return text + axis.name + advice;
  }
  return "";
}

// The standard deviation of the per-sample dip asin(ĝ·Q·ĉ), degrees.
double DipSpreadDeg(const StaticSamples& samples, const Eigen::Matrix3d& rotation) {
  double sum = 0.0;
  double sum_squares = 0.0;
  for (std::size_t i = 0; i < samples.down.size(); ++i) {
    const double dip =
        std::asin(std::clamp(samples.down[i].dot(rotation * samples.field[i]), -1.0, 1.0));
    sum += dip;
    sum_squares += dip * dip;
  }
  const double n = static_cast<double>(samples.down.size());
  return std::sqrt(std::max(0.0, sum_squares / n - (sum / n) * (sum / n))) * kRadToDeg;
}

// Fills the alignment from the solution; undetermined when the orientations cannot determine
// Q.
Status Conclude(const StaticSamples& samples, const AlignmentOptions& options,
                const Eigen::Matrix3d& rotation, double dip, AccelAlignment* alignment) {
  const std::size_t n = samples.down.size();
  double rss = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = samples.down[i].dot(rotation * samples.field[i]) - std::sin(dip);
    rss += r * r;
  }
  const double residual_variance = rss / static_cast<double>(n - 4);
  // The direction noise σ² of ĝ and ĉ together: the residual's variance is σ²·cos²δ.
  const double cos_dip = std::max(std::cos(dip), 1e-9);
  const double noise_variance = residual_variance / (cos_dip * cos_dip);
  Eigen::Matrix4d information;
  Eigen::Matrix4d covariance = Eigen::Matrix4d::Zero();
  const bool covariance_ok = Linearize(samples, rotation, dip, &information, &covariance);
  covariance *= residual_variance;

  alignment->rotation = rotation;
  alignment->angle_deg = Eigen::AngleAxisd(rotation).angle() * kRadToDeg;
  // The mean of a noisy unit vector is shortened by 1 − σ²/2: E[ĝ·Qĉ] = sin δ·(1 − σ²).
  alignment->dip_deg =
      std::asin(std::clamp(std::sin(dip) / (1.0 - noise_variance), -1.0, 1.0)) * kRadToDeg;
  alignment->dip_stddev_deg = std::sqrt(std::max(0.0, covariance(3, 3))) * kRadToDeg;
  alignment->rotation_stddev_deg =
      std::sqrt(std::max(0.0, covariance.topLeftCorner<3, 3>().trace())) * kRadToDeg;
  alignment->dip_spread_before_deg = DipSpreadDeg(samples, Eigen::Matrix3d::Identity());
  alignment->dip_spread_after_deg = DipSpreadDeg(samples, rotation);
  alignment->heading_error_deg = MaxHeadingErrorDeg(rotation.transpose(), alignment->dip_deg);
  const WeakestAxis weakest = FindWeakestAxis(information, n);
  alignment->weakest_sensitivity_to_noise = weakest.sensitivity / std::sqrt(noise_variance);
  alignment->undetermined_reason =
      UndeterminedReason(options, covariance_ok, weakest, std::sqrt(noise_variance), *alignment);
  if (!alignment->undetermined_reason.empty()) {
    return Status::Undetermined("the accelerometer cannot align the magnetometer: " +
                                alignment->undetermined_reason);
  }
  return Status::Ok();
}

double WrapDeg(double angle_deg) { return std::remainder(angle_deg, 360.0); }

}  // namespace

Status AlignmentOptions::Check() const {
  if (!(gravity_tolerance > 0.0 && gravity_tolerance < 1.0)) {
    return Status::BadInput("the alignment's gravity tolerance must be within 0..1 (exclusive)");
  }
  if (!(max_rate_dps > 0.0) || std::isnan(max_rate_dps)) {
    return Status::BadInput("the alignment's largest rotation rate must be positive");
  }
  if (min_samples < 5) return Status::BadInput("the alignment needs at least 5 samples");
  if (!(max_rotation_stddev_deg > 0.0) || !std::isfinite(max_rotation_stddev_deg)) {
    return Status::BadInput("the alignment's largest rotation uncertainty must be positive");
  }
  if (!(min_sensitivity_to_noise >= 0.0) || !std::isfinite(min_sensitivity_to_noise)) {
    return Status::BadInput("the alignment's sensitivity-to-noise ratio must be ≥ 0");
  }
  if (max_iterations < 1) return Status::BadInput("the alignment needs at least 1 iteration");
  return Status::Ok();
}

namespace {

// "" unless the two sensors cannot be on one board: down stayed within a few degrees of one
// direction (in the accelerometer's axes) while the field's angle to it varied widely. A board
// turned so would have its field on a cone about down; a varying angle means the accelerometer
// values are not this board's turns (made up, another board's, or a log's constant), which no
// rotation explains, and the rank test would blame an axis for it.
std::string MotionsDisagree(const StaticSamples& samples) {
  constexpr double kStillConeDeg = 10.0;   // Down within this of its mean: never tilted.
  constexpr double kVaryingDipDeg = 10.0;  // The dip's spread beyond this: the field did move.
  Eigen::Vector3d mean_down = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& down : samples.down) mean_down += down;
  if (!(mean_down.norm() > 0.0)) return "";
  mean_down.normalize();
  double widest_deg = 0.0;
  for (const Eigen::Vector3d& down : samples.down) {
    widest_deg =
        std::max(widest_deg, std::acos(std::clamp(down.dot(mean_down), -1.0, 1.0)) * kRadToDeg);
  }
  const double spread_deg = DipSpreadDeg(samples, Eigen::Matrix3d::Identity());
  if (widest_deg >= kStillConeDeg || spread_deg <= kVaryingDipDeg) return "";
  char text[320];
  std::snprintf(text, sizeof(text),
                "the accelerometer's down stayed within %.2g° of one direction while the "
                "field's angle to it varied by %.3g° (1σ): these accelerometer values do not "
                "turn with the magnetometer (made up, or another board's)",
                widest_deg, spread_deg);
  return text;
}

}  // namespace

Status AlignToAccelerometer(const std::vector<Eigen::Vector3d>& calibrated_ut,
                            const std::vector<Eigen::Vector3d>& accel,
                            const std::vector<Eigen::Vector3d>& gyro_dps,
                            const AlignmentOptions& options, AccelAlignment* alignment) {
  *alignment = AccelAlignment();
  Status status = options.Check();
  if (status.ok()) status = CheckInputs(calibrated_ut, accel, gyro_dps);
  StaticSamples samples;
  if (status.ok())
    status = SelectStatic(calibrated_ut, accel, gyro_dps, options, &samples, alignment);
  if (!status.ok()) return status;
  if (alignment->samples_used < options.min_samples) {
    alignment->undetermined_reason =
        "only " + std::to_string(alignment->samples_used) + " of " +
        std::to_string(alignment->samples_total) + " samples are quasi-static (" +
        std::to_string(alignment->rejected_accel) + " accelerating, " +
        std::to_string(alignment->rejected_gyro) + " turning), at least " +
        std::to_string(options.min_samples) + " needed: hold the board still in each orientation";
    return Status::Undetermined("the accelerometer cannot align the magnetometer: " +
                                alignment->undetermined_reason);
  }
  alignment->undetermined_reason = MotionsDisagree(samples);
  if (!alignment->undetermined_reason.empty()) {
    return Status::Undetermined("the accelerometer cannot align the magnetometer: " +
                                alignment->undetermined_reason);
  }
  const Eigen::Matrix3d start = LinearStart(samples);
  double dip = MeanDip(samples, start);
  const Eigen::Matrix3d rotation = Solve(samples, start, options, &dip, alignment);
  return Conclude(samples, options, rotation, dip, alignment);
}

double MaxHeadingErrorDeg(const Eigen::Matrix3d& reading_rotation, double dip_deg) {
  const double dip = dip_deg / kRadToDeg;
  // At a dip of ±90° the field has no horizontal part and there is no heading.
  if (std::cos(dip) < 1e-9) return 180.0;
  double largest_deg = 0.0;
  constexpr int kSteps = 3600;
  for (int step = 0; step < kSteps; ++step) {
    const double heading = 2.0 * M_PI * step / kSteps;
    const Eigen::Vector3d field(std::cos(dip) * std::cos(heading),
                                -std::cos(dip) * std::sin(heading), -std::sin(dip));
    const Eigen::Vector3d read = reading_rotation * field;
    const double error_deg =
        WrapDeg((std::atan2(read.y(), read.x()) - std::atan2(field.y(), field.x())) * kRadToDeg);
    largest_deg = std::max(largest_deg, std::abs(error_deg));
  }
  return largest_deg;
}

double AngleBetweenRotationsDeg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a * b.transpose()).angle() * kRadToDeg;
}

}  // namespace ironfit
