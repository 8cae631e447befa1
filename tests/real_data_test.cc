// The full fit on the bundled real recordings, against an independent least-squares fit of
// the same model and residual written here with Eigen's Levenberg–Marquardt and numerical
// derivatives: no shared code with solver/ but the residual's definition. The fit must reach
// at least the same minimum, and be far closer to a sphere than min/max.
#include <gtest/gtest.h>

#include <unsupported/Eigen/NonLinearOptimization>
#include <unsupported/Eigen/NumericalDiff>

#include "io/samples_csv.h"
#include "pipeline/imu_samples.h"
#include "solver/ellipsoid_fit.h"
#include "solver/imu_calibration.h"

namespace ironfit {
namespace {

// Σ r² of the measurement-space residual (|S(m − b)| − R) / |S·u| over the samples, for
// x = [b, upper triangle of S] at a fixed R.
struct IndependentFunctor {
  using Scalar = double;
  using InputType = Eigen::VectorXd;
  using ValueType = Eigen::VectorXd;
  using JacobianType = Eigen::MatrixXd;
  enum { InputsAtCompileTime = Eigen::Dynamic, ValuesAtCompileTime = Eigen::Dynamic };

  const std::vector<Eigen::Vector3d>* samples;
  double radius;
  int inputs() const { return 9; }
  int values() const { return static_cast<int>(samples->size()); }
  int operator()(const Eigen::VectorXd& x, Eigen::VectorXd& f) const {
    Eigen::Matrix3d S;
    S << x[3], x[4], x[5], x[4], x[6], x[7], x[5], x[7], x[8];
    for (std::size_t i = 0; i < samples->size(); ++i) {
      const Eigen::Vector3d v = S * ((*samples)[i] - x.head<3>());
      f[i] = (v.norm() - radius) / (S * v.normalized()).norm();
    }
    return 0;
  }
};

void CheckRecording(const std::string& path, const SensorOptions& sensor_options) {
  SensorChain chain;
  ASSERT_TRUE(SensorChain::Create(sensor_options, &chain).ok());
  SampleTable table;
  ASSERT_TRUE(ReadSamplesCsvFile(path, CsvOptionsForSensor(chain), &table).ok()) << path;
  const std::vector<ImuSamples> imus = SplitByImu(table, chain);
  const std::vector<Eigen::Vector3d>& samples = imus[0].field_ut;

  // ironfit's fit of all samples (no rejection, so that both fit the same set).
  MinMaxCalibration minmax;
  ASSERT_TRUE(ComputeMinMax(samples, &minmax).ok());
  EllipsoidFitOptions options;
  options.loss = RobustLoss::kNone;
  EllipsoidFit fit;
  ASSERT_TRUE(FitEllipsoid(samples, minmax, options, &fit).ok()) << path;

  // The independent fit from the same min/max start at the same fixed radius.
  IndependentFunctor functor{&samples, minmax.average_ut};
  Eigen::NumericalDiff<IndependentFunctor> numerical(functor);
  Eigen::LevenbergMarquardt<Eigen::NumericalDiff<IndependentFunctor>> lm(numerical);
  lm.parameters.maxfev = 20000;
  lm.parameters.xtol = 1e-12;
  lm.parameters.ftol = 1e-12;
  Eigen::VectorXd x(9);
  const Eigen::Vector3d d = minmax.AsCalibration().soft_iron.diagonal();
  x << minmax.offset_ut, d[0], 0, 0, d[1], 0, d[2];
  // MINPACK's statuses 1 to 4 are its convergence tests; any other (the evaluation limit, a
  // tolerance below machine precision, bad input) is a stop short of the minimum, against which
  // comparing ironfit's minimum would prove nothing.
  const Eigen::LevenbergMarquardtSpace::Status stop = lm.minimize(x);
  ASSERT_GE(stop, Eigen::LevenbergMarquardtSpace::RelativeReductionTooSmall)
      << path << ": status " << stop;
  ASSERT_LE(stop, Eigen::LevenbergMarquardtSpace::CosinusTooSmall) << path << ": status " << stop;
  Eigen::VectorXd f(samples.size());
  functor(x, f);
  const double independent_rss = f.squaredNorm();

  EXPECT_LE(fit.rss, independent_rss * (1 + 1e-9)) << path;
  // And both found the same ellipsoid, to far below the fit's standard errors.
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(std::abs(fit.calibration.offset_ut[i] - x[i]), 0.01 * fit.offset_stddev_ut[i])
        << path;
  }

  // Far closer to a sphere than min/max, in the interface's residual |cal| − radius.
  const ImuCalibration imu =
      CalibrateImu("0", samples, SampleCounts{samples.size(), 0, 0, 0}, CalibrateOptions{});
  ASSERT_TRUE(imu.status.ok()) << imu.status.message();
  EXPECT_LT(imu.fit_residuals.rms_percent, 0.7 * imu.minmax_residuals.rms_percent) << path;
  testing::Test::RecordProperty(path, std::to_string(imu.fit_residuals.rms_ut) + " µT fit rms vs " +
                                          std::to_string(imu.minmax_residuals.rms_ut) + " min/max");
}

const std::string kDatasets = std::string(IRONFIT_SOURCE_DIR) + "/datasets/";

TEST(RealDataTest, WwrMagcal) {
  SensorOptions sensor;
  sensor.model = SensorModel::kAk8963;
  CheckRecording(kDatasets + "wwr-magcal/samples.csv", sensor);
}

TEST(RealDataTest, CkExplorerLsm9ds1) {
  SensorOptions sensor;
  sensor.input_scale = 100.0;
  CheckRecording(kDatasets + "ckexplorer-lsm9ds1/samples.csv", sensor);
}

TEST(RealDataTest, TomisuarezQmc5883l) {
  SensorOptions sensor;
  sensor.input_scale = 1.0 / 30.0;
  CheckRecording(kDatasets + "tomisuarez-qmc5883l/samples.csv", sensor);
  CheckRecording(kDatasets + "tomisuarez-qmc5883l-filtered/samples.csv", sensor);
}

}  // namespace
}  // namespace ironfit
