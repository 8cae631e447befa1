// `ironfit fit --ardupilot=FILE.parm` and `--px4=FILE.params`: the full fit of each IMU as the
// compass parameters of an autopilot, in that autopilot's units, signs and order of operations
// (docs/firmware.md, "ArduPilot parameters" and "PX4 parameters").
//
// ironfit's calibration is calibrated_ut = S·(m_ut − b_ut), |calibrated_ut| = radius_ut, where
// m_ut is the sample through the sensor chain. An autopilot's driver hands its calibration the
// same field in its own unit (ArduPilot milligauss = 10·µT, PX4 gauss = 0.01·µT), so:
//
//  ArduPilot (libraries/AP_Compass/AP_Compass_Backend.cpp, AP_Compass_Backend::correct_field):
//    corrected_mG = M·((raw_mG + OFS)·SCALE),
//    M = [[DIA.x, ODI.x, ODI.y], [ODI.x, DIA.y, ODI.z], [ODI.y, ODI.z, DIA.z]].
//    OFS = −10·b (ArduPilot adds its offset), SCALE = det(S)^(1/3), M = S / SCALE: M keeps the
//    shape (det M = 1, diagonal near 1, as ArduPilot's own calibrator's) and SCALE the size, so
//    corrected_mG = 10·S·(m − b), of magnitude 10·radius_ut. Refused (kBadInput, naming the
//    parameter, its value and the limit) where ArduPilot would reject or ignore it:
//    CompassCalibrator::fit_acceptable (libraries/AP_Compass/CompassCalibrator.cpp) wants
//    |OFS| < COMPASS_OFFS_MAX (default AP_COMPASS_OFFSETS_MAX_DEFAULT = 1800 mG), 0.2 < DIA < 5,
//    |ODI| < 1 and a sphere radius |M·(raw + OFS)| of FIELD_RADIUS_MIN..MAX = 150..950 mG;
//    correct_field ignores a SCALE outside COMPASS_MIN..MAX_SCALE_FACTOR = 1/1.5..1.5
//    (Compass::have_scale_factor); the arming check refuses a field outside
//    AP_ARMING_COMPASS_MAGFIELD_MIN..MAX = 185..875 mG (libraries/AP_Arming/AP_Arming.cpp).
//    ArduPilot corrects after rotating into the vehicle's frame (accumulate_sample calls
//    rotate_field first), so the parameters hold in the frame of the samples: that frame.
//
//  PX4 (src/lib/sensor_calibration/Magnetometer.hpp, calibration::Magnetometer::Correct):
//    corrected_gauss = R·(S_px4·(raw_gauss − OFF)), S_px4 diagonal CAL_MAGn_{X,Y,Z}SCALE and
//    off-diagonals CAL_MAGn_{X,Y,Z}ODIAG = S(0,1), S(0,2), S(1,2) (Magnetometer::
//    set_offdiagonal). OFF = 0.01·b, S_px4 = S: corrected_gauss = 0.01·S·(m − b). R, the
//    rotation to the body frame, is CAL_MAGn_ROT and the board's: left as the vehicle has it,
//    as is CAL_MAGn_PRIO. CAL_MAGn_ID is written when the input gave the IMU's device id (ULog
//    sensor_mag.device_id): PX4 finds a sensor's calibration slot by it. PX4 refuses a
//    non-positive scale (Magnetometer::set_scale); it only warns of an offset over 1.3 gauss.
//
// Which IMU is which compass: by default IMU k of the file (in file order) is ArduPilot's
// compass k+1 (COMPASS_OFS_, OFS2_, OFS3_) and PX4's CAL_MAGk; compass_index N (1-based) names
// the only IMU of a file compass N, or picks the N-th IMU of a file with several as compass N.
#ifndef IRONFIT_REPORT_AUTOPILOT_PARAMS_H_
#define IRONFIT_REPORT_AUTOPILOT_PARAMS_H_

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "common/status.h"
#include "solver/calibration.h"
#include "solver/imu_calibration.h"

namespace ironfit {

// ArduPilot keeps three compasses' calibrations, PX4 four (Magnetometer::MAX_SENSOR_COUNT).
inline constexpr int kArdupilotCompasses = 3;
inline constexpr int kPx4Magnetometers = 4;

struct AutopilotParamsOptions {
  int compass_index = 0;  // 0: one block per IMU; N ≥ 1: compass N only (see above).
  std::string source;     // How the comment names the samples.
  std::string date;       // When the file was made (FormatUtcDate).
  // Per IMU (results' order): the device id from the input, −1 where it had none; may be empty.
  std::vector<int64_t> device_ids;
};

// Before any file is read: compass_index fits the autopilots asked for (0..3 for ArduPilot,
// 0..4 for PX4).
Status CheckCompassIndex(int compass_index, bool ardupilot, bool px4);

// One compass's ArduPilot parameters, mapped as above.
struct ArdupilotCompass {
  Eigen::Vector3d offsets_mg = Eigen::Vector3d::Zero();    // COMPASS_OFS_X/Y/Z.
  Eigen::Vector3d diagonals = Eigen::Vector3d::Ones();     // COMPASS_DIA_X/Y/Z.
  Eigen::Vector3d offdiagonals = Eigen::Vector3d::Zero();  // COMPASS_ODI_X/Y/Z.
  double scale = 1.0;                                      // COMPASS_SCALE.
};

// The mapping, and the refusal of what ArduPilot would reject (the parameter's name for
// compass `compass` (1..3), its value and ArduPilot's limit).
Status ArdupilotCompassOf(const Calibration& calibration, int compass, ArdupilotCompass* params);

// The .parm text (MAVProxy's `param save` layout, which Mission Planner also loads): comment
// lines starting with '#', then one "NAME VALUE" line per parameter. Fails when a chosen IMU has
// no fit or ArduPilot would reject its calibration; nothing is then made.
Status FormatArdupilotParams(const std::vector<ImuCalibration>& results,
                             const AutopilotParamsOptions& options, std::string* text);

// The QGroundControl .params text: '#' comment lines, then one line per parameter of five
// tab-separated fields: vehicle id (1), component id (1), name, value, MAV_PARAM_TYPE (9 for a
// float, 6 for CAL_MAGn_ID's int32). Fails as FormatArdupilotParams does.
Status FormatPx4Params(const std::vector<ImuCalibration>& results,
                       const AutopilotParamsOptions& options, std::string* text);

}  // namespace ironfit

#endif  // IRONFIT_REPORT_AUTOPILOT_PARAMS_H_
