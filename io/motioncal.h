// Reading MotionCal's serial stream: the `Raw:ax,ay,az,gx,gy,gz,mx,my,mz` lines that hobby
// boards print for PJRC's MotionCal (nine 16-bit integers: accelerometer 8192 counts/g,
// gyroscope 16 counts/(°/s), magnetometer 10 counts/µT, as MotionCal's imuread.h defines
// G_PER_COUNT, DEG_PER_SEC_PER_COUNT and UT_PER_COUNT, and its serialdata.c ascii_parse reads
// them). Raw: is the only sample line MotionCal reads: the `Uni:` lines Adafruit's calibration
// sketches print next to it (the same sample in m/s², rad/s, µT) are ignored by MotionCal and
// here, as are `Cal1:`/`Cal2:` (the calibration echoed back), banners and blank lines: all
// skipped and counted in SampleTable::other_lines.
//
// The table: the magnetometer in SampleTable::values as written (counts, with
// declared_ut_per_value 0.1), columns mx,my,mz; the accelerometer in g and the gyroscope in °/s
// in accel and gyro; each sample's line in first_line/lines (SampleTable::LineOf).
//
// A Raw: line that is no good (another number of fields than nine, a field that is not an
// integer or outside -32768..32767, bytes that are not UTF-8, a bare carriage return, or a Raw:
// that does not start its line) stops the read with "file:line: what is wrong", or under
// BadRows::kSkip is skipped, counted and listed. A last Raw: line without a line end is one cut
// off mid-line (serial logs often stop so) and is handled as a bad line. LF and CRLF line ends
// and a UTF-8 byte-order mark are accepted. The options' sensor value range (min_value,
// max_value, integers_only) is not applied: the values are MotionCal's 0.1 µT units, not the
// sensor's counts. Column options (--columns, --imu_column, --hofl_column, --accel_columns)
// are refused: the stream's fields are fixed.
#ifndef IRONFIT_IO_MOTIONCAL_H_
#define IRONFIT_IO_MOTIONCAL_H_

#include <string>
#include <string_view>

#include "common/status.h"
#include "io/samples_csv.h"

namespace ironfit {

// µT per magnetometer value of a Raw: line (MotionCal's UT_PER_COUNT).
inline constexpr double kMotionCalUtPerCount = 0.1;

// Whether a text that starts with `head` is a MotionCal stream (for --format=auto): the first
// line that looks like a sample is a Raw: line. Text lines before it (a board's banner) are
// fine, and so is a first line of numbers (the rest of a Raw: line the capture began in the
// middle of); a row of numbers before the first Raw: line otherwise makes it CSV.
bool LooksLikeMotionCal(std::string_view head);

Status ReadMotionCalText(std::string_view text, const std::string& source_name,
                         const SamplesCsvOptions& options, SampleTable* table);

}  // namespace ironfit

#endif  // IRONFIT_IO_MOTIONCAL_H_
