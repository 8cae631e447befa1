// `ironfit live --send=motioncal`: ironfit's calibration as the 68-byte binary packet that
// PJRC's MotionCal sends to a board ("Send Calibration"), so that a board running the NXP/PJRC
// sensor-fusion code stores it exactly as it stores MotionCal's own (docs/firmware.md,
// "MotionCal's calibration packet").
//
// The layout, from MotionCal's rawdata.c, send_calibration() and copy_lsb_first() (github:
// PaulStoffregen/MotionCal), read back by PJRC's NXPMotionSense (examples/CalibrateSensors/
// CalibrateSensors.ino receiveCalibration(), NXPMotionSense.cpp writeCalibration()) and by
// Adafruit's (Adafruit_AHRS examples/calibration/calibration.ino receiveCalibration(),
// Adafruit_Sensor_Calibration_EEPROM.cpp loadCalibration()):
//
//   byte  0..1   signature 117, 84 ('u', 'T')
//   byte  2..65  16 IEEE-754 binary32 floats, least significant byte first; float i at 2 + 4·i:
//     0..2   accelerometer offsets, g        (sent as 0: ironfit does not calibrate them)
//     3..5   gyroscope offsets, °/s          (sent as 0: ironfit does not calibrate them)
//     6..8   hard-iron offset V, µT          (ironfit's offset_ut)
//     9      field strength B, µT            (MotionCal's magcal.B)
//     10..15 soft-iron matrix W⁻¹, in the order (0,0), (1,1), (2,2), (0,1), (0,2), (1,2)
//   byte 66..67  CRC-16 of bytes 0..65, least significant byte first: MotionCal's crc16(),
//                reflected polynomial 0xA001 (0x8005), initial value 0xFFFF, no final XOR
//                (the catalogue's CRC-16/MODBUS). The receivers run it over all 68 bytes and
//                accept the packet when the result is 0.
//
// The soft-iron convention: the matrix is the correction, applied after the offset, and
// symmetric (only six values are sent; NXPMotionSense.h readMotionSensor() and
// Adafruit_Sensor_Calibration::calibrate() mirror them):
//   calibrated_ut = W⁻¹·(m_ut − V),   det W⁻¹ = 1,   |calibrated_ut| ≈ B
// (MotionCal's magcal.c fUpdateCalibration7EIG/10EIG normalise the ellipsoid matrix to unit
// determinant and take its square root). ironfit's soft_iron S has its own scale (|S·(m − b)| ≈
// radius_ut), so the packet carries W⁻¹ = S / det(S)^(1/3) and B = MeasuredFieldUt (radius_ut /
// det(S)^(1/3), solver/quality_gates.h): the board's calibrated vector is S·(m − b) divided by
// det(S)^(1/3), the same direction, of magnitude B. The fusion code reads only the direction
// (its field is DEFAULTB 50 µT, NXPMotionSense SensorFusion.cpp); B is stored and echoed back.
//
// m_ut is the field in the µT the board's library computes (MotionCal's Raw: lines at
// UT_PER_COUNT 0.1 µT, io/motioncal.h): the samples ironfit fitted must be in that unit.
#ifndef IRONFIT_REPORT_MOTIONCAL_PACKET_H_
#define IRONFIT_REPORT_MOTIONCAL_PACKET_H_

#include <cstddef>
#include <string>

#include "solver/calibration.h"

namespace ironfit {

inline constexpr std::size_t kMotionCalPacketBytes = 68;

// The 68 bytes above for the calibration, or "" when it cannot be sent: a value that is not
// finite or does not fit a float, a soft_iron that is not symmetric (the packet holds six of its
// nine values) or not of positive determinant, a radius that is not positive. A receiver keeps
// what it accepts (EEPROM), so no packet is better than one that would store nonsense.
std::string MotionCalCalibrationPacket(const Calibration& calibration);

}  // namespace ironfit

#endif  // IRONFIT_REPORT_MOTIONCAL_PACKET_H_
