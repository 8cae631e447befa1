// Bugs the fuzz targets in fuzz/ found, each pinned by a unit test of the fix. The inputs that
// found them are in fuzz/regressions/<target>/, which ctest replays through their targets'
// checks (fuzz/replay.cmake: the tests fuzz_regressions.<target>).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>
#include <vector>

#include "common/utf8.h"
#include "io/calibration_file.h"
#include "io/calibration_json.h"
#include "io/json_format.h"
#include "io/samples_csv.h"
#include "solver/ellipsoid_fit.h"
#include "solver/sphere_directions.h"
#include "tests/test_sphere.h"

namespace ironfit {
namespace {

// fit_pipeline_fuzzer, regressions/fit_pipeline_fuzzer/robust_soft_iron_not_positive_definite.csv:
// the robust stage ended with a soft iron of eigenvalues near 1, 1 and -1, `fit --json` wrote
// it as the outlier rule, and `apply` refused the file ("outlier_rule.calibration.soft_iron is
// singular or not positive definite"). The file now holds the positive-definite root of S²,
// which marks the same outliers.
TEST(FuzzRegressionsTest, AnIndefiniteRobustSoftIronIsWrittenAsTheSameRule) {
  const Calibration truth =
      DiagonalTruth(Eigen::Vector3d(20, -10, 35), Eigen::Vector3d(1.1, 0.95, 1.0), 48.0);
  std::vector<Eigen::Vector3d> samples = Distort(FibonacciSphere(400), truth);
  // Every fifth sample pushed outwards by 0..4 µT: some beyond the threshold, some not.
  for (std::size_t i = 0; i < samples.size(); i += 5) {
    const Eigen::Vector3d d = (samples[i] - truth.offset_ut).normalized();
    samples[i] += (4.0 * i / samples.size()) * d;
  }

  // The truth's S times a reflection through the plane normal to n, which commutes with S:
  // the same |S·d| everywhere, eigenvalues 1.1, 0.95 and -1.
  const Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
  const Eigen::Matrix3d reflection = Eigen::Matrix3d::Identity() - 2.0 * n * n.transpose();
  ImuCalibration imu;
  imu.imu = "0";
  imu.minmax_ok = true;
  imu.fit_ok = true;
  imu.samples.read = imu.samples.used = samples.size();
  imu.fit.calibration = truth;
  imu.fit.robust_calibration = truth;
  imu.fit.robust_calibration.soft_iron = truth.soft_iron * reflection;
  imu.fit.outlier_threshold_ut = 1.5;
  for (ResidualSpace space : {ResidualSpace::kMeasurement, ResidualSpace::kCalibrated}) {
    imu.fit.residual_space = space;
    std::vector<uint8_t> expected;
    const std::size_t outliers = OutliersByRule(samples, imu.fit.robust_calibration, space,
                                                imu.fit.outlier_threshold_ut, 1, &expected);
    ASSERT_GT(outliers, 10u);
    ASSERT_LT(outliers, 80u);

    CalibrationFile file;
    const Status status = ParseCalibrationFile(FormatJson(CalibrationToJson(SensorChain(), {imu})),
                                               "cal.json", &file);
    ASSERT_TRUE(status.ok()) << status.message();
    ASSERT_EQ(file.imus.size(), 1u);
    const Calibration& robust = file.imus[0].robust;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(robust.soft_iron);
    EXPECT_GT(eigen.eigenvalues().minCoeff(), 0.9);
    EXPECT_EQ(robust.soft_iron, robust.soft_iron.transpose());
    std::vector<uint8_t> marked;
    EXPECT_EQ(OutliersByRule(samples, robust, file.imus[0].residual_space,
                             file.imus[0].outlier_threshold_ut, 1, &marked),
              outliers);
    EXPECT_EQ(marked, expected);
  }

  // A positive-definite S is written exactly as it is.
  imu.fit.robust_calibration.soft_iron = truth.soft_iron;
  CalibrationFile file;
  ASSERT_TRUE(
      ParseCalibrationFile(FormatJson(CalibrationToJson(SensorChain(), {imu})), "cal.json", &file)
          .ok());
  EXPECT_EQ(file.imus[0].robust.soft_iron, truth.soft_iron);
}

// fit_pipeline_fuzzer, regressions/fit_pipeline_fuzzer/imu_id_not_utf8.csv: on the 0.2.0 reader
// an IMU id of bytes that are not UTF-8 (a Latin-1 "é", 0x80) reached the JSON file, and
// nlohmann::json's dump() threw type_error 316: `fit --json` aborted. The reader now refuses
// such ids; FormatJson no longer throws whatever a string holds, and should such bytes get past
// a reader it writes them visibly escaped (\xNN), never silently as U+FFFD.
TEST(FuzzRegressionsTest, JsonOfBytesThatAreNotUtf8IsWrittenNotThrown) {
  ImuCalibration imu;
  imu.imu = "caf\xE9";
  imu.status = Status::Undetermined("only 0 usable samples");
  CalibrationInput input;
  input.source = "\x80.csv";
  input.columns = {"x", "y", "z\xFF"};
  nlohmann::ordered_json document = CalibrationToJson(SensorChain(), {imu}, input);
  document["\xC3("] = "\xF0\x28\x8C\x28";  // A key too, and a truncated 4-byte sequence.
  std::string text;
  ASSERT_NO_THROW(text = FormatJson(document));
  EXPECT_TRUE(IsUtf8(text));
  const nlohmann::json parsed = nlohmann::json::parse(text);
  EXPECT_EQ(parsed["imus"][0]["imu"], "caf\\xe9");
  EXPECT_EQ(parsed["input"]["source"], "\\x80.csv");
  EXPECT_EQ(parsed["input"]["columns"][2], "z\\xff");
  EXPECT_TRUE(parsed.contains("\\xc3("));
  EXPECT_EQ(parsed["\\xc3("], "\\xf0(\\x8c(");
  EXPECT_EQ(text.find("\xEF\xBF\xBD"), std::string::npos) << "U+FFFD written";
  // Valid text, "µT" and all, is written as it is.
  EXPECT_EQ(FormatJson(nlohmann::ordered_json{{"unit", "µT"}}), "{\n  \"unit\": \"µT\"\n}\n");
  EXPECT_EQ(DumpJson(nlohmann::ordered_json{{"unit", "µT"}}), "{\"unit\":\"µT\"}");
}

// fit_pipeline_fuzzer, regressions/fit_pipeline_fuzzer/imu_id_is_a_surrogate.csv: the reader's
// own UTF-8 check let a UTF-16 surrogate (ED A0 80, U+D800) through as an IMU id; the text
// report then printed invalid UTF-8 and the JSON wrote U+FFFD, which no CSV id matches. The
// reader now uses the one strict rule (common/utf8.h) and refuses the id.
TEST(FuzzRegressionsTest, AnImuIdThatIsASurrogateIsRefused) {
  SamplesCsvOptions options;
  options.imu_column = "imu";
  std::istringstream in("imu,x,y,z\na,1,2,3\n\xED\xA0\x80,1,2,3\n");
  SampleTable table;
  const Status status = ReadSamplesCsv(in, "f.csv", options, &table);
  EXPECT_EQ(status.code(), Status::Code::kBadInput);
  EXPECT_EQ(status.message(),
            "f.csv:3: IMU id '\\xed\\xa0\\x80' in column 'imu' is not UTF-8 text (Latin-1? save "
            "the file as UTF-8)");
}

}  // namespace
}  // namespace ironfit
