// The MotionCal serial stream reader (io/motioncal.h): units, line numbers, the lines it skips,
// every kind of bad Raw: line under stop and skip, and a bundled recording rewritten as the
// stream a board prints, read and fitted end to end.
#include "io/motioncal.h"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "io/samples_csv.h"
#include "io/samples_reader.h"
#include "tests/cli_run.h"
#include "tests/samples_read_checks.h"
#include "tests/testing.h"

namespace ironfit {
namespace {

const std::string kWwr = std::string(IRONFIT_SOURCE_DIR) + "/datasets/wwr-magcal/samples.csv";

Status Read(const std::string& text, SampleTable* table, SamplesCsvOptions options = {}) {
  return ReadMotionCalText(text, "board.log", options, table);
}

SampleTable ReadOk(const std::string& text, SamplesCsvOptions options = {}) {
  return ReadOkWith(Read, text, options);
}

// The message of a read that must fail with kBadInput.
std::string ReadError(const std::string& text, SamplesCsvOptions options = {}) {
  return ReadErrorWith(Read, text, options);
}

SamplesCsvOptions Skipping() {
  SamplesCsvOptions options;
  options.bad_rows = BadRows::kSkip;
  return options;
}

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(MotionCalTest, ReadsRawLinesInMotionCalsUnits) {
  // 8192 counts/g, 16 counts/(°/s), 10 counts/µT (MotionCal's imuread.h).
  const SampleTable t =
      ReadOk("Raw:8192,-4096,0,16,-40,8,123,-456,789\nRaw:0,0,8192,0,0,0,-32768,32767,0\n");
  ASSERT_EQ(t.values.size(), 2u);
  ASSERT_EQ(t.accel.size(), 2u);
  ASSERT_EQ(t.gyro.size(), 2u);
  EXPECT_EQ(t.values[0], Eigen::Vector3d(123, -456, 789));
  EXPECT_EQ(t.accel[0], Eigen::Vector3d(1.0, -0.5, 0.0));
  EXPECT_EQ(t.gyro[0], Eigen::Vector3d(1.0, -2.5, 0.5));
  EXPECT_EQ(t.values[1], Eigen::Vector3d(-32768, 32767, 0));
  EXPECT_EQ(t.accel[1], Eigen::Vector3d(0, 0, 1.0));
  EXPECT_EQ(t.format, "motioncal");
  EXPECT_EQ(t.declared_ut_per_value, 0.1);
  EXPECT_EQ(t.accel_unit, "g");
  EXPECT_EQ(t.gyro_unit, "°/s");
  EXPECT_EQ(t.columns[0], "mx");
  EXPECT_EQ(t.columns[2], "mz");
  EXPECT_EQ(t.source, "board.log");
  EXPECT_EQ(t.LineOf(0), 1);
  EXPECT_EQ(t.LineOf(1), 2);
  EXPECT_TRUE(t.lines.empty());  // Consecutive lines need no list.
  EXPECT_EQ(t.other_lines, 0);
  EXPECT_EQ(t.skipped_row_count, 0);
}

// What Adafruit's calibration sketch prints: a banner, then Raw:, Uni: and now and then the
// calibration echoed back (Cal1:, Cal2:), all CRLF.
TEST(MotionCalTest, SkipsAndCountsBannerCalAndUniLines) {
  const std::string text =
      "Adafruit AHRS - IMU Calibration!\r\n"
      "Sensor:       LIS3MDL\r\n"
      "\r\n"
      "Raw:1,2,3,4,5,6,70,80,90\r\n"
      "Uni:0.00,0.00,9.81,0.0000,0.0000,0.0000,7.00,8.00,9.00\r\n"
      "Raw:1,2,3,4,5,6,71,81,91\r\n"
      "Cal1:0.000,0.000,0.000,0.000,0.000,0.000,0.000,0.000,0.000,50.000\r\n"
      "Cal2:1.0000,0.0000,0.0000,0.0000,1.0000,0.0000,0.0000,0.0000,1.0000\r\n"
      "Raw:1,2,3,4,5,6,72,82,92\r\n";
  const SampleTable t = ReadOk(text);
  ASSERT_EQ(t.values.size(), 3u);
  EXPECT_EQ(t.other_lines, 6);
  EXPECT_EQ(t.LineOf(0), 4);
  EXPECT_EQ(t.LineOf(1), 6);
  EXPECT_EQ(t.LineOf(2), 9);
  EXPECT_EQ(t.values[2], Eigen::Vector3d(72, 82, 92));
}

TEST(MotionCalTest, ConsecutiveSamplesAfterABannerStartAtTheirLine) {
  const SampleTable t = ReadOk("hello\nRaw:0,0,0,0,0,0,1,1,1\nRaw:0,0,0,0,0,0,2,2,2\n");
  EXPECT_TRUE(t.lines.empty());
  EXPECT_EQ(t.first_line, 2);
  EXPECT_EQ(t.LineOf(1), 3);
  EXPECT_EQ(t.other_lines, 1);
}

TEST(MotionCalTest, AcceptsAByteOrderMarkAndALastLineEndedByCarriageReturn) {
  // CR is the line end MotionCal itself reads: a last line ended by it is whole.
  const SampleTable t = ReadOk("\xEF\xBB\xBFRaw:0,0,0,0,0,0,1,2,3\r\nRaw:0,0,0,0,0,0,4,5,6\r");
  ASSERT_EQ(t.values.size(), 2u);
  EXPECT_EQ(t.values[1], Eigen::Vector3d(4, 5, 6));
}

TEST(MotionCalTest, ALastLineOfTextWithoutLineEndIsCounted) {
  const SampleTable t = ReadOk("Raw:0,0,0,0,0,0,1,2,3\nbye");
  EXPECT_EQ(t.values.size(), 1u);
  EXPECT_EQ(t.other_lines, 1);
}

struct BadLine {
  std::string line;    // Written as line 2, after a good one.
  std::string reason;  // What the message must say.
};

const std::vector<BadLine>& BadLines() {
  static const std::vector<BadLine> cases = {
      {"Raw:1,2,3,4,5,6,7,8\n", "has 9 fields (ax,ay,az,gx,gy,gz,mx,my,mz), this one has 8"},
      {"Raw:1,2,3,4,5,6,7,8,9,10\n", "this one has 10"},
      {"Raw:1,2,3,4,5,6,7.5,8,9\n", "field mx of the Raw: line is not an integer: '7.5'"},
      {"Raw:1,2,3,4,5,6,7,,9\n", "field my of the Raw: line is empty"},
      {"Raw:1,2,3,4,5,6,7,8,+9\n", "field mz of the Raw: line is not an integer: '+9'"},
      {"Raw: 1,2,3,4,5,6,7,8,9\n", "field ax of the Raw: line is not an integer: ' 1'"},
      {"Raw:1,2,3,4,5,6,32768,8,9\n", "field mx = '32768' is outside -32768..32767"},
      {"Raw:1,2,3,4,5,6,7,-32769,9\n", "field my = '-32769' is outside -32768..32767"},
      {"Raw:1,2,3,4,5,6,7,8,99999999999999\n", "field mz = '99999999999999' is outside"},
      {"Raw:1,2,3,4,5,\xFF,7,8,9\n", "not UTF-8 text"},
      {"Raw:1,2,3,4,5,6,7,8,9\rRaw:1,2,3,4,5,6,7,8,9\n", "a bare CR (CR without LF)"},
      {"12,-5Raw:1,2,3,4,5,6,7,8,9\n", "a Raw: sample that does not start its line"},
      {"Raw:1,2,3,4,5,6,7,8,9", "has no line end: cut off mid-line"},
      {"Raw:1,2,3,4,5,6,7,8,", "has no line end: cut off mid-line"},
  };
  return cases;
}

TEST(MotionCalTest, ABadRawLineStopsWithFileLineAndReason) {
  for (const BadLine& bad : BadLines()) {
    const std::string message = ReadError("Raw:0,0,0,0,0,0,1,1,1\n" + bad.line);
    EXPECT_EQ(message.rfind("board.log:2: ", 0), 0u) << message;
    EXPECT_TRUE(Contains(message, bad.reason)) << message;
    EXPECT_TRUE(Contains(message, "--bad_rows=skip")) << message;
  }
}

TEST(MotionCalTest, ABadRawLineIsSkippedCountedAndListedUnderSkip) {
  for (const BadLine& bad : BadLines()) {
    // A good line after it, unless the bad line is the last one, cut off.
    const bool ended = bad.line.back() == '\n';
    const std::string text =
        "Raw:0,0,0,0,0,0,1,1,1\n" + bad.line + (ended ? "Raw:0,0,0,0,0,0,3,3,3\n" : "");
    const SampleTable t = ReadOk(text, Skipping());
    ASSERT_EQ(t.values.size(), ended ? 2u : 1u) << bad.line;
    EXPECT_EQ(t.skipped_row_count, 1);
    ASSERT_EQ(t.skipped_rows.size(), 1u);
    EXPECT_EQ(t.skipped_rows[0].line, 2);
    EXPECT_TRUE(Contains(t.skipped_rows[0].reason, bad.reason)) << t.skipped_rows[0].reason;
    EXPECT_FALSE(Contains(t.skipped_rows[0].reason, "board.log")) << t.skipped_rows[0].reason;
    EXPECT_EQ(t.LineOf(0), 1);
    if (ended) {
      EXPECT_EQ(t.values[1], Eigen::Vector3d(3, 3, 3));
      EXPECT_EQ(t.LineOf(1), 3);
    }
  }
}

TEST(MotionCalTest, ListsTheFirstSkippedLinesAndCountsThemAll) {
  std::string text;
  for (int i = 0; i < 20; ++i) text += "Raw:0,0,0,0,0,0,1,1,1\nRaw:0,0,0\n";
  const SampleTable t = ReadOk(text, Skipping());
  EXPECT_EQ(t.values.size(), 20u);
  EXPECT_EQ(t.skipped_row_count, 20);
  ASSERT_EQ(t.skipped_rows.size(), kListedSkippedRows);
  for (std::size_t k = 0; k < kListedSkippedRows; ++k) {
    EXPECT_EQ(t.skipped_rows[k].line, 2 * static_cast<int64_t>(k) + 2);
  }
  EXPECT_EQ(t.LineOf(19), 39);
}

TEST(MotionCalTest, AStreamWithoutRawLinesSaysWhatItFound) {
  EXPECT_EQ(ReadError(""), "board.log: empty file: no Raw: sample lines");
  EXPECT_EQ(ReadError("hello\nCal1:1,2\n\n"), "board.log: 3 lines, none a Raw: sample line");
  EXPECT_EQ(ReadError("x\n"), "board.log: 1 line, none a Raw: sample line");
  const std::string uni = ReadError("Uni:0.1,0,9.8,0,0,0,20.5,3.1,-40\n");
  EXPECT_TRUE(Contains(uni, "1 Uni: line not read: MotionCal reads only Raw: lines")) << uni;
  const std::string all_bad = ReadError("Raw:1\nRaw:2\n", Skipping());
  EXPECT_TRUE(Contains(all_bad,
                       "2 lines, none a Raw: sample line that could be read (2 bad "
                       "Raw: lines skipped, the first at line 1: "))
      << all_bad;
}

TEST(MotionCalTest, ColumnOptionsAreRefused) {
  SamplesCsvOptions options;
  options.columns = {"x", "y", "z"};
  const std::string message = ReadError("Raw:0,0,0,0,0,0,1,1,1\n", options);
  EXPECT_TRUE(Contains(message, "--columns does not apply to MotionCal's serial stream"))
      << message;
  options = SamplesCsvOptions();
  options.imu_column = "imu";
  EXPECT_TRUE(Contains(ReadError("Raw:0,0,0,0,0,0,1,1,1\n", options), "--imu_column"));
}

// Messages show a file name that is not text escaped, as every reader does.
TEST(MotionCalTest, MessagesShowTheSourceAsText) {
  SampleTable table;
  const Status status = ReadMotionCalText("Raw:1\n", "bad\xFFname", {}, &table);
  EXPECT_EQ(status.message().rfind("bad\\xffname:1: ", 0), 0u) << status.message();
}

// The bundled AK8963 recording (0.15 µT per count) as the stream a board prints for MotionCal:
// its field in 0.1 µT counts, rounded as a board's int(µT * 10) would print it (to nearest
// here), with made-up accelerometer and gyroscope values, a banner, and Uni:/Cal1:/Cal2: lines
// in between, CRLF as Serial.println ends them.
struct WrittenStream {
  std::string text;
  std::vector<Eigen::Vector3d> counts;  // The magnetometer values written, 0.1 µT.
  std::vector<int64_t> lines;           // The line of each Raw: line.
  int64_t other_lines = 0;
};

WrittenStream WwrAsMotionCalStream() {
  SampleTable wwr;
  EXPECT_TRUE(ReadSamplesCsvFile(kWwr, {}, &wwr).ok());
  WrittenStream stream;
  int64_t line = 0;
  auto add_other = [&stream, &line](const std::string& text) {
    stream.text += text + "\r\n";
    ++line;
    ++stream.other_lines;
  };
  add_other("Adafruit AHRS - IMU Calibration!");
  add_other("Calibration filesys test");
  add_other("Sensor:       AK8963");
  for (std::size_t i = 0; i < wwr.values.size(); ++i) {
    const Eigen::Vector3d counts(std::round(wwr.values[i].x() * 1.5),  // 0.15 µT / 0.1 µT.
                                 std::round(wwr.values[i].y() * 1.5),
                                 std::round(wwr.values[i].z() * 1.5));
    const int k = static_cast<int>(i);
    stream.text += "Raw:" + std::to_string(k % 41 - 20) + "," + std::to_string(-k % 13) + "," +
                   std::to_string(8192 - k % 7) + "," + std::to_string(k % 5 - 2) + ",0," +
                   std::to_string(-(k % 3)) + "," + std::to_string(static_cast<int>(counts.x())) +
                   "," + std::to_string(static_cast<int>(counts.y())) + "," +
                   std::to_string(static_cast<int>(counts.z())) + "\r\n";
    stream.counts.push_back(counts);
    stream.lines.push_back(++line);
    if (i % 10 == 0) add_other("Uni:0.00,0.00,9.80,0.0000,0.0000,0.0000,1.00,2.00,3.00");
    if (i % 100 == 50)
      add_other("Cal1:0.000,0.000,0.000,0.000,0.000,0.000,0.000,0.000,0.000,0.000");
    if (i % 100 == 99)
      add_other("Cal2:1.0000,0.0000,0.0000,0.0000,1.0000,0.0000,0.0000,0.0000,1.0");
  }
  return stream;
}

TEST(MotionCalTest, ReadsABundledRecordingWrittenAsAStream) {
  const WrittenStream stream = WwrAsMotionCalStream();
  ASSERT_EQ(stream.counts.size(), 1139u);
  SampleTable table;
  const Status status = ReadSamplesBytes(stream.text, "wwr.log", {}, &table);  // --format=auto
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(table.format, "motioncal");
  ASSERT_EQ(table.values.size(), stream.counts.size());
  ASSERT_EQ(table.accel.size(), stream.counts.size());
  ASSERT_EQ(table.gyro.size(), stream.counts.size());
  for (std::size_t i = 0; i < stream.counts.size(); ++i) {
    ASSERT_EQ(table.values[i], stream.counts[i]) << i;
    ASSERT_EQ(table.LineOf(i), stream.lines[i]) << i;
  }
  EXPECT_EQ(table.accel[0], Eigen::Vector3d(-20.0 / 8192, 0, 1));
  EXPECT_EQ(table.gyro[3], Eigen::Vector3d(1.0 / 16, 0, 0));
  EXPECT_EQ(table.other_lines, stream.other_lines);
  EXPECT_EQ(table.skipped_row_count, 0);
}

// `ironfit fit FILE`, no flags: the stream is told by content and its 0.1 µT values are read
// in µT, so its fit is the original recording's fit (read with --sensor=ak8963) up to the
// rounding to 0.1 µT: no sample moves by more than 0.05 µT on each axis, 0.05·√3 µT in all,
// and a least-squares radius cannot move further than its samples do.
TEST(MotionCalTest, FitsABundledRecordingWrittenAsAStreamLikeTheOriginal) {
  const std::string stream_path = TempPath("wwr_motioncal.log");
  WriteFile(stream_path, WwrAsMotionCalStream().text);
  const std::string stream_json = TempPath("wwr_motioncal.json");
  const std::string original_json = TempPath("wwr_original.json");
  const CliRun stream_run = RunIronfit("fit --json=" + stream_json + " " + stream_path, "stream");
  ASSERT_EQ(stream_run.exit_status, 0) << stream_run.err << stream_run.out;
  const CliRun original_run =
      RunIronfit("fit --sensor=ak8963 --json=" + original_json + " " + kWwr, "original");
  ASSERT_EQ(original_run.exit_status, 0) << original_run.err;
  const nlohmann::json stream_imu = nlohmann::json::parse(Slurp(stream_json))["imus"][0];
  const nlohmann::json original_imu = nlohmann::json::parse(Slurp(original_json))["imus"][0];
  EXPECT_EQ(stream_imu["samples"]["read"], 1139);
  const double rounding_ut = 0.05 * std::sqrt(3.0);
  EXPECT_NEAR(stream_imu["fit"]["radius_ut"].get<double>(),
              original_imu["fit"]["radius_ut"].get<double>(), rounding_ut);
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_NEAR(stream_imu["fit"]["offset_ut"][axis].get<double>(),
                original_imu["fit"]["offset_ut"][axis].get<double>(), rounding_ut);
  }
}

}  // namespace
}  // namespace ironfit
