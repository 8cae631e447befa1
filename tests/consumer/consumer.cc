// A program built outside ironfit's tree against an installed prefix (tests/install_test.sh):
// calibrates SAMPLES with the options given as NAME=VALUE, writes the calibration file to JSON
// and prints each IMU's numbers at full precision, for the test to compare with `ironfit fit`.
//   consumer SAMPLES JSON [NAME=VALUE ...]
#include <ironfit/ironfit.h>

#include <cstdio>
#include <fstream>
#include <string>

namespace api = ironfit::api;

namespace {

void Print(const char* name, const api::Vector3& vector) {
  std::printf("%s", name);
  for (double value : vector) std::printf(" %.17g", value);
  std::printf("\n");
}

void Print(const char* name, const api::Matrix3& matrix) {
  std::printf("%s", name);
  for (const api::Vector3& row : matrix) {
    for (double value : row) std::printf(" %.17g", value);
  }
  std::printf("\n");
}

void PrintImu(const api::ImuResult& imu) {
  std::printf("imu %s\nfit_ok %d\nverdict %s\n", imu.imu.c_str(), imu.fit_ok ? 1 : 0,
              imu.verdict.c_str());
  if (imu.minmax.ok) Print("minmax_offset_ut", imu.minmax.offset_ut);
  if (!imu.fit_ok) return;
  Print("offset_ut", imu.offset_ut);
  Print("soft_iron", imu.soft_iron);
  std::printf("radius_ut %.17g\n", imu.radius_ut);
  Print("offset_stddev_ut", imu.offset_stddev_ut);
  Print("soft_iron_stddev", imu.soft_iron_stddev);
  std::printf("radius_stddev_ut %.17g\nrms_ut %.17g\ncoverage %.17g\n", imu.radius_stddev_ut,
              imu.rms_ut, imu.coverage);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s SAMPLES JSON [NAME=VALUE ...]\n", argv[0]);
    return 2;
  }
  api::Options options;
  for (int k = 3; k < argc; ++k) {
    const std::string option = argv[k];
    const std::size_t equals = option.find('=');
    if (equals == std::string::npos) {
      std::fprintf(stderr, "not NAME=VALUE: %s\n", argv[k]);
      return 2;
    }
    options.Set(option.substr(0, equals), option.substr(equals + 1));
  }
  api::Samples samples;
  api::Result result;
  api::Status status = api::ReadSamples(argv[1], options, &samples);
  if (status.ok()) status = api::Calibrate(samples, options, &result);
  if (status.ok()) status = result.Write({argv[2]});
  if (!status.ok()) {
    std::fprintf(stderr, "consumer: %s\n", status.message().c_str());
    return status.exit_status();
  }
  std::printf("version %s\nverdict %s\n", api::Version().c_str(), result.verdict().c_str());
  for (const api::ImuResult& imu : result.imus()) PrintImu(imu);
  return result.outcome().exit_status();
}
