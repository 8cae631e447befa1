// Fuzzes the calibration-file reader that `ironfit apply` uses (ParseCalibrationFile,
// io/calibration_file.h) on any bytes as the file's text.
//
// Beyond "no crash, no leak, no undefined behaviour" it checks that
//  - every outcome is a Status: ok, or kBadInput with a message naming the file (a JSON error
//    or a member of the wrong type must never escape as an exception, which would abort);
//  - a file read without error holds what apply relies on: a sensor chain that
//    SensorChain::Create accepts, at least one IMU, IMU names that are distinct, and for each
//    IMU not marked as failed a fit and an outlier rule whose offsets are finite, whose
//    soft-iron matrices are symmetric positive definite and whose radii are finite and
//    positive, with a threshold that is positive (infinite: no rule); Find returns each IMU's
//    own entry.
#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz/fuzz_checks.h"
#include "io/calibration_file.h"

namespace ironfit {
namespace {

void CheckCalibration(const Calibration& c) {
  FUZZ_CHECK(c.offset_ut.allFinite());
  FUZZ_CHECK(c.soft_iron.allFinite());
  FUZZ_CHECK(std::isfinite(c.radius_ut) && c.radius_ut > 0.0);
  const double size = c.soft_iron.cwiseAbs().maxCoeff();
  FUZZ_CHECK(size > 0.0);
  FUZZ_CHECK((c.soft_iron - c.soft_iron.transpose()).cwiseAbs().maxCoeff() <= 1e-9 * size);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(c.soft_iron, Eigen::EigenvaluesOnly);
  FUZZ_CHECK(eigen.eigenvalues().minCoeff() > 0.0);
}

}  // namespace
}  // namespace ironfit

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  using namespace ironfit;
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::string source = "cal.json";
  CalibrationFile file;
  const Status status = ParseCalibrationFile(text, source, &file);
  fuzz::CheckStatus(status);
  if (!status.ok()) {
    FUZZ_CHECK(status.code() == Status::Code::kBadInput);
    FUZZ_CHECK(status.message().compare(0, source.size(), source) == 0);
    return 0;
  }
  FUZZ_CHECK(file.sensor.Check().ok());
  SensorChain chain;
  FUZZ_CHECK(SensorChain::Create(file.sensor, &chain).ok());
  FUZZ_CHECK(!file.imus.empty());
  for (const CalibrationFileImu& imu : file.imus) {
    FUZZ_CHECK(file.Find(imu.imu) == &imu);
    if (!imu.error.empty()) continue;
    CheckCalibration(imu.fit);
    FUZZ_CHECK(imu.outlier_threshold_ut > 0.0);
    if (std::isfinite(imu.outlier_threshold_ut)) CheckCalibration(imu.robust);
  }
  return 0;
}
