// Reading the magnetometer samples of a PX4 ULog file (.ulg).
#ifndef IRONFIT_IO_ULOG_SAMPLES_H_
#define IRONFIT_IO_ULOG_SAMPLES_H_

#include <string>
#include <string_view>

#include "common/status.h"
#include "io/samples_csv.h"

namespace ironfit {

// Whether bytes start with the ULog file magic (for --format=auto).
bool LooksLikeUlog(std::string_view head);

Status ReadUlogSamples(std::string_view bytes, const std::string& source_name,
                       const SamplesCsvOptions& options, SampleTable* table);

}  // namespace ironfit

#endif  // IRONFIT_IO_ULOG_SAMPLES_H_
