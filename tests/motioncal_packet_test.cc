// MotionCal's calibration packet (report/motioncal_packet.h), read back by a decoder written
// here from the receiving side's source and not from ironfit's code:
//  PJRC NXPMotionSense, examples/CalibrateSensors/CalibrateSensors.ino receiveCalibration():
//    68 bytes starting 117, 84; crc = 0xFFFF, crc = _crc16_update(crc, b) over all 68 bytes,
//    accepted when crc == 0; NXPMotionSense.cpp writeCalibration() keeps float cal[16] from
//    byte 2 (memcpy on a little-endian MCU: least significant byte first).
//  Adafruit_AHRS examples/calibration/calibration.ino receiveCalibration(): the same check,
//    crc16_update: crc ^= a; 8 times { crc = (crc & 1) ? (crc >> 1) ^ 0xA001 : crc >> 1 }; then
//    mag_hardiron = offsets[6..8], mag_field = offsets[9], mag_softiron (row-major 3×3) =
//    offsets[10, 13, 14, 13, 11, 15, 14, 15, 12].
//  Adafruit_Sensor_Calibration::calibrate() (Adafruit_Sensor_Calibration.cpp), and alike
//    NXPMotionSense.h readMotionSensor(): m = raw·UT_PER_COUNT (0.1) − mag_hardiron, then
//    out_i = Σ_j mag_softiron[3i + j]·m_j, every step in float.
// MotionCal's convention (magcal.c: det W⁻¹ = 1, |W⁻¹·(m − V)| ≈ B) is checked on a calibration
// built from a chosen unit-determinant matrix, field and scale, so the expected values are the
// ones chosen, not the library's conversion computed again.
#include "report/motioncal_packet.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

namespace ironfit {
namespace {

constexpr double kFloatEpsilon = std::numeric_limits<float>::epsilon();  // 2^-23

// The receivers' crc16_update over the bytes, from 0xFFFF.
uint16_t ReceiverCrc(const std::string& bytes) {
  uint16_t crc = 0xFFFF;
  for (const char c : bytes) {
    crc ^= static_cast<uint8_t>(c);
    for (int i = 0; i < 8; ++i) {
      if (crc & 1) {
        crc = static_cast<uint16_t>((crc >> 1) ^ 0xA001);
      } else {
        crc = static_cast<uint16_t>(crc >> 1);
      }
    }
  }
  return crc;
}

// What the board keeps: float cal[16] from byte 2, each least significant byte first.
struct DecodedPacket {
  std::array<float, 16> cal{};
  float Softiron(int row, int col) const {  // Adafruit's mag_softiron[3·row + col].
    static constexpr int kIndex[9] = {10, 13, 14, 13, 11, 15, 14, 15, 12};
    return cal[kIndex[3 * row + col]];
  }
};

DecodedPacket Decode(const std::string& packet) {
  DecodedPacket decoded;
  for (int i = 0; i < 16; ++i) {
    uint32_t bits = 0;
    for (int byte = 0; byte < 4; ++byte) {
      bits |= static_cast<uint32_t>(static_cast<uint8_t>(packet[2 + 4 * i + byte])) << (8 * byte);
    }
    std::memcpy(&decoded.cal[i], &bits, sizeof(float));
  }
  return decoded;
}

// Adafruit_Sensor_Calibration::calibrate() on a raw Raw: line triple, in float as the board.
Eigen::Vector3f BoardCalibrated(const DecodedPacket& decoded, const Eigen::Vector3i& raw_counts) {
  const float ut_per_count = 0.1F;  // MotionCal's and NXPMotionSense's UT_PER_COUNT.
  float m[3];
  for (int j = 0; j < 3; ++j)
    m[j] = static_cast<float>(raw_counts[j]) * ut_per_count - decoded.cal[6 + j];
  Eigen::Vector3f out;
  for (int i = 0; i < 3; ++i) {
    out[i] = m[0] * decoded.Softiron(i, 0) + m[1] * decoded.Softiron(i, 1) +
             m[2] * decoded.Softiron(i, 2);
  }
  return out;
}

// A calibration built from MotionCal's quantities: W⁻¹ (symmetric, det 1, distinct
// off-diagonals so that a swapped pair shows), V and B, with ironfit's S = scale·W⁻¹ and
// radius_ut = scale·B.
struct KnownCalibration {
  Eigen::Matrix3d unit_soft_iron;
  Eigen::Vector3d offset_ut{12.3, -31.7, 7.9};
  double field_ut = 48.7;
  double scale = 1.37;
  Calibration calibration;

  KnownCalibration() {
    const Eigen::Matrix3d rotation = (Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()) *
                                      Eigen::AngleAxisd(-0.7, Eigen::Vector3d::UnitY()) *
                                      Eigen::AngleAxisd(0.25, Eigen::Vector3d::UnitX()))
                                         .toRotationMatrix();
    const Eigen::Vector3d axes(1.12, 0.95, 1.0 / (1.12 * 0.95));  // Product 1: det W⁻¹ = 1.
    unit_soft_iron = rotation * axes.asDiagonal() * rotation.transpose();
    calibration.offset_ut = offset_ut;
    calibration.soft_iron = scale * unit_soft_iron;
    calibration.radius_ut = scale * field_ut;
  }
};

// Float rounding of a value computed in double: half an ulp (2^-24 relative) for the rounding,
// plus the conversion's double arithmetic (~1e-15), within one float epsilon of the value.
void ExpectFloatOf(double expected, float actual, const char* what) {
  EXPECT_NEAR(actual, expected, kFloatEpsilon * std::abs(expected)) << what;
}

TEST(MotionCalPacketTest, IsSixtyEightBytesWithTheSignature) {
  const std::string packet = MotionCalCalibrationPacket(KnownCalibration().calibration);
  ASSERT_EQ(packet.size(), 68u);
  EXPECT_EQ(static_cast<uint8_t>(packet[0]), 117);
  EXPECT_EQ(static_cast<uint8_t>(packet[1]), 84);
  EXPECT_EQ(kMotionCalPacketBytes, 68u);
}

// The decoder's CRC is the catalogue's CRC-16/MODBUS: its check value for "123456789" (Greg
// Cook's CRC catalogue) is 0x4B37. Checks the test's own reader before it judges the packet.
TEST(MotionCalPacketTest, ReceiverCrcIsModbusCheckValue) {
  EXPECT_EQ(ReceiverCrc("123456789"), 0x4B37);
}

TEST(MotionCalPacketTest, CrcCoversBytesZeroToSixtyFiveLeastSignificantFirst) {
  const std::string packet = MotionCalCalibrationPacket(KnownCalibration().calibration);
  ASSERT_EQ(packet.size(), 68u);
  const uint16_t sent = static_cast<uint16_t>(static_cast<uint8_t>(packet[66]) |
                                              (static_cast<uint8_t>(packet[67]) << 8));
  EXPECT_EQ(ReceiverCrc(packet.substr(0, 66)), sent);  // MotionCal's send_calibration().
  EXPECT_EQ(ReceiverCrc(packet), 0);                   // The receivers' acceptance test.
}

// Every single-bit error is one a CRC-16 detects: each flipped bit of each byte, signature and
// CRC included, makes the receivers' check fail.
TEST(MotionCalPacketTest, EveryFlippedBitFailsTheCrc) {
  const std::string packet = MotionCalCalibrationPacket(KnownCalibration().calibration);
  ASSERT_EQ(packet.size(), 68u);
  ASSERT_EQ(ReceiverCrc(packet), 0);  // Whole, it passes: each failure below is the flip's.
  for (size_t byte = 0; byte < packet.size(); ++byte) {
    for (int bit = 0; bit < 8; ++bit) {
      std::string damaged = packet;
      damaged[byte] = static_cast<char>(damaged[byte] ^ (1 << bit));
      EXPECT_NE(ReceiverCrc(damaged), 0) << "byte " << byte << " bit " << bit;
    }
  }
}

TEST(MotionCalPacketTest, DecodesToTheCalibrationInMotionCalsConvention) {
  const KnownCalibration known;
  const std::string packet = MotionCalCalibrationPacket(known.calibration);
  ASSERT_EQ(packet.size(), 68u);
  const DecodedPacket decoded = Decode(packet);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(decoded.cal[i], 0.0F) << "accelerometer/gyroscope " << i;
  ExpectFloatOf(known.offset_ut.x(), decoded.cal[6], "hard iron x");
  ExpectFloatOf(known.offset_ut.y(), decoded.cal[7], "hard iron y");
  ExpectFloatOf(known.offset_ut.z(), decoded.cal[8], "hard iron z");
  ExpectFloatOf(known.field_ut, decoded.cal[9], "field strength");
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 3; ++col) {
      ExpectFloatOf(known.unit_soft_iron(row, col), decoded.Softiron(row, col), "soft iron");
    }
  }
}

// The board's formula on raw counts of points of the calibrated sphere gives Calibration::Apply
// divided by the scale the convention removes, det(S)^(1/3) (= known.scale), of magnitude B.
// Tolerance, float32: 0.1f, the subtraction, the six floats and the three products and two sums
// each round by at most half an ulp (about seven roundings, under 4·2^-23 relative) of terms of
// size |W⁻¹|∞·(|m|∞ + |V|∞); 8·2^-23 of that bounds it. A swapped soft-iron pair or a wrong
// sign moves a component by about |W⁻¹(0,1) − W⁻¹(0,2)|·|m| ≈ 5 µT, 10⁵ times more.
TEST(MotionCalPacketTest, BoardFormulaGivesApplyUpToTheConventionsScale) {
  const KnownCalibration known;
  const DecodedPacket decoded = Decode(MotionCalCalibrationPacket(known.calibration));
  const std::vector<Eigen::Vector3d> directions = {{1, 0, 0}, {0, -1, 0},    {0, 0, 1},
                                                   {1, 1, 1}, {-1, 2, -0.5}, {0.3, -0.8, -2}};
  for (const Eigen::Vector3d& direction : directions) {
    const Eigen::Vector3d on_sphere_ut = known.calibration.radius_ut * direction.normalized();
    const Eigen::Vector3d raw_ut = known.calibration.Unapply(on_sphere_ut);
    const Eigen::Vector3i raw_counts = (raw_ut / 0.1).array().round().cast<int>();
    const Eigen::Vector3d m_ut = raw_counts.cast<double>() * 0.1;
    const Eigen::Vector3d expected_ut = known.calibration.Apply(m_ut) / known.scale;
    const Eigen::Vector3f board_ut = BoardCalibrated(decoded, raw_counts);
    const double tolerance_ut =
        8.0 * kFloatEpsilon * known.unit_soft_iron.cwiseAbs().rowwise().sum().maxCoeff() *
        (m_ut.cwiseAbs().maxCoeff() + known.offset_ut.cwiseAbs().maxCoeff());
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(board_ut[i], expected_ut[i], tolerance_ut)
          << "direction " << direction.transpose();
    }
    // Counts round the sample by up to 0.05 µT an axis: the magnitude is B within that.
    EXPECT_NEAR(board_ut.cast<double>().norm(), known.field_ut, 0.1) << direction.transpose();
  }
}

// A calibration the packet cannot carry gives no packet rather than one a board would store.
TEST(MotionCalPacketTest, UnsendableCalibrationGivesNoPacket) {
  const Calibration good = KnownCalibration().calibration;
  std::vector<std::pair<const char*, Calibration>> cases;
  Calibration c = good;
  c.offset_ut.x() = std::nan("");
  cases.push_back({"NaN offset", c});
  c = good;
  c.offset_ut.y() = 1e39;  // Beyond FLT_MAX (3.4e38).
  cases.push_back({"offset beyond float", c});
  c = good;
  c.radius_ut = 0.0;
  cases.push_back({"zero radius", c});
  c = good;
  c.radius_ut = std::numeric_limits<double>::infinity();
  cases.push_back({"infinite radius", c});
  c = good;
  c.soft_iron(0, 1) += 0.01;
  cases.push_back({"asymmetric soft iron", c});
  c = good;
  c.soft_iron = Eigen::Vector3d(1.0, 1.0, -1.0).asDiagonal();
  cases.push_back({"negative determinant", c});
  c = good;
  c.soft_iron = Eigen::Matrix3d::Zero();
  cases.push_back({"singular soft iron", c});
  for (const auto& [what, calibration] : cases) {
    EXPECT_EQ(MotionCalCalibrationPacket(calibration), "") << what;
  }
  EXPECT_EQ(MotionCalCalibrationPacket(good).size(), 68u);  // The cases differ from it only so.
}

}  // namespace
}  // namespace ironfit
