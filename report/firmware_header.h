// `ironfit fit --header=cal.h`: one C99 header for the firmware, with every IMU of a file, for
// every sensor of the registry (sensors/sensor_registry.h).
//
// It holds, every symbol under an `ironfit_`/`IRONFIT_` prefix:
//  1. AK8963 (as the MPU9250's) and LIS2MDL only, the chips whose firmware applies it: the
//     constants of the legacy firmware formula,
//       out[i] = (int16)((((float)raw[i] - offset[k][i]) / scale[k][i]) * sensitivity
//                        * factor[k][i] * avg[k]);
//     as ironfit_legacy_offset, _scale, _factor, _avg, _sensitivity, plus
//     ironfit_legacy_avg_adjusted for the corrected order (solver/firmware_judgement.h). The
//     short names of that line (offset, scale, factor, avg, sensitivity, avg_adjusted) collide
//     with firmware code, so they are declared, as aliases, only when the firmware defines
//     IRONFIT_LEGACY_NAMES before the include; then the line compiles unchanged. Other chips'
//     headers say why they have none.
//  2. LIS2MDL only: the int16 hard-iron offsets (and their six bytes) to write into the chip's
//     OFFSET_X_REG_L..OFFSET_Z_REG_H (0x45..0x4A), from the fit's offset
//     (report/lis2mdl_registers.h), with the min/max centre beside them for comparison.
//  3. ironfit's full fit: offset in µT (and in counts), soft-iron matrix, radius, and
//     `ironfit_calibrate(k, raw, out)`: for a counts sensor, raw register counts
//     (ironfit_raw_t: int16_t, or int32_t where the chip's codes do not fit, e.g. the 18-bit
//     MMC5983MA and the 24-bit RM3100; offset-binary codes as read) to calibrated µT through the
//     sensor chain, returning 0 for a saturated sample; for generic input, µT in and µT out.
//
// An IMU whose full fit failed keeps its legacy constants (when min/max worked) and gets
// ironfit_fit_ok[k] = 0, zero fit constants, and ironfit_calibrate returns 0 and writes 0, 0, 0
// for it: firmware must not mistake a missing calibration for a field. An IMU without even
// min/max gets ironfit_legacy_ok[k] = 0 and constants that make the legacy formula return 0.
//
// The C text is report/firmware_header_template.h.
#ifndef IRONFIT_REPORT_FIRMWARE_HEADER_H_
#define IRONFIT_REPORT_FIRMWARE_HEADER_H_

#include <ctime>
#include <string>
#include <vector>

#include "common/status.h"
#include "sensors/sensor_chain.h"
#include "solver/imu_calibration.h"

namespace ironfit {

// Ok when a header can be written for this sensor, which is every sensor now; callers ask
// it before reading any file, so that a sensor without one would be refused before a long fit.
Status CheckFirmwareHeaderSensor(const SensorChain& chain);

// The header for `results` (in file order: index k of the C arrays is results[k]), read from
// `source` through `chain`, made on `date` (free text for the comment, e.g. FormatUtcDate).
// The legacy constants come from ImuCalibration::firmware (CalibrateOptions::firmware set).
// Fails with kBadInput for no IMU; every other input gives a header that compiles (names and
// paths are escaped for C).
Status FormatFirmwareHeader(const std::string& source, const SensorChain& chain,
                            const std::vector<ImuCalibration>& results, const std::string& date,
                            std::string* header);

// "2025-01-31 12:34:56 UTC".
std::string FormatUtcDate(std::time_t time);

}  // namespace ironfit

#endif  // IRONFIT_REPORT_FIRMWARE_HEADER_H_
