// A writer of PX4 ULog files in memory, for tests and the fuzz corpus: each message as PX4's
// "ULog File Format" (docs.px4.io, dev_log/ulog_file_format) lays it out, little-endian, and
// the offset of each message start, so that a test can cut a log at or inside a message.
// It writes what it is told, checks nothing: hostile logs are made with it too.
#ifndef IRONFIT_TESTS_ULOG_WRITER_H_
#define IRONFIT_TESTS_ULOG_WRITER_H_

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace ironfit {

// Bytes of a message body or of a data record, appended little-endian.
class UlogBytes {
 public:
  UlogBytes& U8(uint8_t v) { return Int(v, 1); }
  UlogBytes& U16(uint16_t v) { return Int(v, 2); }
  UlogBytes& U32(uint32_t v) { return Int(v, 4); }
  UlogBytes& U64(uint64_t v) { return Int(v, 8); }
  UlogBytes& F32(float v) {
    uint32_t bits;
    std::memcpy(&bits, &v, sizeof(bits));
    return U32(bits);
  }
  UlogBytes& F64(double v) {
    uint64_t bits;
    std::memcpy(&bits, &v, sizeof(bits));
    return U64(bits);
  }
  UlogBytes& Text(const std::string& text) {
    bytes_ += text;
    return *this;
  }
  UlogBytes& Zeros(std::size_t n) {
    bytes_.append(n, '\0');
    return *this;
  }
  const std::string& str() const { return bytes_; }

 private:
  UlogBytes& Int(uint64_t v, int width) {
    for (int i = 0; i < width; ++i) bytes_ += static_cast<char>((v >> (8 * i)) & 0xff);
    return *this;
  }
  std::string bytes_;
};

class UlogWriter {
 public:
  // The 16-byte header: magic, version, start time (µs).
  explicit UlogWriter(uint8_t version = 1, uint64_t start_time_us = 1000) {
    bytes_ = std::string("ULog\x01\x12\x35", 7);
    bytes_ += static_cast<char>(version);
    bytes_ += UlogBytes().U64(start_time_us).str();
  }

  // A message with any type byte and body; its size field is the body's, unless `size` says
  // another (a corrupt size).
  UlogWriter& Message(uint8_t type, const std::string& body, int size = -1) {
    offsets_.push_back(bytes_.size());
    const uint16_t declared = static_cast<uint16_t>(size < 0 ? body.size() : size);
    bytes_ += UlogBytes().U16(declared).U8(type).str();
    bytes_ += body;
    return *this;
  }

  // 'B': compat and incompat flags (byte 0 of each), three appended offsets, `extra` bytes
  // more (a later version's fields, to be ignored).
  UlogWriter& FlagBits(uint8_t compat0 = 0, uint8_t incompat0 = 0,
                       std::vector<uint64_t> appended = {0, 0, 0}, std::size_t extra = 0) {
    UlogBytes body;
    body.U8(compat0).Zeros(7).U8(incompat0).Zeros(7);
    for (uint64_t offset : appended) body.U64(offset);
    body.Zeros(extra);
    flag_bits_at_ = bytes_.size();
    return Message('B', body.str());
  }
  // Sets appended_offsets[index] of the flag bits message to `offset`.
  void SetAppendedOffset(int index, uint64_t offset) {
    const std::string bits = UlogBytes().U64(offset).str();
    bytes_.replace(flag_bits_at_ + 3 + 16 + 8 * index, 8, bits);
  }

  UlogWriter& Format(const std::string& text) { return Message('F', text); }
  UlogWriter& Info(const std::string& key, const std::string& value) {
    return Message('I', UlogBytes().U8(static_cast<uint8_t>(key.size())).Text(key + value).str());
  }
  UlogWriter& InfoMultiple(bool continued, const std::string& key, const std::string& value) {
    return Message(
        'M',
        UlogBytes().U8(continued).U8(static_cast<uint8_t>(key.size())).Text(key + value).str());
  }
  UlogWriter& Parameter(const std::string& name, int32_t value) {
    const std::string key = "int32_t " + name;
    return Message('P', UlogBytes()
                            .U8(static_cast<uint8_t>(key.size()))
                            .Text(key)
                            .U32(static_cast<uint32_t>(value))
                            .str());
  }
  UlogWriter& DefaultParameter(uint8_t types, const std::string& name, float value) {
    const std::string key = "float " + name;
    return Message(
        'Q', UlogBytes().U8(types).U8(static_cast<uint8_t>(key.size())).Text(key).F32(value).str());
  }
  UlogWriter& AddLogged(uint8_t multi_id, uint16_t msg_id, const std::string& topic) {
    return Message('A', UlogBytes().U8(multi_id).U16(msg_id).Text(topic).str());
  }
  UlogWriter& RemoveLogged(uint16_t msg_id) { return Message('R', UlogBytes().U16(msg_id).str()); }
  UlogWriter& Data(uint16_t msg_id, const UlogBytes& record) {
    return Message('D', UlogBytes().U16(msg_id).Text(record.str()).str());
  }
  UlogWriter& Logging(uint8_t level, uint64_t time_us, const std::string& text) {
    return Message('L', UlogBytes().U8(level).U64(time_us).Text(text).str());
  }
  UlogWriter& LoggingTagged(uint8_t level, uint16_t tag, uint64_t time_us,
                            const std::string& text) {
    return Message('C', UlogBytes().U8(level).U16(tag).U64(time_us).Text(text).str());
  }
  UlogWriter& Sync() {
    return Message(
        'S',
        UlogBytes().U8(0x2f).U8(0x73).U8(0x13).U8(0x20).U8(0x25).U8(0x0c).U8(0xbb).U8(0x12).str());
  }
  UlogWriter& Dropout(uint16_t ms) { return Message('O', UlogBytes().U16(ms).str()); }
  // Raw bytes, not a message: a cut-off message before appended data.
  UlogWriter& Raw(const std::string& bytes) {
    bytes_ += bytes;
    return *this;
  }

  const std::string& bytes() const { return bytes_; }
  std::size_t size() const { return bytes_.size(); }
  // Where each message starts, in order (the header is not a message).
  const std::vector<std::size_t>& message_offsets() const { return offsets_; }

 private:
  std::string bytes_;
  std::size_t flag_bits_at_ = 0;
  std::vector<std::size_t> offsets_;
};

// PX4's sensor_mag format as the bundled logs have it (datasets/px4-ulog), and one record.
inline constexpr char kSensorMagFormat[] =
    "sensor_mag:uint64_t timestamp;uint64_t timestamp_sample;uint32_t device_id;float x;float "
    "y;float z;float temperature;uint32_t error_count;";
inline UlogBytes SensorMagRecord(uint64_t time_us, uint32_t device_id, float x, float y, float z) {
  UlogBytes record;
  record.U64(time_us).U64(time_us).U32(device_id).F32(x).F32(y).F32(z).F32(25.0f).U32(0);
  return record;
}

// sensor_combined as PX4 logged it before sensor_mag existed (magnetometer_ga), with a
// trailing padding field that the data leaves out.
inline constexpr char kOldSensorCombinedFormat[] =
    "sensor_combined:uint64_t timestamp;float[3] gyro_rad;float gyro_integral_dt;float[3] "
    "accelerometer_m_s2;float[3] magnetometer_ga;float baro_alt_meter;uint8_t[4] _padding0;";
inline UlogBytes OldSensorCombinedRecord(uint64_t time_us, const float gyro[3],
                                         const float accel[3], const float mag[3]) {
  UlogBytes record;
  record.U64(time_us);
  for (int k = 0; k < 3; ++k) record.F32(gyro[k]);
  record.F32(0.004f);
  for (int k = 0; k < 3; ++k) record.F32(accel[k]);
  for (int k = 0; k < 3; ++k) record.F32(mag[k]);
  record.F32(488.0f);
  return record;  // Without the 4 bytes of _padding0.
}

}  // namespace ironfit

#endif  // IRONFIT_TESTS_ULOG_WRITER_H_
