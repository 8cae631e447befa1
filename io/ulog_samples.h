// Reading the magnetometer samples of a PX4 ULog file (.ulg): the log is read and checked by
// io/ulog_reader.h, then the data of one topic becomes a SampleTable.
//
// The topic (SamplesCsvOptions::topic, --topic): by default sensor_mag when the log has its
// data, else sensor_combined when its format has magnetometer_ga (logs from before sensor_mag
// existed), else a message listing the magnetometer topics the log has, or saying it has none.
// A magnetometer topic is one whose format has a number array `magnetometer_ga[3]`, or number
// fields x, y and z with "mag" in the topic's name; --topic may name any of them (e.g.
// vehicle_magnetometer, which PX4 logs already calibrated). Both hold gauss (PX4's msg files:
// sensor_mag "x ... in Gauss", "magnetometer_ga"), so the values are kept as written, in gauss,
// with declared_ut_per_value = 100; columns are named as pyulog's ulog2csv names them (x, y, z
// or magnetometer_ga[0..2]), so that a CSV export reads with the same calibration file.
//
// Each instance is its own IMU, named "TOPIC.MULTI_ID" and, when the format has a device_id,
// " (device_id N)": e.g. "sensor_mag.0 (device_id 396825)". A different device_id under the
// same multi_id is another sensor, hence another IMU.
// Lines: a sample's "line" is its 1-based number among the topic's data messages in file order
// (all instances together): first_line = 1 and consecutive, unless --bad_rows=skip left some
// out. Messages about a data message give its byte offset as well.
// With sensor_combined, accelerometer_m_s2[3] (m/s²) and gyro_rad[3] (rad/s) come from the same
// message, one for one, into SampleTable::accel and gyro; sensor_mag has neither.
#ifndef IRONFIT_IO_ULOG_SAMPLES_H_
#define IRONFIT_IO_ULOG_SAMPLES_H_

#include <string>
#include <string_view>

#include "common/status.h"
#include "io/samples_csv.h"

namespace ironfit {

// Whether bytes start with the ULog file magic (for --format=auto).
bool LooksLikeUlog(std::string_view head);

// The magnetometer samples of the log `bytes`; source_name is used in messages. The CSV column
// options (columns, imu_column, overflow_column, accel_columns) do not apply and are refused.
Status ReadUlogSamples(std::string_view bytes, const std::string& source_name,
                       const SamplesCsvOptions& options, SampleTable* table);

}  // namespace ironfit

#endif  // IRONFIT_IO_ULOG_SAMPLES_H_
