// Reading MotionCal's serial stream: the `Raw:ax,ay,az,gx,gy,gz,mx,my,mz` lines that hobby
// boards print for MotionCal (accelerometer 8192 counts/g, gyroscope 16 counts/(°/s),
// magnetometer 10 counts/µT, as MotionCal's source defines them). Other lines (`Cal1:`,
// `Cal2:`, text) are skipped and counted in SampleTable::other_lines.
#ifndef IRONFIT_IO_MOTIONCAL_H_
#define IRONFIT_IO_MOTIONCAL_H_

#include <string>
#include <string_view>

#include "common/status.h"
#include "io/samples_csv.h"

namespace ironfit {

// Whether a text that starts with `head` is a MotionCal stream (for --format=auto).
bool LooksLikeMotionCal(std::string_view head);

Status ReadMotionCalText(std::string_view text, const std::string& source_name,
                         const SamplesCsvOptions& options, SampleTable* table);

}  // namespace ironfit

#endif  // IRONFIT_IO_MOTIONCAL_H_
