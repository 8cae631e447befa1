// The robust start (solver/robust_start.h) and what CalibrateImu does with it: a recording with
// a share of its rows replaced by gross values calibrates as if they were absent, within 2 of
// the clean fit's own standard errors, and its outlier count is the truth of
// tests/gross_values.h within 10 %. A synthetic sphere with each kind at 5 %, one bundled
// recording (ckexplorer-lsm9ds1) with each kind at 2 %; tests/robustness_report.cc prints all.
#include "solver/robust_start.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "solver/imu_calibration.h"
#include "solver/minmax.h"
#include "solver/stuck_axis.h"
#include "solver/synthetic.h"
#include "tests/gross_values.h"

namespace ironfit {
namespace {

void ExpectCalibratesAsIfAbsent(const Recording& recording, double fraction) {
  const ImuCalibration clean = CalibrateClean(recording.FieldUt());
  ASSERT_TRUE(clean.fit_ok) << clean.status.message();
  for (GrossKind kind : kGrossKinds) {
    const RobustnessResult r = MeasureRobustness(recording, clean, kind, fraction, 12);
    EXPECT_TRUE(r.fit_ok) << GrossKindName(kind) << ": " << r.message;
    EXPECT_TRUE(r.pass) << recording.name << ", " << GrossKindName(kind) << " at " << fraction
                        << ": max |Δ|/σ " << r.max_z << ", outliers found " << r.found
                        << " against " << r.truth << " (" << r.separable << " of " << r.injected
                        << " injected rows separable)";
  }
}

TEST(RobustStartTest, SyntheticSphereWithEachKindAtFivePercent) {
  ExpectCalibratesAsIfAbsent(SyntheticRecording(3), 0.05);
}

TEST(RobustStartTest, BundledRecordingWithEachKindAtTwoPercent) {
  Recording recording;
  ASSERT_TRUE(
      LoadRecording(std::string(IRONFIT_SOURCE_DIR) + "/datasets/ckexplorer-lsm9ds1/samples.csv",
                    "ckexplorer-lsm9ds1", 1.0 / 0.00014, 0.014, &recording));
  ExpectCalibratesAsIfAbsent(recording, 0.02);
}

// The classic min/max row stays the classic formula over every sample, sentinels and all,
// while the fit's start is the min/max of the samples near the field.
TEST(RobustStartTest, ClassicMinMaxKeepsTheRawExtremesAndTheStartDoesNot) {
  const Recording recording = SyntheticRecording(4);
  const ImuCalibration clean = CalibrateClean(recording.FieldUt());
  const Contaminated data = InjectGross(recording, GrossKind::kSentinel, 0.01, clean, 5);
  const ImuCalibration result = CalibrateClean(data.field_ut);
  MinMaxCalibration classic;
  ASSERT_TRUE(ComputeMinMax(data.field_ut, &classic).ok());
  EXPECT_EQ(result.minmax.offset_ut, classic.offset_ut);
  EXPECT_EQ(result.minmax.scale_ut, classic.scale_ut);
  EXPECT_DOUBLE_EQ(classic.min_ut.minCoeff(), -4096 * 0.15);
  // The start is the clean recording's start but for the few samples trimmed or replaced:
  // within a few noise σ (0.3 µT) plus the trim's 0.2 % of the field.
  const double tolerance_ut = 5 * 0.3 + 0.002 * clean.fit_start.average_ut;
  EXPECT_LT((result.fit_start.offset_ut - clean.fit_start.offset_ut).cwiseAbs().maxCoeff(),
            tolerance_ut);
  EXPECT_NEAR(result.fit_start.average_ut, clean.fit_start.average_ut, tolerance_ut);
  // The warnings judge the kept samples: none of the clean recording's absent.
  EXPECT_EQ(result.warnings, clean.warnings);
}

// The case in synthetic form: sentinels on 1.2 % of the rows, --model=auto. The fit
// is the full model with the sentinels as outliers; no coverage warnings, no advice to give
// --model=auto.
TEST(RobustStartTest, AutoModelWithSentinelsFitsAndDoesNotAdviseItself) {
  const Recording recording = SyntheticRecording(6);
  const ImuCalibration clean = CalibrateClean(recording.FieldUt());
  const Contaminated data = InjectGross(recording, GrossKind::kSentinel, 0.0125, clean, 7);
  CalibrateOptions options;
  options.auto_model = true;
  const ImuCalibration result =
      CalibrateImu("0", data.field_ut, SampleCounts{data.field_ut.size(), 0, 0, 0}, options);
  ASSERT_TRUE(result.fit_ok) << result.status.message();
  EXPECT_EQ(result.fit.model, EllipsoidModel::kFull);
  EXPECT_EQ(result.fit.outliers, data.injected_count);
  for (const std::string& warning : result.warnings) {
    EXPECT_EQ(warning.find("no samples with the field"), std::string::npos) << warning;
  }
}

// A device turned about one axis only, with spikes: still "one plane", not a fit of the spikes,
// and under --model=auto no advice to use --model=auto.
TEST(RobustStartTest, PlaneWithSpikesIsStillAPlaneAndAutoIsNotAdvised) {
  SyntheticOptions plane;
  plane.coverage = Coverage::kBand;
  plane.band_deg = 0.0;
  plane.outlier_fraction = 0.0;
  Recording recording;
  recording.values = MakeSyntheticSamples(plane).field_ut;
  const ImuCalibration clean = CalibrateClean(recording.FieldUt());
  const Contaminated data = InjectGross(recording, GrossKind::kSpike, 0.02, clean, 8);
  for (bool auto_model : {false, true}) {
    CalibrateOptions options;
    options.auto_model = auto_model;
    const ImuCalibration result =
        CalibrateImu("0", data.field_ut, SampleCounts{data.field_ut.size(), 0, 0, 0}, options);
    EXPECT_FALSE(result.fit_ok);
    EXPECT_NE(result.status.message().find("plane"), std::string::npos) << result.status.message();
    if (auto_model) {
      EXPECT_EQ(result.status.message().find("--model=auto"), std::string::npos)
          << result.status.message();
    }
  }
}

// Item 4: a field below 1 nT in every sample is a unit or scale error, said as such (exit 2),
// before any check that would call it a plane.
TEST(RobustStartTest, FieldInTeslaReadAsMicroteslaIsDiagnosedAsAScaleError) {
  for (double tesla_per_ut : {1e-6, 1e-12}) {
    std::vector<Eigen::Vector3d> samples = SyntheticRecording(9).FieldUt();
    for (Eigen::Vector3d& m : samples) m *= tesla_per_ut;
    const ImuCalibration result = CalibrateClean(samples);
    EXPECT_EQ(result.status.code(), Status::Code::kBadInput) << result.status.message();
    EXPECT_NE(result.status.message().find("--input_scale"), std::string::npos);
    EXPECT_NE(result.status.message().find("tesla"), std::string::npos);
    EXPECT_EQ(result.status.message().find("plane"), std::string::npos);
  }
}

// The fallback: on a clean rotated ellipsoid the algebraic start's extents are min/max's.
TEST(RobustStartTest, AlgebraicStartMatchesTheExtremesOfACleanEllipsoid) {
  const std::vector<Eigen::Vector3d> samples = SyntheticRecording(10).FieldUt();
  RobustStart start;
  ASSERT_TRUE(FindRobustStart(samples, 10000, &start).ok());
  MinMaxCalibration algebraic, classic;
  ASSERT_TRUE(AlgebraicStart(samples, start, 10000, &algebraic));
  ASSERT_TRUE(ComputeMinMax(samples, &classic).ok());
  // 5,000 samples with 0.3 µT noise: the extremes of the noisy cloud lie about 3 noise σ
  // beyond the ellipsoid's, and the ellipsoid's centre is its own to well within that.
  EXPECT_LT((algebraic.offset_ut - classic.offset_ut).cwiseAbs().maxCoeff(), 3 * 0.3);
  EXPECT_LT((algebraic.scale_ut - classic.scale_ut).cwiseAbs().maxCoeff(), 5 * 0.3);
}

Recording QmcRecording() {
  Recording recording;
  // Raw counts, 30 counts per µT at the 8 G range (datasets/tomisuarez-qmc5883l/SOURCE.txt).
  EXPECT_TRUE(
      LoadRecording(std::string(IRONFIT_SOURCE_DIR) + "/datasets/tomisuarez-qmc5883l/samples.csv",
                    "tomisuarez-qmc5883l", 1.0, 1.0 / 30, &recording));
  return recording;
}

// The criterion on the noisiest bundled recording: a stuck x axis on 5 % of its rows
// biased the fit by 6 of its standard errors while its residuals stayed within the noise; the
// stuck-axis stage (solver/stuck_axis.h) leaves them out and counts them as outliers.
TEST(StuckAxisTest, NoisyRecordingWithStuckAxisAtFivePercentCalibratesAsIfAbsent) {
  const Recording recording = QmcRecording();
  ASSERT_FALSE(recording.values.empty());
  const ImuCalibration clean = CalibrateClean(recording.FieldUt());
  ASSERT_TRUE(clean.fit_ok) << clean.status.message();
  const RobustnessResult r = MeasureRobustness(recording, clean, GrossKind::kStuck, 0.05, 12);
  EXPECT_TRUE(r.pass) << "max |Δ|/σ " << r.max_z << ", outliers found " << r.found << " against "
                      << r.truth;
}

// Rule 1b of solver/stuck_axis.h: six rows of a 1139-row recording stuck at a value that the
// recording holds about three times naturally are too few for the count test, but each breaks
// the path of the turn on x alone. The clean recording, whose coarse sampling makes natural
// offsets of up to 18 noise steps, has no stuck value.
TEST(StuckAxisTest, AStuckValueTooRareToCountIsFoundByTheTurnsItBreaks) {
  Recording recording;
  ASSERT_TRUE(LoadRecording(std::string(IRONFIT_SOURCE_DIR) + "/datasets/wwr-magcal/samples.csv",
                            "wwr-magcal", 1.0, 0.15, &recording));
  EXPECT_EQ(FindStuckAxisSamples(recording.FieldUt()).count, 0u);
  const ImuCalibration clean = CalibrateClean(recording.FieldUt());
  ASSERT_TRUE(clean.fit_ok) << clean.status.message();
  const Contaminated stuck_rows = InjectGross(recording, GrossKind::kStuck, 0.005, clean, 12);
  ASSERT_EQ(stuck_rows.injected_count, 6u);
  const StuckAxisSamples stuck = FindStuckAxisSamples(stuck_rows.field_ut);
  ASSERT_EQ(stuck.values.size(), 1u);
  EXPECT_EQ(stuck.values[0].axis, 0);
  std::size_t injected_flagged = 0;
  for (std::size_t i = 0; i < stuck.stuck.size(); ++i) {
    injected_flagged += stuck.stuck[i] && stuck_rows.injected[i];
  }
  EXPECT_EQ(injected_flagged, 6u);
}

// A clean recording has no stuck axis, and neither has a device held still: there all three
// axes repeat (exactly, or within a count of noise), and the other axes do not move.
TEST(StuckAxisTest, CleanRecordingAndStationaryRunsAreNotFlagged) {
  const Recording recording = QmcRecording();
  ASSERT_FALSE(recording.values.empty());
  std::vector<Eigen::Vector3d> field_ut = recording.FieldUt();
  EXPECT_EQ(FindStuckAxisSamples(field_ut).count, 0u);
  const Eigen::Vector3d held_ut = field_ut[field_ut.size() / 2];
  std::mt19937_64 random(7);
  std::normal_distribution<double> one_count(0.0, 1.0);
  std::vector<Eigen::Vector3d> stationary_ut;
  for (int i = 0; i < 1000; ++i) {
    stationary_ut.push_back(held_ut);  // A logger reading faster than the sensor: exact repeats.
  }
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d noise_counts(std::round(one_count(random)), std::round(one_count(random)),
                                       std::round(one_count(random)));
    stationary_ut.push_back(held_ut + noise_counts * recording.ut_per_count);
  }
  field_ut.insert(field_ut.begin() + field_ut.size() / 2, stationary_ut.begin(),
                  stationary_ut.end());
  const StuckAxisSamples stuck = FindStuckAxisSamples(field_ut);
  EXPECT_EQ(stuck.count, 0u) << "a value of axis "
                             << (stuck.values.empty() ? -1 : stuck.values[0].axis);
}

}  // namespace
}  // namespace ironfit
