// Calibrates a samples file with libironfit and prints the fit: the program of docs/library.md.
//   calibrate SAMPLES [SENSOR]      e.g. calibrate samples.csv ak8963
#include <ironfit/ironfit.h>

#include <cstdio>

int main(int argc, char** argv) {
  namespace api = ironfit::api;
  if (argc < 2) return std::fprintf(stderr, "usage: %s SAMPLES [SENSOR]\n", argv[0]), 2;
  api::Options options;
  if (argc > 2) options.Set("sensor", argv[2]);
  api::Samples samples;
  api::Result result;
  api::Status status = api::ReadSamples(argv[1], options, &samples);
  if (status.ok()) status = api::Calibrate(samples, options, &result);
  if (!status.ok())
    return std::fprintf(stderr, "%s\n", status.message().c_str()), status.exit_status();
  for (const api::ImuResult& imu : result.imus()) {
    if (!imu.fit_ok) {
      std::printf("IMU %s: %s\n", imu.imu.c_str(), imu.status.message().c_str());
      continue;
    }
    std::printf("IMU %s: %s, offset", imu.imu.c_str(), imu.verdict.c_str());
    for (int i = 0; i < 3; ++i)
      std::printf(" %.2f±%.2f", imu.offset_ut[i], imu.offset_stddev_ut[i]);
    std::printf(" µT, radius %.2f µT, rms %.3f µT, coverage %.0f %%\n", imu.radius_ut, imu.rms_ut,
                100 * imu.coverage);
  }
  return result.outcome().exit_status();
}
