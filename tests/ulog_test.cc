// The PX4 ULog reader (io/ulog_reader.h, io/ulog_samples.h): logs written by tests/ulog_writer.h
// read back exactly, hostile logs refused with their byte offset, and the two bundled real logs
// (datasets/px4-ulog).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "io/samples_reader.h"
#include "io/ulog_reader.h"
#include "io/ulog_samples.h"
#include "solver/synthetic.h"
#include "tests/cli_run.h"
#include "tests/test_sphere.h"
#include "tests/testing.h"
#include "tests/ulog_writer.h"

namespace ironfit {
namespace {

constexpr char kSource[] = "test.ulg";

Status Read(const std::string& bytes, SampleTable* table, const std::string& topic = "",
            BadRows bad_rows = BadRows::kStop) {
  SamplesCsvOptions options;
  options.topic = topic;
  options.bad_rows = bad_rows;
  return ReadUlogSamples(bytes, kSource, options, table);
}

// The message of a read that must fail (and "" with a test failure when it succeeds).
std::string Refusal(const std::string& bytes, const std::string& topic = "") {
  SampleTable table;
  const Status status = Read(bytes, &table, topic);
  EXPECT_FALSE(status.ok()) << "read " << table.values.size() << " samples";
  EXPECT_EQ(status.code(), Status::Code::kBadInput);
  return status.message();
}

// Header, flag bits, the sensor_mag format and some definitions.
UlogWriter MagDefinitions() {
  UlogWriter log;
  log.FlagBits(/*compat0=*/1);
  log.Info("char[3] sys_name", "PX4").Format(kSensorMagFormat).Parameter("CAL_MAG0_ID", 396825);
  log.DefaultParameter(1, "SENS_BOARD_X_OFF", 0.0f).InfoMultiple(false, "char[2] perf", "ok");
  return log;
}

TEST(UlogSamplesTest, EachSensorMagInstanceIsAnImuNamedByMultiIdAndDeviceId) {
  UlogWriter log = MagDefinitions();
  log.AddLogged(0, 0, "sensor_mag").AddLogged(1, 1, "sensor_mag");
  log.Data(0, SensorMagRecord(100, 396825, 0.25f, -0.5f, 0.125f));
  log.Data(1, SensorMagRecord(110, 462089, 1.5f, 2.0f, -3.0f));
  log.Data(0, SensorMagRecord(200, 396825, 0.3f, -0.4f, 0.2f));
  SampleTable table;
  ASSERT_TRUE(Read(log.bytes(), &table).ok());
  EXPECT_EQ(table.format, "ulog");
  EXPECT_EQ(table.declared_ut_per_value, 100.0);
  EXPECT_EQ(table.source, kSource);
  EXPECT_EQ(table.columns, (std::array<std::string, 3>{"x", "y", "z"}));
  ASSERT_EQ(table.values.size(), 3u);
  // As written, in gauss: the floats exactly.
  EXPECT_EQ(table.values[0], Eigen::Vector3d(0.25, -0.5, 0.125));
  EXPECT_EQ(table.values[1], Eigen::Vector3d(1.5, 2.0, -3.0));
  EXPECT_EQ(table.values[2], Eigen::Vector3d(0.3f, -0.4f, 0.2f));
  EXPECT_EQ(table.imu_names, (std::vector<std::string>{"sensor_mag.0 (device_id 396825)",
                                                       "sensor_mag.1 (device_id 462089)"}));
  EXPECT_EQ(table.imu, (std::vector<uint32_t>{0, 1, 0}));
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(table.LineOf(i), static_cast<int64_t>(i + 1));
  EXPECT_TRUE(table.accel.empty());
  EXPECT_TRUE(table.gyro.empty());
}

TEST(UlogSamplesTest, AnotherDeviceIdUnderTheSameInstanceIsAnotherImu) {
  UlogWriter log = MagDefinitions();
  log.AddLogged(0, 0, "sensor_mag");
  log.Data(0, SensorMagRecord(100, 11, 0.1f, 0.2f, 0.3f));
  log.Data(0, SensorMagRecord(200, 12, 0.1f, 0.2f, 0.3f));
  SampleTable table;
  ASSERT_TRUE(Read(log.bytes(), &table).ok());
  EXPECT_EQ(table.imu_names, (std::vector<std::string>{"sensor_mag.0 (device_id 11)",
                                                       "sensor_mag.0 (device_id 12)"}));
  EXPECT_EQ(table.imu, (std::vector<uint32_t>{0, 1}));
}

// A log from before sensor_mag: sensor_combined's magnetometer_ga, with the accelerometer and
// gyroscope of the same message, and a trailing padding field the data leaves out.
UlogWriter OldCombinedLog(int samples) {
  UlogWriter log;
  log.FlagBits().Format(kOldSensorCombinedFormat).AddLogged(0, 0, "sensor_combined");
  for (int i = 0; i < samples; ++i) {
    const float gyro[3] = {0.01f * i, 0.02f, 0.03f};
    const float accel[3] = {0.1f, -9.81f, 0.2f * i};
    const float mag[3] = {0.2f + 0.01f * i, -0.1f, 0.4f};
    log.Data(0, OldSensorCombinedRecord(1000 + 4000 * i, gyro, accel, mag));
  }
  return log;
}

TEST(UlogSamplesTest, OldLogsCarryTheFieldInSensorCombinedWithAccelAndGyroOneForOne) {
  const UlogWriter log = OldCombinedLog(4);
  SampleTable table;
  ASSERT_TRUE(Read(log.bytes(), &table).ok());
  EXPECT_EQ(table.columns, (std::array<std::string, 3>{"magnetometer_ga[0]", "magnetometer_ga[1]",
                                                       "magnetometer_ga[2]"}));
  ASSERT_EQ(table.values.size(), 4u);
  ASSERT_EQ(table.accel.size(), 4u);
  ASSERT_EQ(table.gyro.size(), 4u);
  EXPECT_EQ(table.accel_unit, "m/s²");
  EXPECT_EQ(table.gyro_unit, "rad/s");
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(table.values[i], Eigen::Vector3d(0.2f + 0.01f * i, -0.1f, 0.4f));
    EXPECT_EQ(table.accel[i], Eigen::Vector3d(0.1f, -9.81f, 0.2f * i));
    EXPECT_EQ(table.gyro[i], Eigen::Vector3d(0.01f * i, 0.02f, 0.03f));
  }
  EXPECT_EQ(table.imu_names, std::vector<std::string>{"sensor_combined.0"});
}

TEST(UlogSamplesTest, SensorMagIsPreferredAndTopicChoosesAnother) {
  UlogWriter log = OldCombinedLog(2);
  log.Format(kSensorMagFormat);  // Out of the definitions: the reader accepts it.
  log.AddLogged(0, 1, "sensor_mag").Data(1, SensorMagRecord(5, 7, 0.5f, 0.5f, 0.5f));
  SampleTable table;
  ASSERT_TRUE(Read(log.bytes(), &table).ok());
  EXPECT_EQ(table.imu_names, std::vector<std::string>{"sensor_mag.0 (device_id 7)"});
  ASSERT_TRUE(Read(log.bytes(), &table, "sensor_combined").ok());
  EXPECT_EQ(table.values.size(), 2u);
  EXPECT_EQ(table.imu_names, std::vector<std::string>{"sensor_combined.0"});
}

constexpr char kVehicleMagnetometerFormat[] =
    "vehicle_magnetometer:uint64_t timestamp;uint64_t timestamp_sample;uint32_t "
    "device_id;float[3] magnetometer_ga;uint8_t calibration_count;uint8_t[7] _padding0;";

TEST(UlogSamplesTest, WithoutTheDefaultTopicsTheMessageListsTheMagnetometerTopics) {
  UlogWriter log;
  log.FlagBits()
      .Format(kVehicleMagnetometerFormat)
      .Format(
          "position:uint64_t timestamp;float x;"
          "float y;float z;");
  log.AddLogged(0, 0, "vehicle_magnetometer").AddLogged(0, 1, "position");
  log.Data(0, UlogBytes().U64(1).U64(1).U32(9).F32(0.1f).F32(0.2f).F32(0.3f).U8(1));
  log.Data(1, UlogBytes().U64(1).F32(1).F32(2).F32(3));
  EXPECT_EQ(Refusal(log.bytes()),
            "test.ulg: no magnetometer samples: the log has no sensor_mag data and no "
            "sensor_combined.magnetometer_ga; magnetometer topics with data: the log has "
            "vehicle_magnetometer (choose one with --topic)");
  SampleTable table;
  ASSERT_TRUE(Read(log.bytes(), &table, "vehicle_magnetometer").ok());
  EXPECT_EQ(table.values, std::vector<Eigen::Vector3d>{Eigen::Vector3d(0.1f, 0.2f, 0.3f)});
  EXPECT_EQ(table.imu_names, std::vector<std::string>{"vehicle_magnetometer.0 (device_id 9)"});
  // x, y, z without "mag" in the name are not a magnetometer's.
  EXPECT_NE(Refusal(log.bytes(), "position")
                .find("--topic='position': that topic has no "
                      "magnetometer data"),
            std::string::npos);
  EXPECT_NE(Refusal(log.bytes(), "sensor_mag").find("the log has no such topic"),
            std::string::npos);
}

TEST(UlogSamplesTest, ALogWithoutMagnetometerSaysItHasNone) {
  UlogWriter log;
  log.FlagBits().Format("position:uint64_t timestamp;float x;").AddLogged(0, 0, "position");
  log.Data(0, UlogBytes().U64(1).F32(1));
  EXPECT_EQ(Refusal(log.bytes()),
            "test.ulg: no magnetometer samples: the log has no sensor_mag data and no "
            "sensor_combined.magnetometer_ga; magnetometer topics with data: the log has none");
}

// Appended data: the log was cut inside a message, then data was appended at that offset.
TEST(UlogReaderTest, AppendedDataIsReadAndTheCutOffMessageDiscarded) {
  UlogWriter log;
  log.FlagBits(0, /*incompat0=DATA_APPENDED*/ 1, {0, 0, 0}).Format(kSensorMagFormat);
  log.AddLogged(0, 0, "sensor_mag").Data(0, SensorMagRecord(1, 5, 0.1f, 0.2f, 0.3f));
  const std::string cut = UlogWriter().Data(0, SensorMagRecord(2, 5, 9, 9, 9)).bytes().substr(16);
  log.Raw(cut.substr(0, 20));  // 20 of its 45 bytes.
  const std::size_t appended_at = log.size();
  log.SetAppendedOffset(0, appended_at);
  log.Data(0, SensorMagRecord(3, 5, 0.4f, 0.5f, 0.6f)).Dropout(12);
  UlogLog parsed;
  ASSERT_TRUE(ReadUlog(log.bytes(), kSource, &parsed).ok());
  EXPECT_EQ(parsed.appended_offsets, std::vector<uint64_t>{appended_at});
  EXPECT_EQ(parsed.discarded_bytes, 20);
  EXPECT_EQ(parsed.counts.dropouts, 1);
  EXPECT_EQ(parsed.counts.dropout_ms, 12);
  SampleTable table;
  ASSERT_TRUE(Read(log.bytes(), &table).ok());
  EXPECT_EQ(table.values, (std::vector<Eigen::Vector3d>{Eigen::Vector3d(0.1f, 0.2f, 0.3f),
                                                        Eigen::Vector3d(0.4f, 0.5f, 0.6f)}));
  // Without the flag the same bytes are a corrupt log: the cut message's size runs on.
  UlogWriter unflagged;
  unflagged.FlagBits().Raw(log.bytes().substr(unflagged.size()));
  EXPECT_FALSE(Read(unflagged.bytes(), &table).ok());
}

TEST(UlogReaderTest, PaddingNestedFormatsAndArraysAreLaidOutAsTheSpecificationSays) {
  UlogWriter log;
  log.FlagBits();
  // The nested type is used before it is defined; its padding is kept when nested.
  log.Format(
      "mag_frame:uint64_t timestamp;vec_pad[2] pair;uint8_t[3] _padding0;float x;"
      "int16_t y;double z;uint32_t device_id;uint8_t[5] _padding1;");
  log.Format("vec_pad:float[2] v;uint8_t _padding0;");
  log.AddLogged(2, 0, "mag_frame");
  UlogBytes record;
  record.U64(7).F32(1).F32(2).U8(0xee).F32(3).F32(4).U8(0xee).Zeros(3);
  record.F32(0.75f).U16(static_cast<uint16_t>(-300)).F64(-0.125).U32(77);
  log.Data(0, record);                      // Trailing padding left out...
  log.Data(0, UlogBytes(record).Zeros(5));  // ...or written: both are valid.
  SampleTable table;
  const Status status = Read(log.bytes(), &table, "mag_frame");
  ASSERT_TRUE(status.ok()) << status.message();
  ASSERT_EQ(table.values.size(), 2u);
  EXPECT_EQ(table.values[0], Eigen::Vector3d(0.75, -300, -0.125));
  EXPECT_EQ(table.values[1], table.values[0]);
  EXPECT_EQ(table.imu_names, std::vector<std::string>{"mag_frame.2 (device_id 77)"});
  UlogLog parsed;
  ASSERT_TRUE(ReadUlog(log.bytes(), kSource, &parsed).ok());
  const UlogLayout& layout = parsed.layouts.at("mag_frame");
  EXPECT_EQ(layout.size_bytes, 8u + 2 * 9 + 3 + 4 + 2 + 8 + 4 + 5);
  EXPECT_EQ(layout.min_logged_bytes, layout.size_bytes - 5);
  EXPECT_EQ(layout.Find("x")->offset_bytes, 8u + 18 + 3);
}

TEST(UlogReaderTest, OtherMessagesAreCountedAndUnknownTypesSkippedBySize) {
  UlogWriter log = MagDefinitions();
  log.Message('X', "future definition").Message(0, "");
  log.AddLogged(0, 0, "sensor_mag").Logging('6', 10, "hello").LoggingTagged('4', 3, 11, "tag");
  log.Sync().Data(0, SensorMagRecord(1, 1, 0.1f, 0.1f, 0.1f)).Message('Z', std::string(300, 'D'));
  log.Dropout(40).Dropout(2).RemoveLogged(0).Info("int32_t late", "\x01\x02\x03\x04");
  UlogLog parsed;
  ASSERT_TRUE(ReadUlog(log.bytes(), kSource, &parsed).ok());
  EXPECT_EQ(parsed.version, 1);
  EXPECT_EQ(parsed.start_time_us, 1000u);
  EXPECT_EQ(parsed.compat_flags[0], 1);
  EXPECT_EQ(parsed.counts.unknown, 3);
  EXPECT_EQ(parsed.counts.info, 2);
  EXPECT_EQ(parsed.counts.info_multiple, 1);
  EXPECT_EQ(parsed.counts.parameters, 1);
  EXPECT_EQ(parsed.counts.default_parameters, 1);
  EXPECT_EQ(parsed.counts.logged_strings, 2);
  EXPECT_EQ(parsed.counts.syncs, 1);
  EXPECT_EQ(parsed.counts.dropouts, 2);
  EXPECT_EQ(parsed.counts.dropout_ms, 42);
  EXPECT_EQ(parsed.counts.data, 1);
  EXPECT_TRUE(parsed.subscriptions.at(0).removed);
  SampleTable table;
  ASSERT_TRUE(Read(log.bytes(), &table).ok());
  EXPECT_EQ(table.values.size(), 1u);
}

TEST(UlogReaderTest, AFutureVersionAndALongerFlagBitsMessageAreRead) {
  UlogWriter log(/*version=*/7);
  log.FlagBits(0, 0, {0, 0, 0}, /*extra=*/12)
      .Format(kSensorMagFormat)
      .AddLogged(0, 0, "sensor_mag");
  log.Data(0, SensorMagRecord(1, 1, 0.1f, 0.1f, 0.1f));
  SampleTable table;
  EXPECT_TRUE(Read(log.bytes(), &table).ok());
}

// Every prefix of a small log: refused with the byte offset of the message it cuts, or, cut
// exactly between two messages, read as the shorter log it then is.
TEST(UlogReaderTest, ALogCutAtAnyByteIsRefusedWithTheOffsetOrReadUpToTheCut) {
  UlogWriter log = MagDefinitions();
  log.AddLogged(0, 0, "sensor_mag");
  for (int i = 0; i < 3; ++i) log.Data(0, SensorMagRecord(i, 3, 0.1f * i, 0.2f, 0.3f));
  const std::vector<std::size_t>& starts = log.message_offsets();
  const std::size_t first_data = starts[starts.size() - 3];
  for (std::size_t cut = 0; cut < log.size(); ++cut) {
    SCOPED_TRACE("cut at " + std::to_string(cut));
    SampleTable table;
    const Status status = Read(log.bytes().substr(0, cut), &table);
    const bool at_boundary = std::find(starts.begin(), starts.end(), cut) != starts.end();
    if (at_boundary && cut > first_data) {
      ASSERT_TRUE(status.ok()) << status.message();
      std::size_t whole = 0;
      for (std::size_t start : starts) whole += start >= first_data && start < cut;
      EXPECT_EQ(table.values.size(), whole);
      continue;
    }
    ASSERT_FALSE(status.ok());
    if (at_boundary) {
      EXPECT_NE(status.message().find("no magnetometer samples"), std::string::npos);
      continue;
    }
    // The message that the cut falls in: the last start before it (0 for the header).
    std::size_t at = 0;
    for (std::size_t start : starts) at = start < cut ? start : at;
    EXPECT_NE(status.message().find("test.ulg: byte " + std::to_string(at) + ": "),
              std::string::npos)
        << status.message();
    EXPECT_NE(status.message().find("past the end of the file (" + std::to_string(cut) + " bytes)"),
              std::string::npos)
        << status.message();
  }
}

TEST(UlogReaderTest, TheTruncationMessageNamesTheMessageItsSizeAndTheFileSize) {
  UlogWriter log = MagDefinitions();
  log.AddLogged(0, 0, "sensor_mag").Data(0, SensorMagRecord(1, 1, 0.1f, 0.1f, 0.1f));
  const std::size_t data_at = log.message_offsets().back();
  const std::string cut = log.bytes().substr(0, log.size() - 1);
  EXPECT_EQ(Refusal(cut), "test.ulg: byte " + std::to_string(data_at) +
                              ": message 'D' of 42 bytes runs past the end of the file (" +
                              std::to_string(cut.size()) + " bytes)");
}

// A log with sensor_mag data and one more message given as type and body.
std::string MagLogWith(uint8_t type, const std::string& body, int size = -1) {
  UlogWriter log = MagDefinitions();
  log.AddLogged(0, 0, "sensor_mag").Data(0, SensorMagRecord(1, 1, 0.1f, 0.1f, 0.1f));
  log.Message(type, body, size);
  return log.bytes();
}

TEST(UlogReaderTest, CorruptSizesAreRefusedWithTheirOffset) {
  const std::size_t last = MagLogWith('O', "\x01").size() - 4;  // Where the extra message starts.
  const std::string at = "test.ulg: byte " + std::to_string(last) + ": ";
  EXPECT_EQ(Refusal(MagLogWith('O', "\x01")),
            at + "a dropout message of 1 bytes, fewer than the 2 it must have");
  EXPECT_EQ(Refusal(MagLogWith('D', UlogBytes().U16(0).Zeros(30).str())).substr(0, at.size() + 44),
            at + "a data message of sensor_mag with 30 bytes o");
  EXPECT_EQ(Refusal(MagLogWith('I',
                               "\x09"
                               "abc")),
            at + "the key of a information message (9 bytes) runs past its end (4 bytes)");
  EXPECT_EQ(Refusal(MagLogWith('D', UlogBytes().U16(0).str(), 60000)),
            at + "message 'D' of 60000 bytes runs past the end of the file (" +
                std::to_string(last + 5) + " bytes)");
  EXPECT_EQ(Refusal(MagLogWith('D', UlogBytes().U16(9).Zeros(40).str())),
            at + "a data message for msg_id 9, which no earlier subscription message names");
  EXPECT_EQ(Refusal(MagLogWith('A', UlogBytes().U8(1).U16(0).Text("sensor_mag").str())),
            at + "msg_id 0 is subscribed a second time (first at byte " +
                std::to_string(MagDefinitions().size()) + ")");
  EXPECT_EQ(Refusal(MagLogWith('B', std::string(40, '\0'))),
            at + "a flag bits message that is not the first message");
  EXPECT_EQ(Refusal(std::string("ULog\x01\x12\x35\x01", 8)),
            "test.ulg: byte 0: the 16-byte ULog header runs past the end of the file (8 bytes)");
}

TEST(UlogReaderTest, UnknownIncompatibleFlagsAndBadAppendedOffsetsAreRefused) {
  UlogWriter unknown_flag;
  unknown_flag.FlagBits(0, 0x02).Format(kSensorMagFormat);
  EXPECT_EQ(Refusal(unknown_flag.bytes()),
            "test.ulg: byte 16: incompatible flag bits 0x02 of byte 0 are set: the log uses a "
            "ULog feature this reader does not know");
  UlogWriter past_end;
  past_end.FlagBits(0, 1, {999999, 0, 0}).Format(kSensorMagFormat);
  EXPECT_NE(Refusal(past_end.bytes())
                .find("appended data offset 999999 is not between byte 59 "
                      "and the end of the file"),
            std::string::npos);
  UlogWriter short_flags;
  short_flags.Message('B', std::string(30, '\0'));
  EXPECT_EQ(Refusal(short_flags.bytes()),
            "test.ulg: byte 16: the flag bits message has 30 bytes, fewer than the 40 it must "
            "have");
}

// A log whose formats are `formats`, subscribing to "top".
std::string SubscribedFormats(const std::vector<std::string>& formats) {
  UlogWriter log;
  log.FlagBits();
  for (const std::string& format : formats) log.Format(format);
  log.AddLogged(0, 0, "top");
  return log.bytes();
}

TEST(UlogReaderTest, BrokenFormatsAreRefusedAtTheSubscriptionOrFormat) {
  EXPECT_NE(Refusal(SubscribedFormats({"top:uint64_t timestamp;missing[2] m;float x;"}))
                .find("subscription to 'top': no FORMAT message defines 'missing'"),
            std::string::npos);
  EXPECT_NE(Refusal(SubscribedFormats({"top:uint64_t timestamp;a inner;", "a:b x;", "b:a y;"}))
                .find("format top -> a -> b -> a nests itself"),
            std::string::npos);
  EXPECT_NE(Refusal(SubscribedFormats({"top:top self;"})).find("format top -> top nests itself"),
            std::string::npos);
  std::vector<std::string> deep = {"top:n1 x;"};
  for (int i = 1; i <= 20; ++i) {
    deep.push_back("n" + std::to_string(i) + ":n" + std::to_string(i + 1) + " x;");
  }
  deep.push_back("n21:float x;");
  EXPECT_NE(Refusal(SubscribedFormats(deep)).find("nests formats more than 16 deep"),
            std::string::npos);
  EXPECT_NE(Refusal(SubscribedFormats({"top:big[300] b;", "big:double[300] v;"}))
                .find("format 'top' is more than the 65535 bytes a message holds"),
            std::string::npos);
  EXPECT_NE(Refusal(SubscribedFormats({"top:float[0] x;"})).find("array length is not a number"),
            std::string::npos);
  EXPECT_NE(Refusal(SubscribedFormats({"top:float x;float x;"})).find("two fields named x"),
            std::string::npos);
  EXPECT_NE(Refusal(SubscribedFormats({"top uint8_t x;"})).find("has no ':'"), std::string::npos);
  EXPECT_NE(Refusal(SubscribedFormats({"top:"})).find("format top has no fields"),
            std::string::npos);
  EXPECT_NE(Refusal(SubscribedFormats({"top:float  x;"})).find("is not a field name"),
            std::string::npos);
  EXPECT_NE(Refusal(SubscribedFormats({"top:float x;", "top:float y;"}))
                .find("a second format named top"),
            std::string::npos);
}

TEST(UlogSamplesTest, AValueThatIsNotAFieldStopsOrIsSkippedWithItsNumber) {
  UlogWriter log = MagDefinitions();
  log.AddLogged(0, 0, "sensor_mag");
  log.Data(0, SensorMagRecord(1, 1, 0.1f, 0.2f, 0.3f));
  const std::size_t bad_at = log.size();
  log.Data(0, SensorMagRecord(2, 1, std::nanf(""), 0.2f, 0.3f));
  log.Data(0, SensorMagRecord(3, 1, 0.4f, 0.5f, 0.6f));
  EXPECT_EQ(Refusal(log.bytes()), "test.ulg: byte " + std::to_string(bad_at) +
                                      ": sensor_mag sample 2: a field value that is not a number "
                                      "within 1e8 µT (nan, 0.2, 0.3 G)");
  SampleTable table;
  ASSERT_TRUE(Read(log.bytes(), &table, "", BadRows::kSkip).ok());
  ASSERT_EQ(table.values.size(), 2u);
  EXPECT_EQ(table.LineOf(0), 1);
  EXPECT_EQ(table.LineOf(1), 3);
  EXPECT_EQ(table.skipped_row_count, 1);
  ASSERT_EQ(table.skipped_rows.size(), 1u);
  EXPECT_EQ(table.skipped_rows[0].line, 2);
}

TEST(UlogSamplesTest, CsvColumnOptionsAreRefused) {
  const UlogWriter log = OldCombinedLog(1);
  SamplesCsvOptions options;
  options.imu_column = "imu";
  SampleTable table;
  const Status status = ReadUlogSamples(log.bytes(), kSource, options, &table);
  EXPECT_EQ(status.message(),
            "test.ulg: --columns, --imu_column, --hofl_column and --accel_columns are for CSV "
            "files; a ULog's magnetometer is chosen with --topic");
}

TEST(UlogSamplesTest, TheFormatIsDetectedByItsMagic) {
  const UlogWriter log = OldCombinedLog(2);
  SampleTable table;
  ASSERT_TRUE(ReadSamplesBytes(log.bytes(), kSource, SamplesCsvOptions(), &table).ok());
  EXPECT_EQ(table.format, "ulog");
  EXPECT_EQ(table.values.size(), 2u);
}

// The bundled logs (datasets/px4-ulog/SOURCE.txt). Expected numbers were read independently
// of this reader, by a 40-line Python script (struct.unpack over the message headers, as the
// specification lays them out) run once while writing this test.
std::string Dataset(const std::string& name) {
  return Slurp(std::string(IRONFIT_SOURCE_DIR) + "/datasets/px4-ulog/" + name);
}

TEST(UlogRealDataTest, LoggingTaggedLogHasTwoSensorMagInstances) {
  const std::string bytes = Dataset("sample_logging_tagged_and_default_params.ulg");
  ASSERT_EQ(bytes.size(), 1942808u);
  UlogLog log;
  ASSERT_TRUE(ReadUlog(bytes, kSource, &log).ok());
  EXPECT_EQ(log.formats.size(), 107u);
  EXPECT_EQ(log.subscriptions.size(), 170u);
  EXPECT_EQ(log.counts.data, 21229);
  EXPECT_EQ(log.counts.parameters, 696);
  EXPECT_EQ(log.counts.default_parameters, 44);
  EXPECT_EQ(log.counts.info_multiple, 113);
  EXPECT_EQ(log.counts.logged_strings, 4 + 3);
  EXPECT_EQ(log.counts.syncs, 21);
  SampleTable table;
  ASSERT_TRUE(Read(bytes, &table).ok());
  EXPECT_EQ(table.imu_names, (std::vector<std::string>{"sensor_mag.0 (device_id 197388)",
                                                       "sensor_mag.1 (device_id 197644)"}));
  ASSERT_EQ(table.values.size(), 22u);
  EXPECT_EQ(std::count(table.imu.begin(), table.imu.end(), 0u), 11);
  EXPECT_EQ(table.values[0],
            Eigen::Vector3d(0.2095387876033783, 0.01716279797255993, 0.4341878890991211));
  EXPECT_EQ(table.values.back(),
            Eigen::Vector3d(0.2207997888326645, 0.0072453822940588, 0.4197525382041931));
  // vehicle_magnetometer (already calibrated): instance 0 has 159 messages, instance 1 none.
  ASSERT_TRUE(Read(bytes, &table, "vehicle_magnetometer").ok());
  EXPECT_EQ(table.values.size(), 159u);
  EXPECT_EQ(table.imu_names.size(), 1u);
  // Its sensor_combined has no magnetometer_ga any more (2028 messages of 47 bytes, padding
  // left out).
  EXPECT_NE(Refusal(bytes, "sensor_combined").find("that topic has no magnetometer data"),
            std::string::npos);
}

TEST(UlogRealDataTest, EventsLogHasOneSensorMagInstance) {
  const std::string bytes = Dataset("sample_px4_events.ulg");
  ASSERT_EQ(bytes.size(), 1563146u);
  UlogLog log;
  ASSERT_TRUE(ReadUlog(bytes, kSource, &log).ok());
  EXPECT_EQ(log.formats.size(), 105u);
  EXPECT_EQ(log.counts.data, 29480);
  SampleTable table;
  ASSERT_TRUE(Read(bytes, &table).ok());
  EXPECT_EQ(table.imu_names, std::vector<std::string>{"sensor_mag.0 (device_id 197388)"});
  ASSERT_EQ(table.values.size(), 31u);
  EXPECT_EQ(table.values[0],
            Eigen::Vector3d(0.21618138253688812, 0.005506083834916353, 0.42876335978507996));
  ASSERT_TRUE(Read(bytes, &table, "vehicle_magnetometer").ok());
  EXPECT_EQ(table.values.size(), 459u);
}

// Two sensor_mag instances, each a synthetic sphere of its own truth, written in gauss as PX4
// does, interleaved as a logger writes them.
struct SphereLog {
  UlogWriter log;
  std::vector<SyntheticSamples> truths;
};

SphereLog TwoSphereInstances(int samples) {
  SphereLog sphere;
  sphere.log.FlagBits().Format(kSensorMagFormat);
  sphere.log.AddLogged(0, 0, "sensor_mag").AddLogged(1, 1, "sensor_mag");
  for (uint64_t seed : {1, 2}) {
    SyntheticOptions options = StandardSynthetic(samples, Eigen::Vector3d(10, 20, 30 * seed), seed);
    options.offset_ut = seed == 1 ? Eigen::Vector3d(25, -40, 12) : Eigen::Vector3d(-60, 5, 33);
    sphere.truths.push_back(MakeSyntheticSamples(options));
  }
  for (int i = 0; i < samples; ++i) {
    for (uint16_t k = 0; k < 2; ++k) {
      const Eigen::Vector3d gauss = sphere.truths[k].field_ut[i] / 100.0;
      sphere.log.Data(k,
                      SensorMagRecord(1000 * i, 1000 + k, static_cast<float>(gauss[0]),
                                      static_cast<float>(gauss[1]), static_cast<float>(gauss[2])));
    }
  }
  return sphere;
}

// `ironfit fit LOG.ulg`, no flags: the format told by its magic, each instance its own IMU, the
// gauss values read in µT (declared_ut_per_value), so the fit finds each truth within 4 of its
// reported standard errors (float32 rounding of the gauss values, ~3e-6 µT, is far below them).
TEST(UlogCliTest, FitsEachSensorMagInstanceOfASyntheticLogInMicrotesla) {
  const SphereLog sphere = TwoSphereInstances(3000);
  const std::string path = TempPath("spheres.ulg");
  const std::string json = TempPath("spheres.json");
  WriteFile(path, sphere.log.bytes());
  const CliRun run = RunIronfit("fit --json=" + json + " " + path, "spheres");
  ASSERT_EQ(run.exit_status, 0) << run.err << run.out;
  const nlohmann::json imus = nlohmann::json::parse(Slurp(json))["imus"];
  ASSERT_EQ(imus.size(), 2u);
  for (int k = 0; k < 2; ++k) {
    SCOPED_TRACE("instance " + std::to_string(k));
    EXPECT_EQ(imus[k]["imu"],
              "sensor_mag." + std::to_string(k) + " (device_id " + std::to_string(1000 + k) + ")");
    EXPECT_EQ(imus[k]["samples"]["read"], 3000);
    const nlohmann::json& fit = imus[k]["fit"];
    const Calibration& truth = sphere.truths[k].truth;
    for (int axis = 0; axis < 3; ++axis) {
      EXPECT_NEAR(fit["offset_ut"][axis].get<double>(), truth.offset_ut[axis],
                  4 * fit["offset_stddev_ut"][axis].get<double>());
    }
    // The fit's S has det 1 (docs/calibration-format.md): the truth's radius on that scale.
    EXPECT_NEAR(fit["radius_ut"].get<double>(),
                truth.radius_ut / std::cbrt(truth.soft_iron.determinant()),
                4 * fit["radius_stddev_ut"].get<double>());
  }
}

TEST(UlogCliTest, ABundledLogIsReadAndTooFewSamplesAreSaid) {
  const CliRun run = RunIronfit(
      "fit " + std::string(IRONFIT_SOURCE_DIR) + "/datasets/px4-ulog/sample_px4_events.ulg",
      "events");
  // 31 samples of a stationary board: read, but no fit can come of them.
  EXPECT_NE(run.exit_status, 0);
  EXPECT_NE(run.exit_status, -1);
  EXPECT_NE((run.out + run.err).find("sensor_mag.0 (device_id 197388)"), std::string::npos)
      << run.out << run.err;
}

// Writes the fuzz corpus (fuzz/corpus/ulog_fuzzer/) from this file's logs, run as
//   IRONFIT_ULOG_CORPUS=fuzz/corpus/ulog_fuzzer build/tests/ironfit_tests
//     --gtest_also_run_disabled_tests --gtest_filter='UlogCorpus.*'
// Each seed is the fuzzer's option byte (fuzz/ulog_fuzzer.cc), then the log.
TEST(UlogCorpus, DISABLED_WriteFuzzCorpus) {
  const char* directory = std::getenv("IRONFIT_ULOG_CORPUS");
  ASSERT_NE(directory, nullptr) << "IRONFIT_ULOG_CORPUS names the directory to write";
  std::filesystem::create_directories(directory);
  const auto seed = [&](const std::string& name, char option, const std::string& log) {
    WriteFile(std::string(directory) + "/" + name, std::string(1, option) + log);
  };
  UlogWriter mag = MagDefinitions();
  mag.AddLogged(0, 0, "sensor_mag").AddLogged(1, 1, "sensor_mag");
  mag.Logging('6', 5, "boot").LoggingTagged('4', 2, 6, "tag").Sync().Dropout(3);
  for (int i = 0; i < 4; ++i) {
    mag.Data(i % 2, SensorMagRecord(i, 396825 + i % 2, 0.2f * i, -0.1f, 0.4f));
  }
  mag.Message('X', "unknown").RemoveLogged(1);
  seed("sensor_mag.ulg", 0, mag.bytes());
  seed("sensor_mag_skip.ulg", 5, mag.bytes());
  seed("sensor_combined.ulg", 2, OldCombinedLog(3).bytes());
  UlogWriter appended;
  appended.FlagBits(0, 1).Format(kSensorMagFormat).AddLogged(0, 0, "sensor_mag");
  appended.Data(0, SensorMagRecord(1, 5, 0.1f, 0.2f, 0.3f)).Raw(std::string("\x2b\x00D\x00", 4));
  appended.SetAppendedOffset(0, appended.size());
  appended.Data(0, SensorMagRecord(2, 5, 0.4f, 0.5f, 0.6f));
  seed("appended.ulg", 0, appended.bytes());
  UlogWriter vehicle;
  vehicle.FlagBits().Format(kVehicleMagnetometerFormat).AddLogged(0, 0, "vehicle_magnetometer");
  vehicle.Data(0, UlogBytes().U64(1).U64(1).U32(9).F32(0.1f).F32(0.2f).F32(0.3f).U8(1));
  seed("vehicle_magnetometer.ulg", 3, vehicle.bytes());
  UlogWriter nested;
  nested.FlagBits().Format("mag_frame:uint64_t timestamp;pair[2] p;float x;float y;float z;");
  nested.Format("pair:float[2] v;uint8_t _padding0;").AddLogged(0, 0, "mag_frame");
  nested.Data(0, UlogBytes().U64(1).Zeros(18).F32(0.1f).F32(0.2f).F32(0.3f));
  seed("nested.ulg", 0, nested.bytes());
  seed("recursive.ulg", 0, SubscribedFormats({"top:a x;", "a:top y;"}));
}

}  // namespace
}  // namespace ironfit
