#include "pipeline/spaced_samples.h"

#include <vector>

#include "solver/sample_spacing.h"

namespace ironfit {

namespace {

// The rows of `rows` whose `keep` is 1, in order (an empty member stays empty).
template <typename T>
void KeepRows(const std::vector<uint8_t>& keep, std::vector<T>* rows) {
  if (rows->empty()) return;
  std::size_t out = 0;
  for (std::size_t k = 0; k < keep.size(); ++k) {
    if (keep[k]) (*rows)[out++] = (*rows)[k];
  }
  rows->resize(out);
}

}  // namespace

int64_t KeepSpacedSamples(double spacing_ut, const SensorChain& chain, SampleTable* table) {
  if (spacing_ut <= 0.0 || table->values.empty()) return 0;
  const std::size_t rows = table->values.size();
  std::vector<SampleSpacing> spacings(std::max<std::size_t>(1, table->imu_names.size()),
                                      SampleSpacing(spacing_ut));
  std::vector<uint8_t> keep(rows, 0);
  int64_t dropped = 0;
  for (std::size_t k = 0; k < rows; ++k) {
    const std::size_t imu = table->imu.empty() ? 0 : table->imu[k];
    keep[k] = spacings[imu].Keep(chain.ToMicrotesla(table->values[k]));
    dropped += !keep[k];
  }
  if (dropped == 0) return 0;
  if (table->lines.empty()) {  // Consecutive lines: made explicit, as the kept ones are not.
    table->lines.resize(rows);
    for (std::size_t k = 0; k < rows; ++k) table->lines[k] = table->first_line + k;
  }
  KeepRows(keep, &table->values);
  KeepRows(keep, &table->lines);
  KeepRows(keep, &table->imu);
  KeepRows(keep, &table->overflow);
  KeepRows(keep, &table->accel);
  KeepRows(keep, &table->gyro);
  return dropped;
}

}  // namespace ironfit
