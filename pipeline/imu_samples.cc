#include "pipeline/imu_samples.h"

#include <sstream>

#include "common/limits.h"
#include "common/parallel_for.h"

namespace ironfit {
namespace {

// "the AK8963's 16-bit output counts", "the HMC5883L's output counts at ±1.3 G (-4096 on
// overflow)": what the reader's range check names when a value is outside the register.
std::string RangeDescription(const SensorChain& chain) {
  const SensorSpec& spec = chain.spec();
  std::ostringstream out;
  if (chain.model() == SensorModel::kAk8963) {
    out << "the AK8963's " << chain.ak8963_bits() << "-bit output counts";
  } else if (chain.model() == SensorModel::kLis2mdl) {
    out << "the LIS2MDL's int16 output counts";
  } else {
    out << "the " << spec.chip << "'s ";
    const SensorRange* range = chain.range();
    if (range != nullptr && range->label[0] != '\0') out << range->label << " ";
    out << "output counts";
    if (spec.ranges_by_gauss) out << " at ±" << chain.range_gauss() << " G";
    if (spec.overflow_value != 0) out << " (" << spec.overflow_value << " on overflow)";
  }
  return out.str();
}

}  // namespace

std::optional<FirmwareOptions> FirmwareOptionsForSensor(const SensorChain& chain) {
  // The legacy firmware formula exists for the AK8963 (as the MPU9250's) and the LIS2MDL only:
  // for any other chip there is nothing to judge.
  if (chain.model() != SensorModel::kAk8963 && chain.model() != SensorModel::kLis2mdl) {
    return std::nullopt;
  }
  FirmwareOptions options;
  options.variant = chain.model() == SensorModel::kLis2mdl ? FirmwareVariant::kLis2mdl
                                                           : FirmwareVariant::kMpu9250;
  options.asa = chain.asa();
  options.sensitivity = static_cast<float>(chain.sensitivity_ut_per_lsb());
  options.ut_per_count = chain.adjustment() * chain.sensitivity_ut_per_lsb();
  return options;
}

SamplesCsvOptions CsvOptionsForSensor(const SensorChain& chain, SamplesCsvOptions options) {
  const SensorSpec& spec = chain.spec();
  options.find_overflow_column = spec.overflow_column != OverflowColumn::kNone;
  if (!chain.reads_counts()) {
    // No magnetometer reads 1e8 µT (the limit CalibrateImu applies too): beyond it the unit is
    // wrong. Refused here, the message names the line, and a run that writes files stops
    // before it writes any.
    const double limit = kMaxFieldUt / chain.sensitivity_ut_per_lsb();
    options.min_value = -limit;
    options.max_value = limit;
    std::ostringstream description;
    description << "beyond any magnetometer (" << kMaxFieldUt << " µT at "
                << chain.sensitivity_ut_per_lsb()
                << " µT per input unit): check --input_scale or --sensor";
    options.range_description = description.str();
  } else {
    options.integers_only = true;
    options.min_value = chain.min_raw();
    options.max_value = chain.max_raw();
    options.range_description = RangeDescription(chain);
  }
  return options;
}

std::vector<ImuSamples> SplitByImu(const SampleTable& table, const SensorChain& chain) {
  const bool by_imu = !table.imu.empty();
  std::vector<ImuSamples> imus(by_imu ? table.imu_names.size() : 1);
  if (by_imu) {
    for (std::size_t k = 0; k < imus.size(); ++k) imus[k].name = table.imu_names[k];
    for (uint32_t k : table.imu) ++imus[k].read;
  } else {
    imus[0].name = "0";
    imus[0].read = table.values.size();
  }
  for (ImuSamples& imu : imus) {
    imu.field_ut.reserve(imu.read);
    imu.rows.reserve(imu.read);
  }
  const bool flags = !table.overflow.empty();
  for (std::size_t i = 0; i < table.values.size(); ++i) {
    ImuSamples& imu = imus[by_imu ? table.imu[i] : 0];
    const Eigen::Vector3d& raw = table.values[i];
    if ((flags && table.overflow[i]) || chain.IsSaturated(raw)) {
      ++imu.saturated;
      continue;
    }
    imu.field_ut.push_back(chain.ToMicrotesla(raw));
    imu.rows.push_back(static_cast<uint32_t>(i));
  }
  return imus;
}

std::vector<ImuSamples> SplitByImu(SampleTable&& table, const SensorChain& chain) {
  if (!table.imu.empty()) return SplitByImu(static_cast<const SampleTable&>(table), chain);
  std::vector<ImuSamples> imus(1);
  ImuSamples& imu = imus[0];
  imu.name = "0";
  imu.read = table.values.size();
  imu.field_ut = std::move(table.values);
  table.values.clear();
  const bool flags = !table.overflow.empty();
  // Converted in place on all threads, the saturated ones marked; closed up after, on one
  // thread and only when some are saturated.
  std::vector<uint8_t> saturated(imu.read, 0);
  const int threads = ParallelThreads();
  const int workers = ParallelForThreads(imu.read, threads);
  std::vector<std::size_t> saturated_counts(workers, 0);
  ParallelFor(imu.read, threads, [&](int t, std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      Eigen::Vector3d& m = imu.field_ut[i];
      saturated[i] = (flags && table.overflow[i]) || chain.IsSaturated(m);
      saturated_counts[t] += saturated[i];
      m = chain.ToMicrotesla(m);
    }
  });
  for (std::size_t count : saturated_counts) imu.saturated += count;
  std::size_t kept = imu.read;
  if (imu.saturated > 0) {  // From here on samples are no longer rows: say which.
    kept = 0;
    imu.rows.reserve(imu.read - imu.saturated);
    for (std::size_t i = 0; i < imu.read; ++i) {
      if (saturated[i]) continue;
      imu.field_ut[kept++] = imu.field_ut[i];
      imu.rows.push_back(static_cast<uint32_t>(i));
    }
  }
  imu.field_ut.resize(kept);
  return imus;
}

}  // namespace ironfit
