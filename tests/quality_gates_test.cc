// The quality gates: each fails past its limit and only then, a NaN fails, 0 turns a gate
// off, the measured field does not depend on the radius convention, and the command line
// exits 4 with every failed gate in the report and the JSON.
#include "solver/quality_gates.h"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/outcome.h"
#include "tests/cli_run.h"

namespace ironfit {
namespace {

// A calibrated IMU whose every gated value is given.
ImuCalibration Calibrated(double rms_percent, double coverage, double uncertainty_deg,
                          double field_ut, double offset_ut) {
  ImuCalibration imu;
  imu.fit_ok = true;
  imu.fit_residuals.rms_percent = rms_percent;
  imu.coverage.fraction = coverage;
  imu.fit.direction_uncertainty.max_deg = uncertainty_deg;
  imu.fit.calibration.soft_iron = Eigen::Matrix3d::Identity();
  imu.fit.calibration.radius_ut = field_ut;
  imu.fit.calibration.offset_ut = Eigen::Vector3d(offset_ut, 0, 0);
  return imu;
}

std::vector<std::string> Failed(const Verdict& verdict) {
  std::vector<std::string> failed;
  for (const GateResult& g : verdict.gates) {
    if (!g.passed) failed.push_back(g.gate);
  }
  return failed;
}

TEST(QualityGatesTest, EachGateFailsPastItsLimitOnly) {
  const QualityGates gates;  // The defaults.
  const Verdict good = ApplyQualityGates(Calibrated(1.0, 0.9, 0.1, 48.0, 30.0), gates);
  EXPECT_TRUE(good.pass);
  EXPECT_EQ(good.gates.size(), 6u);
  // At the limit passes; just past it fails, and only that gate.
  EXPECT_TRUE(ApplyQualityGates(Calibrated(3.0, 0.5, 0.5, 70.0, 400.0), gates).pass);
  const std::vector<std::pair<ImuCalibration, std::string>> cases = {
      {Calibrated(3.01, 0.9, 0.1, 48.0, 30.0), "max_rms_percent"},
      {Calibrated(1.0, 0.49, 0.1, 48.0, 30.0), "min_coverage"},
      {Calibrated(1.0, 0.9, 0.51, 48.0, 30.0), "max_direction_error_deg"},
      {Calibrated(1.0, 0.9, 0.1, 19.9, 30.0), "min_field_ut"},
      {Calibrated(1.0, 0.9, 0.1, 70.1, 30.0), "max_field_ut"},
      {Calibrated(1.0, 0.9, 0.1, 48.0, 400.1), "max_offset_ut"},
      {Calibrated(std::numeric_limits<double>::quiet_NaN(), 0.9, 0.1, 48.0, 30.0),
       "max_rms_percent"},
  };
  for (const auto& [imu, gate] : cases) {
    const Verdict verdict = ApplyQualityGates(imu, gates);
    EXPECT_FALSE(verdict.pass) << gate;
    EXPECT_EQ(Failed(verdict), std::vector<std::string>{gate});
  }
}

TEST(QualityGatesTest, ZeroTurnsAGateOffAndNoFitHasNoGates) {
  QualityGates off;
  off.max_rms_percent = 0.0;
  const Verdict verdict = ApplyQualityGates(Calibrated(50.0, 0.9, 0.1, 48.0, 30.0), off);
  EXPECT_TRUE(verdict.pass);
  EXPECT_EQ(verdict.gates.size(), 5u);
  ImuCalibration failed;
  EXPECT_TRUE(ApplyQualityGates(failed, QualityGates()).gates.empty());
  QualityGates bad;
  bad.min_coverage = 1.5;
  EXPECT_FALSE(bad.Check().ok());
  bad = QualityGates();
  bad.min_field_ut = 80.0;
  EXPECT_FALSE(bad.Check().ok());
}

// det S = 1 with radius R, or the same calibration scaled to --field_ut: one measured field.
TEST(QualityGatesTest, TheMeasuredFieldIsTheSameInBothRadiusConventions) {
  Calibration unit_det;
  unit_det.soft_iron = Eigen::Vector3d(1.1, 1.0, 1.0 / 1.1).asDiagonal();
  unit_det.radius_ut = 47.0;
  Calibration scaled = unit_det;
  const double c = 50.0 / 47.0;
  scaled.soft_iron *= c;
  scaled.radius_ut *= c;
  EXPECT_NEAR(MeasuredFieldUt(unit_det), 47.0, 1e-12);
  EXPECT_NEAR(MeasuredFieldUt(scaled), 47.0, 1e-12);
}

// A gate's failure (exit 4) ranks below bad input (2) and undetermined data (3), above success.
int WorseExitStatus(int a, int b) {
  return ExitStatus(Worse(OutcomeOfExitStatus(a), OutcomeOfExitStatus(b)));
}

TEST(QualityGatesTest, WorseExitStatusOrdersBadInputThenUndeterminedThenGates) {
  EXPECT_EQ(WorseExitStatus(0, 4), 4);
  EXPECT_EQ(WorseExitStatus(4, 3), 3);
  EXPECT_EQ(WorseExitStatus(3, 2), 2);
  EXPECT_EQ(WorseExitStatus(2, 4), 2);
  EXPECT_EQ(WorseExitStatus(0, 0), 0);
}

// The bundled recording passes the defaults (rms 2.41 %) and fails a 2 % gate: exit 4, the
// gate with value and limit in the report and the JSON, the calibration still written.
TEST(QualityGatesCliTest, AFailedGateIsExitFourWithItsValueAndLimit) {
  const std::string recording =
      std::string(IRONFIT_SOURCE_DIR) + "/datasets/wwr-magcal/samples.csv";
  const std::string json = testing::TempDir() + "/gates.json";
  const std::string out = testing::TempDir() + "/gates.txt";
  const std::string binary = IRONFIT_BINARY;
  int status = std::system(
      (binary + " fit --sensor=ak8963 " + recording + " >" + out + " 2>/dev/null").c_str());
  EXPECT_EQ(WEXITSTATUS(status), 0);
  EXPECT_NE(Slurp(out).find("quality gates: pass"), std::string::npos);
  status = std::system((binary + " fit --sensor=ak8963 --max_rms_percent=2 --json=" + json + " " +
                        recording + " >" + out + " 2>/dev/null")
                           .c_str());
  EXPECT_EQ(WEXITSTATUS(status), 4);
  const std::string report = Slurp(out);
  EXPECT_NE(report.find("quality gates: FAIL (exit 4)"), std::string::npos) << report;
  EXPECT_NE(report.find("max_rms_percent"), std::string::npos);
  const nlohmann::json file = nlohmann::json::parse(Slurp(json));
  const nlohmann::json& imu = file["imus"][0];
  EXPECT_EQ(imu["verdict"], "fail");
  ASSERT_EQ(imu["failed_gates"].size(), 1u);
  EXPECT_EQ(imu["failed_gates"][0]["gate"], "max_rms_percent");
  EXPECT_EQ(imu["failed_gates"][0]["limit"].get<double>(), 2.0);
  EXPECT_NEAR(imu["failed_gates"][0]["value"].get<double>(),
              imu["fit"]["residuals"]["rms_percent"].get<double>(), 1e-12);
  EXPECT_TRUE(imu.contains("fit"));
  status = std::system(
      (binary + " fit --sensor=ak8963 --min_coverage=2 " + recording + " >/dev/null 2>" + out)
          .c_str());
  EXPECT_EQ(WEXITSTATUS(status), 2);
  EXPECT_NE(Slurp(out).find("--min_coverage"), std::string::npos);
}

}  // namespace
}  // namespace ironfit
