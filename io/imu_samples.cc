#include "io/imu_samples.h"

namespace ironfit {

std::vector<ImuSamples> SplitByImu(const SampleTable& table, const SensorChain& chain) {
  const bool by_imu = !table.imu.empty();
  std::vector<ImuSamples> imus(by_imu ? table.imu_names.size() : 1);
  if (by_imu) {
    for (std::size_t k = 0; k < imus.size(); ++k) imus[k].name = table.imu_names[k];
  } else {
    imus[0].name = "0";
  }
  for (std::size_t i = 0; i < table.values.size(); ++i) {
    ImuSamples& imu = imus[by_imu ? table.imu[i] : 0];
    ++imu.read;
    const Eigen::Vector3d& raw = table.values[i];
    const bool overflow = !table.overflow.empty() && table.overflow[i];
    if (overflow || chain.IsSaturated(raw)) {
      ++imu.saturated;
      continue;
    }
    imu.field_ut.push_back(chain.ToMicrotesla(raw));
    imu.raw.push_back(raw);
    imu.lines.push_back(table.lines[i]);
  }
  return imus;
}

}  // namespace ironfit
