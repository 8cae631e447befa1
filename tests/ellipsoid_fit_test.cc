// Accuracy of the full fit on synthetic distorted spheres with known truth. Every tolerance is
// the fit's own reported standard error (4σ) or the figure the issue sets from an efficient
// estimator's behaviour on such data; none is tuned to the result.
#include "solver/ellipsoid_fit.h"

#include <gtest/gtest.h>

#include "solver/calibration_error.h"
#include "solver/model_selection.h"
#include "solver/synthetic.h"
#include "tests/test_sphere.h"

namespace ironfit {
namespace {

// The standard case (StandardSynthetic) with a rotation, 5000 samples.
SyntheticOptions StandardCase(uint64_t seed) {
  return StandardSynthetic(5000, Eigen::Vector3d(20, -30, 45), seed);
}

struct Fitted {
  Status status;
  EllipsoidFit fit;
  MinMaxCalibration minmax;
};

Fitted Fit(const std::vector<Eigen::Vector3d>& samples, EllipsoidFitOptions options) {
  Fitted result;
  EXPECT_TRUE(ComputeMinMax(samples, &result.minmax).ok());
  result.status = FitEllipsoid(samples, result.minmax, options, &result.fit);
  return result;
}

EllipsoidFitOptions WithField(EllipsoidModel model, double field_ut) {
  EllipsoidFitOptions options;
  options.model = model;
  options.field_ut = field_ut;
  return options;
}

// FitAutoModel on the samples from their min/max start, with default options.
Status FitAuto(const std::vector<Eigen::Vector3d>& samples, EllipsoidFit* fit,
               ModelSelection* selection) {
  MinMaxCalibration minmax;
  EXPECT_TRUE(ComputeMinMax(samples, &minmax).ok());
  return FitAutoModel(samples, minmax, EllipsoidFitOptions(), fit, selection);
}

// Offset, soft-iron entries and directions within 4 of their reported standard errors.
void ExpectWithinFourSigma(const EllipsoidFit& fit, const Calibration& truth,
                           const std::string& label) {
  for (int i = 0; i < 3; ++i) {
    EXPECT_LE(std::abs(fit.calibration.offset_ut[i] - truth.offset_ut[i]),
              4 * fit.offset_stddev_ut[i])
        << label << " offset " << i;
  }
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      const double sd = fit.soft_iron_stddev(r, c);
      const double error = std::abs(fit.calibration.soft_iron(r, c) - truth.soft_iron(r, c));
      if (sd > 0.0) {
        EXPECT_LE(error, 4 * sd) << label << " soft iron " << r << c;
      } else {
        EXPECT_LT(error, 1e-12) << label << " fixed soft-iron entry " << r << c;
      }
    }
  }
  const DirectionDifference direction = CompareDirections(truth, fit.calibration);
  EXPECT_LE(direction.max_deg, 4 * fit.direction_uncertainty.max_deg) << label;
}

TEST(EllipsoidFitTest, EveryModelOnItsOwnDataWithinFourSigma) {
  struct ModelCase {
    EllipsoidModel model;
    Eigen::Matrix3d distortion;
  };
  const std::vector<ModelCase> models = {
      {EllipsoidModel::kSphere, 1.07 * Eigen::Matrix3d::Identity()},
      {EllipsoidModel::kDiagonal, Eigen::Vector3d(1.15, 0.95, 1.05).asDiagonal()},
      {EllipsoidModel::kFull, StandardCase(1).distortion}};
  for (const ModelCase& m : models) {
    for (Coverage coverage : {Coverage::kFull, Coverage::kHemisphere, Coverage::kBand}) {
      for (uint64_t seed : {1, 2, 3}) {
        SyntheticOptions o = StandardCase(seed);
        o.distortion = m.distortion;
        o.coverage = coverage;
        o.band_deg = 35.0;
        const SyntheticSamples data = MakeSyntheticSamples(o);
        const Fitted fitted = Fit(data.field_ut, WithField(m.model, o.field_ut));
        const std::string label = EllipsoidModelName(m.model) + " " + CoverageName(coverage) +
                                  " seed " + std::to_string(seed);
        ASSERT_TRUE(fitted.status.ok()) << label << ": " << fitted.status.message();
        ExpectWithinFourSigma(fitted.fit, data.truth, label);
      }
    }
  }
}

// Over 50 seeds the offset errors, divided by their reported standard errors, have an rms of
// about 1: the uncertainty is neither hidden nor inflated.
TEST(EllipsoidFitTest, StandardErrorsAreHonest) {
  double sum_squares = 0.0;
  int count = 0;
  for (uint64_t seed = 1; seed <= 50; ++seed) {
    const SyntheticSamples data = MakeSyntheticSamples(StandardCase(seed));
    const Fitted fitted = Fit(data.field_ut, WithField(EllipsoidModel::kFull, 0.0));
    ASSERT_TRUE(fitted.status.ok()) << fitted.status.message();
    for (int i = 0; i < 3; ++i) {
      const double z = (fitted.fit.calibration.offset_ut[i] - data.truth.offset_ut[i]) /
                       fitted.fit.offset_stddev_ut[i];
      sum_squares += z * z;
      ++count;
    }
  }
  const double rms = std::sqrt(sum_squares / count);
  EXPECT_GE(rms, 0.7);
  EXPECT_LE(rms, 1.4);
}

// 5,000 samples, 0.3 µT noise, 48 µT: max direction error ≤ 0.05° on every seed; min/max is
// degrees off on the same data.
TEST(EllipsoidFitTest, DirectionErrorBelowFiveHundredthsOfADegree) {
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    const SyntheticSamples data = MakeSyntheticSamples(StandardCase(seed));
    const Fitted fitted = Fit(data.field_ut, WithField(EllipsoidModel::kFull, 0.0));
    ASSERT_TRUE(fitted.status.ok()) << fitted.status.message();
    EXPECT_LE(CompareToTruth(data.truth, fitted.fit.calibration).direction.max_deg, 0.05)
        << "seed " << seed;
    EXPECT_GT(CompareToTruth(data.truth, fitted.minmax.AsCalibration()).direction.max_deg, 2.0)
        << "seed " << seed;
    EXPECT_EQ(fitted.fit.outliers, 0u) << "no outliers in clean data, seed " << seed;
  }
}

// The same with 3 % spikes of 10–50 µT: the result does not move, and the outliers are found.
// The spikes are added to the very samples of the clean case (synthetic.h), so "does not move"
// is measured directly: against the clean fit, within one standard error.
TEST(EllipsoidFitTest, GrossOutliersDoNotMoveTheResult) {
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    const SyntheticSamples clean = MakeSyntheticSamples(StandardCase(seed));
    SyntheticOptions o = StandardCase(seed);
    o.outlier_fraction = 0.03;
    const SyntheticSamples data = MakeSyntheticSamples(o);
    const Fitted fitted = Fit(data.field_ut, WithField(EllipsoidModel::kFull, 0.0));
    const Fitted reference = Fit(clean.field_ut, WithField(EllipsoidModel::kFull, 0.0));
    ASSERT_TRUE(fitted.status.ok() && reference.status.ok()) << fitted.status.message();
    EXPECT_LE(CompareToTruth(data.truth, fitted.fit.calibration).direction.max_deg, 0.05)
        << "seed " << seed;
    EXPECT_LE(CompareDirections(reference.fit.calibration, fitted.fit.calibration).max_deg,
              reference.fit.direction_uncertainty.max_deg)
        << "seed " << seed;
    EXPECT_NEAR(static_cast<double>(fitted.fit.outliers), static_cast<double>(data.outliers),
                0.2 * data.outliers)
        << "seed " << seed;
    EXPECT_GT(CompareToTruth(data.truth, fitted.minmax.AsCalibration()).direction.max_deg, 1.0);
  }
}

// `fitted` reached `reference`'s optimum to a small fraction of a standard error: each offset
// within 2 % of its standard error, the directions within 2 % of their uncertainty.
void ExpectSameOptimum(const Fitted& reference, const Fitted& fitted, uint64_t seed) {
  for (int i = 0; i < 3; ++i) {
    EXPECT_LE(
        std::abs(fitted.fit.calibration.offset_ut[i] - reference.fit.calibration.offset_ut[i]),
        0.02 * reference.fit.offset_stddev_ut[i])
        << "seed " << seed << " offset " << i;
  }
  EXPECT_LE(CompareDirections(reference.fit.calibration, fitted.fit.calibration).max_deg,
            0.02 * reference.fit.direction_uncertainty.max_deg)
      << "seed " << seed;
}

// Beyond the warm-start subsample the fit takes one Gauss–Newton step over all samples instead
// of iterating (ellipsoid_fit.h). Forced here at 100,000 samples with a 5,000-sample warm
// start (ratio 20; 1,000,000 and 10,000 by default) and compared with Levenberg–Marquardt to
// the end on the same samples (plain least squares, so that both use every sample): the same
// answer to a small fraction of a standard error, and the same standard errors.
TEST(EllipsoidFitTest, OneStepFromTheWarmStartIsTheIteratedFit) {
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    SyntheticOptions o = StandardCase(seed);
    o.samples = 100000;
    const SyntheticSamples data = MakeSyntheticSamples(o);
    EllipsoidFitOptions one_step = WithField(EllipsoidModel::kFull, 0.0);
    one_step.loss = RobustLoss::kNone;
    one_step.warm_start_samples = 5000;
    EllipsoidFitOptions iterated = one_step;
    iterated.warm_start_samples = o.samples;  // No subsample: iterate over all samples.
    const Fitted stepped = Fit(data.field_ut, one_step);
    const Fitted reference = Fit(data.field_ut, iterated);
    ASSERT_TRUE(stepped.status.ok() && reference.status.ok()) << stepped.status.message();
    EXPECT_TRUE(stepped.fit.one_step) << "seed " << seed;
    EXPECT_FALSE(reference.fit.one_step) << "seed " << seed;
    ExpectSameOptimum(reference, stepped, seed);
    for (int i = 0; i < 3; ++i) {
      const double sd = reference.fit.offset_stddev_ut[i];
      EXPECT_NEAR(stepped.fit.offset_stddev_ut[i], sd, 0.01 * sd) << "seed " << seed;
    }
  }
}

// Within the warm-start size the robust fit is the start of the Newton steps (ellipsoid_fit.h):
// on clean samples, where the robust stage rejects none, they must reach the optimum that
// Levenberg–Marquardt from the min/max start reaches without a robust stage (loss none), on the
// same samples: the same answer to a small fraction of a standard error.
TEST(EllipsoidFitTest, NewtonStepsFromTheRobustFitReachTheLeastSquaresOptimum) {
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    SyntheticOptions o = StandardCase(seed);
    o.samples = 2000;
    const SyntheticSamples data = MakeSyntheticSamples(o);
    const EllipsoidFitOptions stepped_options = WithField(EllipsoidModel::kFull, 0.0);
    EllipsoidFitOptions iterated_options = stepped_options;
    iterated_options.loss = RobustLoss::kNone;
    const Fitted stepped = Fit(data.field_ut, stepped_options);
    const Fitted iterated = Fit(data.field_ut, iterated_options);
    ASSERT_TRUE(stepped.status.ok() && iterated.status.ok()) << stepped.status.message();
    ASSERT_EQ(stepped.fit.outliers, 0u) << "seed " << seed;
    EXPECT_TRUE(stepped.fit.one_step) << "seed " << seed;
    EXPECT_FALSE(iterated.fit.one_step) << "seed " << seed;
    ExpectSameOptimum(iterated, stepped, seed);
  }
}

// The fit's outlier rule, carried in its result (and its calibration file), marks exactly the
// samples the fit rejected, for every model: what `ironfit apply` relies on.
TEST(EllipsoidFitTest, TheOutlierRuleMarksTheSameSamples) {
  SyntheticOptions o = StandardCase(4);
  o.outlier_fraction = 0.03;
  const SyntheticSamples data = MakeSyntheticSamples(o);
  for (EllipsoidModel model :
       {EllipsoidModel::kFull, EllipsoidModel::kDiagonal, EllipsoidModel::kSphere}) {
    const Fitted fitted = Fit(data.field_ut, WithField(model, 0.0));
    ASSERT_TRUE(fitted.status.ok()) << fitted.status.message();
    std::vector<uint8_t> marked;
    const std::size_t count =
        OutliersByRule(data.field_ut, fitted.fit.robust_calibration, fitted.fit.residual_space,
                       fitted.fit.outlier_threshold_ut, 2, &marked);
    EXPECT_EQ(count, fitted.fit.outliers) << EllipsoidModelName(model);
    EXPECT_EQ(marked, fitted.fit.outlier) << EllipsoidModelName(model);
    EXPECT_GT(count, 0u);
  }
}

// With --model=auto a simpler model than the reference may be chosen; it carries the
// reference's outliers, and must carry the rule that made them too (found by the pipeline
// fuzzer: apply refused such files).
TEST(EllipsoidFitTest, AnAutoChosenModelKeepsTheOutlierRule) {
  SyntheticOptions o = StandardCase(5);
  o.distortion = Eigen::Matrix3d::Identity();  // A sphere: auto keeps the simplest model.
  o.outlier_fraction = 0.03;
  const SyntheticSamples data = MakeSyntheticSamples(o);
  EllipsoidFit fit;
  ModelSelection selection;
  ASSERT_TRUE(FitAuto(data.field_ut, &fit, &selection).ok());
  EXPECT_NE(selection.chosen, EllipsoidModel::kFull);
  std::vector<uint8_t> marked;
  EXPECT_EQ(OutliersByRule(data.field_ut, fit.robust_calibration, fit.residual_space,
                           fit.outlier_threshold_ut, 2, &marked),
            fit.outliers);
  EXPECT_EQ(marked, fit.outlier);
  EXPECT_GT(fit.outliers, 0u);
}

// Without a robust loss the same spikes pull the fit far off: the loss is what protects it.
TEST(EllipsoidFitTest, WithoutRobustLossOutliersDoMoveIt) {
  SyntheticOptions o = StandardCase(3);
  o.outlier_fraction = 0.03;
  const SyntheticSamples data = MakeSyntheticSamples(o);
  EllipsoidFitOptions options = WithField(EllipsoidModel::kFull, 0.0);
  options.loss = RobustLoss::kNone;
  const Fitted fitted = Fit(data.field_ut, options);
  ASSERT_TRUE(fitted.status.ok()) << fitted.status.message();
  EXPECT_GT(CompareToTruth(data.truth, fitted.fit.calibration).direction.max_deg, 0.1);
  EXPECT_EQ(fitted.fit.outliers, 0u);
}

// The measurement-space residual is the one the noise model calls for; on a hemisphere the
// calibrated-space residual is measurably biased. This is why it is the default.
TEST(EllipsoidFitTest, MeasurementSpaceResidualIsMoreAccurate) {
  double error[2] = {0.0, 0.0};
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    SyntheticOptions o = StandardCase(seed);
    o.coverage = Coverage::kHemisphere;
    const SyntheticSamples data = MakeSyntheticSamples(o);
    for (int space = 0; space < 2; ++space) {
      EllipsoidFitOptions options = WithField(EllipsoidModel::kFull, 0.0);
      options.residual_space = space ? ResidualSpace::kMeasurement : ResidualSpace::kCalibrated;
      const Fitted fitted = Fit(data.field_ut, options);
      ASSERT_TRUE(fitted.status.ok());
      error[space] += CompareToTruth(data.truth, fitted.fit.calibration).direction.max_deg;
    }
  }
  EXPECT_LT(error[1], 0.8 * error[0])
      << "measurement " << error[1] / 10 << "°, calibrated " << error[0] / 10 << "°";
}

// Repeating every reading changes nothing but the sample count.
TEST(EllipsoidFitTest, RepeatedReadingsAreFine) {
  const SyntheticSamples data = MakeSyntheticSamples(StandardCase(4));
  std::vector<Eigen::Vector3d> doubled;
  for (const Eigen::Vector3d& m : data.field_ut) {
    doubled.push_back(m);
    doubled.push_back(m);
  }
  const Fitted once = Fit(data.field_ut, WithField(EllipsoidModel::kFull, 0.0));
  const Fitted twice = Fit(doubled, WithField(EllipsoidModel::kFull, 0.0));
  ASSERT_TRUE(once.status.ok() && twice.status.ok());
  EXPECT_LT((once.fit.calibration.offset_ut - twice.fit.calibration.offset_ut).norm(), 1e-6);
}

// A device left resting: most samples one repeated reading. The noise scale must come from the
// distinct readings, or every moving sample would be called an outlier.
TEST(EllipsoidFitTest, AMajorityOfRepeatedReadingsIsNoNoiseScale) {
  const SyntheticSamples data = MakeSyntheticSamples(StandardCase(13));
  std::vector<Eigen::Vector3d> resting(data.field_ut.begin(), data.field_ut.begin() + 2000);
  resting.insert(resting.end(), 2500, data.field_ut[0]);
  const Fitted fitted = Fit(resting, WithField(EllipsoidModel::kFull, 0.0));
  ASSERT_TRUE(fitted.status.ok()) << fitted.status.message();
  EXPECT_LT(fitted.fit.outliers, 20u);
  EXPECT_GT(fitted.fit.loss_scale_ut, 0.5 * StandardCase(13).noise_ut);
  EXPECT_LE(CompareToTruth(data.truth, fitted.fit.calibration).direction.max_deg, 0.2);
}

TEST(EllipsoidFitTest, RadiusConventions) {
  const SyntheticSamples data = MakeSyntheticSamples(StandardCase(5));
  const Fitted given = Fit(data.field_ut, WithField(EllipsoidModel::kFull, 48.0));
  const Fitted estimated = Fit(data.field_ut, WithField(EllipsoidModel::kFull, 0.0));
  ASSERT_TRUE(given.status.ok() && estimated.status.ok());
  EXPECT_EQ(given.fit.calibration.radius_ut, 48.0);
  EXPECT_EQ(given.fit.radius_stddev_ut, 0.0);
  EXPECT_NEAR(estimated.fit.calibration.soft_iron.determinant(), 1.0, 1e-12);
  // The truth's det-1 radius: 48 / cbrt(det S_true).
  const double radius = 48.0 / std::cbrt(data.truth.soft_iron.determinant());
  EXPECT_NEAR(estimated.fit.calibration.radius_ut, radius, 4 * estimated.fit.radius_stddev_ut);
  // Same ellipsoid either way.
  EXPECT_TRUE(ShapeOf(given.fit.calibration.soft_iron)
                  .isApprox(ShapeOf(estimated.fit.calibration.soft_iron), 1e-9));
}

TEST(EllipsoidFitTest, NonSymmetricDistortionIsCalibratedUpToItsRotation) {
  SyntheticOptions o = StandardCase(6);
  // Soft iron with a misalignment (non-symmetric) part.
  o.distortion << 1.08, 0.05, -0.02, -0.03, 0.95, 0.04, 0.06, 0.01, 1.02;
  const SyntheticSamples data = MakeSyntheticSamples(o);
  const Fitted fitted = Fit(data.field_ut, WithField(EllipsoidModel::kFull, 48.0));
  ASSERT_TRUE(fitted.status.ok());
  ExpectWithinFourSigma(fitted.fit, data.truth, "non-symmetric");
}

TEST(EllipsoidFitTest, SamplesNearOnePlaneAreUndetermined) {
  SyntheticOptions o = StandardCase(7);
  o.coverage = Coverage::kPlane;
  const SyntheticSamples data = MakeSyntheticSamples(o);
  for (EllipsoidModel model :
       {EllipsoidModel::kSphere, EllipsoidModel::kDiagonal, EllipsoidModel::kFull}) {
    const Fitted fitted = Fit(data.field_ut, WithField(model, 0.0));
    EXPECT_EQ(fitted.status.code(), Status::Code::kUndetermined);
    EXPECT_NE(fitted.status.message().find("near one plane"), std::string::npos)
        << fitted.status.message();
    EXPECT_NE(fitted.status.message().find("another axis"), std::string::npos);
  }
}

TEST(EllipsoidFitTest, ASmallCapIsUndetermined) {
  SyntheticOptions o = StandardCase(8);
  o.coverage = Coverage::kCap;
  o.cap_deg = 30.0;
  const SyntheticSamples data = MakeSyntheticSamples(o);
  const Fitted fitted = Fit(data.field_ut, WithField(EllipsoidModel::kFull, 0.0));
  EXPECT_EQ(fitted.status.code(), Status::Code::kUndetermined) << fitted.status.message();
}

TEST(EllipsoidFitTest, TooFewSamplesForTheModel) {
  SyntheticOptions o = StandardCase(9);
  o.samples = 15;
  const SyntheticSamples data = MakeSyntheticSamples(o);
  const Fitted fitted = Fit(data.field_ut, WithField(EllipsoidModel::kFull, 0.0));
  EXPECT_EQ(fitted.status.code(), Status::Code::kUndetermined);
  EXPECT_NE(fitted.status.message().find("needs at least 18 samples"), std::string::npos)
      << fitted.status.message();
}

TEST(EllipsoidFitTest, TwentySamplesStillWork) {
  SyntheticOptions o = StandardCase(10);
  o.samples = 20;
  const SyntheticSamples data = MakeSyntheticSamples(o);
  const Fitted fitted = Fit(data.field_ut, WithField(EllipsoidModel::kFull, 0.0));
  ASSERT_TRUE(fitted.status.ok()) << fitted.status.message();
  EXPECT_LE(CompareToTruth(data.truth, fitted.fit.calibration).direction.max_deg,
            4 * fitted.fit.direction_uncertainty.max_deg);
}

TEST(ModelSelectionTest, ChiSquareSurvivalAtKnownQuantiles) {
  // 95 % quantiles of χ² with 1..5 degrees of freedom.
  const double q95[5] = {3.841459, 5.991465, 7.814728, 9.487729, 11.070498};
  for (int k = 1; k <= 5; ++k) EXPECT_NEAR(ChiSquareSurvival(q95[k - 1], k), 0.05, 1e-6) << k;
  EXPECT_NEAR(ChiSquareSurvival(10.827566, 1), 0.001, 1e-8);
  EXPECT_EQ(ChiSquareSurvival(0.0, 3), 1.0);
}

TEST(ModelSelectionTest, AutoChoosesTheModelOfTheData) {
  struct Case {
    Eigen::Matrix3d distortion;
    EllipsoidModel expected;
  };
  const std::vector<Case> cases = {
      {1.05 * Eigen::Matrix3d::Identity(), EllipsoidModel::kSphere},
      {Eigen::Vector3d(1.1, 0.95, 1.0).asDiagonal(), EllipsoidModel::kDiagonal},
      {StandardCase(1).distortion, EllipsoidModel::kFull}};
  for (const Case& c : cases) {
    SyntheticOptions o = StandardCase(12);
    o.distortion = c.distortion;
    const SyntheticSamples data = MakeSyntheticSamples(o);
    EllipsoidFit fit;
    ModelSelection selection;
    ASSERT_TRUE(FitAuto(data.field_ut, &fit, &selection).ok());
    EXPECT_EQ(selection.chosen, c.expected) << EllipsoidModelName(c.expected);
    EXPECT_EQ(fit.model, c.expected);
    EXPECT_EQ(selection.reference, EllipsoidModel::kFull);
    EXPECT_LE(CompareToTruth(data.truth, fit.calibration).direction.max_deg, 0.05);
  }
}

}  // namespace
}  // namespace ironfit
