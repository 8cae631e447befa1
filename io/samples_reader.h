// Reading a samples file of any format ironfit knows (--format): CSV (io/samples_csv.h),
// MotionCal's serial stream (io/motioncal.h) and PX4 ULog (io/ulog_samples.h). With
// SamplesFormat::kAuto the format is told by content: the ULog magic bytes, else MotionCal when
// the first line that looks like a sample is a `Raw:` line (io/motioncal.h LooksLikeMotionCal),
// else CSV. A file read as CSV that fails and looks like MotionCal's stream gets the CSV
// reader's message with a hint to --format=motioncal.
#ifndef IRONFIT_IO_SAMPLES_READER_H_
#define IRONFIT_IO_SAMPLES_READER_H_

#include <iosfwd>
#include <string>
#include <string_view>

#include "common/status.h"
#include "io/samples_csv.h"

namespace ironfit {

// "auto", "csv", "motioncal", "ulog"; false for any other name.
bool ParseSamplesFormat(const std::string& name, SamplesFormat* format);
const char* SamplesFormatName(SamplesFormat format);

// The format of a file that starts with `head` (its first bytes, as many as there are up to
// kFormatProbeBytes): never kAuto.
inline constexpr std::size_t kFormatProbeBytes = 1 << 16;
SamplesFormat DetectSamplesFormat(std::string_view head);

// Reads `bytes` (a whole file) in options.format, or the detected one. source_name is used in
// messages.
Status ReadSamplesBytes(std::string_view bytes, const std::string& source_name,
                        const SamplesCsvOptions& options, SampleTable* table);
// The same, from a stream (standard input, a pipe, a request body).
Status ReadSamplesStream(std::istream& in, const std::string& source_name,
                         const SamplesCsvOptions& options, SampleTable* table);
// The file at `path`, "-" for standard input; a file that changes while it is read is refused
// (io/file_bytes.h).
Status ReadSamplesFile(const std::string& path, const SamplesCsvOptions& options,
                       SampleTable* table);

}  // namespace ironfit

#endif  // IRONFIT_IO_SAMPLES_READER_H_
