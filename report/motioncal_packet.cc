// MotionCal's calibration packet (report/motioncal_packet.h has the layout and its sources):
// ironfit's calibration moved to MotionCal's soft-iron convention and written byte by byte.
#include "report/motioncal_packet.h"

#include <Eigen/Core>
#include <Eigen/LU>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "solver/quality_gates.h"

namespace ironfit {
namespace {

constexpr unsigned char kSignature[2] = {117, 84};
constexpr int kFloats = 16;
// Above this (relative to |S|) the two halves of soft_iron disagree by more than its sums'
// rounding: a matrix the six sent values cannot stand for.
constexpr double kSymmetryTolerance = 1e-9;

// MotionCal's crc16() (rawdata.c), bit by bit: CRC-16/MODBUS. By hand because none of the
// project's libraries has a CRC-16 (zlib's is CRC-32); Boost.CRC would be a new dependency for
// these eight lines.
uint16_t Crc16Modbus(const std::string& bytes) {
  uint16_t crc = 0xFFFF;
  for (const char byte : bytes) {
    crc ^= static_cast<unsigned char>(byte);
    for (int bit = 0; bit < 8; ++bit) {
      crc =
          (crc & 1) ? static_cast<uint16_t>((crc >> 1) ^ 0xA001) : static_cast<uint16_t>(crc >> 1);
    }
  }
  return crc;
}

// copy_lsb_first() (rawdata.c): the float's binary32 bits, least significant byte first,
// whatever the byte order of this machine.
void AppendFloatLsbFirst(float value, std::string* packet) {
  uint32_t bits = 0;
  static_assert(sizeof(bits) == sizeof(value) && std::numeric_limits<float>::is_iec559,
                "the packet's floats are IEEE-754 binary32");
  std::memcpy(&bits, &value, sizeof(bits));
  for (int shift = 0; shift < 32; shift += 8) packet->push_back(static_cast<char>(bits >> shift));
}

bool FitsFloat(double value) {
  return std::isfinite(value) && std::abs(value) <= std::numeric_limits<float>::max();
}

// The sixteen floats in packet order, in MotionCal's convention, or false when the calibration
// cannot be sent (see the header).
bool MotionCalFloats(const Calibration& calibration, std::array<double, kFloats>* floats) {
  const Eigen::Matrix3d& soft_iron = calibration.soft_iron;
  if (!soft_iron.allFinite() || !calibration.offset_ut.allFinite()) return false;
  if (!(calibration.radius_ut > 0.0)) return false;
  if ((soft_iron - soft_iron.transpose()).norm() > kSymmetryTolerance * soft_iron.norm()) {
    return false;
  }
  const double determinant = soft_iron.determinant();
  if (!(determinant > 0.0)) return false;
  // W⁻¹ = S / det(S)^(1/3): det W⁻¹ = 1, as MotionCal's magcal.c normalises its own.
  const Eigen::Matrix3d unit_soft_iron =
      (soft_iron + soft_iron.transpose()) / (2.0 * std::cbrt(determinant));
  floats->fill(0.0);  // Accelerometer and gyroscope offsets (0..5): ironfit has none.
  for (int axis = 0; axis < 3; ++axis) (*floats)[6 + axis] = calibration.offset_ut[axis];
  (*floats)[9] = MeasuredFieldUt(calibration);
  (*floats)[10] = unit_soft_iron(0, 0);
  (*floats)[11] = unit_soft_iron(1, 1);
  (*floats)[12] = unit_soft_iron(2, 2);
  (*floats)[13] = unit_soft_iron(0, 1);
  (*floats)[14] = unit_soft_iron(0, 2);
  (*floats)[15] = unit_soft_iron(1, 2);
  for (const double value : *floats) {
    if (!FitsFloat(value)) return false;
  }
  return true;
}

}  // namespace

std::string MotionCalCalibrationPacket(const Calibration& calibration) {
  std::array<double, kFloats> floats;
  if (!MotionCalFloats(calibration, &floats)) return "";
  std::string packet(reinterpret_cast<const char*>(kSignature), sizeof(kSignature));
  for (const double value : floats) AppendFloatLsbFirst(static_cast<float>(value), &packet);
  const uint16_t crc = Crc16Modbus(packet);  // Over the signature too, as send_calibration().
  packet.push_back(static_cast<char>(crc & 0xFF));
  packet.push_back(static_cast<char>(crc >> 8));
  return packet;
}

}  // namespace ironfit
