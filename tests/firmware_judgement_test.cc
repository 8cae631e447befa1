// The legacy firmware formula judged on synthetic AK8963 and LIS2MDL counts with known truth:
// its residuals are those of the formula itself, its re-distortion is the spread of the ASA
// factors, and the corrected order is min/max in µT (but for the int16 cast).
#include "solver/firmware_judgement.h"

#include <gtest/gtest.h>

#include <cmath>

#include "solver/calibration_error.h"
#include "solver/minmax.h"
#include "solver/synthetic.h"
#include "tests/test_sphere.h"

namespace ironfit {
namespace {

constexpr std::array<int, 3> kAsa = {176, 178, 165};  // Realistic fuse-ROM values.

// Axis scales without rotation: what min/max models exactly, so that what is left of the
// formula's error is its own.
struct Case {
  std::vector<Eigen::Vector3d> samples_ut;  // Whole counts through the chain, in µT.
  Calibration truth;
  FirmwareOptions options;
  MinMaxCalibration minmax;  // Of samples_ut, when minmax_ok.
  bool minmax_ok = false;
};

Case MakeCase(FirmwareVariant variant) {
  const SyntheticSamples data =
      MakeSyntheticSamples(StandardSynthetic(20000, Eigen::Vector3d::Zero(), 11));
  Case c;
  c.truth = data.truth;
  c.options.variant = variant;
  c.options.asa = variant == FirmwareVariant::kMpu9250 ? kAsa : std::array<int, 3>{128, 128, 128};
  c.options.sensitivity = 0.15f;
  for (int i = 0; i < 3; ++i) c.options.ut_per_count[i] = 0.15 * (c.options.asa[i] + 128) / 256.0;
  for (const Eigen::Vector3d& m : data.field_ut) {  // Rounded to whole counts, as a sensor gives.
    c.samples_ut.push_back(m.cwiseQuotient(c.options.ut_per_count)
                               .array()
                               .round()
                               .matrix()
                               .cwiseProduct(c.options.ut_per_count));
  }
  c.minmax_ok = ComputeMinMax(c.samples_ut, &c.minmax).ok();
  return c;
}

// The formula judged against the truth, on all samples.
FirmwareJudgement JudgeAgainstTruth(const Case& c) {
  return JudgeFirmwareFormula(c.options, c.samples_ut, c.minmax, {}, &c.truth, 2);
}

// The residuals reported are the formula's own: (int16) outputs of ApplyFirmwareFormula on
// the counts, against the radius sensitivity·avg·mean(factor).
TEST(FirmwareJudgementTest, ResidualsAreTheFormulasOwn) {
  const Case c = MakeCase(FirmwareVariant::kMpu9250);
  ASSERT_TRUE(c.minmax_ok);
  const FirmwareJudgement j = JudgeAgainstTruth(c);
  double sum_squares = 0.0;
  for (const Eigen::Vector3d& m : c.samples_ut) {
    std::array<int16_t, 3> raw;
    for (int i = 0; i < 3; ++i)
      raw[i] = static_cast<int16_t>(std::lround(m[i] / c.options.ut_per_count[i]));
    const std::array<int16_t, 3> out = ApplyFirmwareFormula(j.constants, raw);
    const double r =
        std::sqrt(static_cast<double>(out[0]) * out[0] + static_cast<double>(out[1]) * out[1] +
                  static_cast<double>(out[2]) * out[2]) -
        j.radius_ut;
    sum_squares += r * r;
  }
  EXPECT_NEAR(j.residuals.rms_ut, std::sqrt(sum_squares / c.samples_ut.size()), 1e-9);
  EXPECT_EQ(j.residuals.count, c.samples_ut.size());
  for (int i = 0; i < 3; ++i) {
    EXPECT_FLOAT_EQ(j.constants.factor[i], (kAsa[i] + 128) / 256.0f);
    EXPECT_NEAR(j.axis_radius_ut[i] / j.radius_ut,
                j.constants.factor[i] * 3.0 /
                    (j.constants.factor[0] + j.constants.factor[1] + j.constants.factor[2]),
                1e-6);
  }
}

// With ASA 176/178/165 (factors spread by 4.3 %) the formula is over a degree off the truth
// while min/max is a fraction of one; the corrected order is min/max itself up to the cast.
TEST(FirmwareJudgementTest, TheAsaOrderReDistortsAndTheCorrectionUndoesIt) {
  const Case c = MakeCase(FirmwareVariant::kMpu9250);
  ASSERT_TRUE(c.minmax_ok);
  const MinMaxCalibration& minmax = c.minmax;
  const FirmwareJudgement j = JudgeAgainstTruth(c);
  const double minmax_deg = CompareToTruth(c.truth, minmax.AsCalibration()).direction.max_deg;
  // An axis 2.2 % short of the mean tilts directions by up to atan(0.022·½)·… ≈ 0.6°; the
  // three together by about a degree. The bound is half of what the spread gives.
  EXPECT_GT(j.vs_fit.max_deg, 0.7);
  EXPECT_LT(minmax_deg, 0.5);
  EXPECT_NEAR(j.corrected_vs_fit.max_deg, minmax_deg, 0.02);
  EXPECT_LT(CompareDirections(minmax.AsCalibration(), j.as_calibration).max_deg,
            j.vs_fit.max_deg + minmax_deg);
  EXPECT_LT(j.corrected_residuals.rms_ut, j.residuals.rms_ut);
  // The cast truncates toward zero: |B| shrinks by about half a count per axis in µT.
  EXPECT_LT(j.corrected_residuals.mean_ut, 0.0);
}

// LIS2MDL: offset 0 in the formula, the centre goes into the offset registers, factor 1: no
// re-distortion, so the formula is min/max but for the cast.
TEST(FirmwareJudgementTest, Lis2mdlOffsetRegistersCarryTheHardIron) {
  const Case c = MakeCase(FirmwareVariant::kLis2mdl);
  ASSERT_TRUE(c.minmax_ok);
  const MinMaxCalibration& minmax = c.minmax;
  const FirmwareJudgement j = JudgeAgainstTruth(c);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(j.constants.offset[i], 0.0f);
    EXPECT_EQ(j.constants.factor[i], 1.0f);
    EXPECT_NEAR(j.offset_registers[i], minmax.offset_ut[i] / 0.15, 0.5 + 1e-9);
  }
  // The registers hold whole counts: the centre moves by up to half a count (0.075 µT) per
  // axis, which turns directions by at most that distance over the radius.
  const double rounding_deg = 0.5 * std::sqrt(3.0) * 0.15 / 48.0 * 180.0 / M_PI;
  EXPECT_NEAR(j.vs_fit.max_deg, CompareToTruth(c.truth, minmax.AsCalibration()).direction.max_deg,
              rounding_deg);
  EXPECT_LT(std::abs(j.residuals.rms_ut - j.corrected_residuals.rms_ut), 1e-12);
}

// The fit's outliers are left out of the formula's statistics as they are of every method's.
TEST(FirmwareJudgementTest, ExcludedSamplesAreLeftOut) {
  const Case c = MakeCase(FirmwareVariant::kMpu9250);
  ASSERT_TRUE(c.minmax_ok);
  std::vector<uint8_t> excluded(c.samples_ut.size(), 0);
  for (std::size_t i = 0; i < excluded.size(); i += 3) excluded[i] = 1;
  const FirmwareJudgement j =
      JudgeFirmwareFormula(c.options, c.samples_ut, c.minmax, excluded, nullptr, 2);
  EXPECT_EQ(j.residuals.count, c.samples_ut.size() - (c.samples_ut.size() + 2) / 3);
  EXPECT_EQ(j.vs_fit.max_deg, 0.0);  // No fit, no comparison.
}

}  // namespace
}  // namespace ironfit
