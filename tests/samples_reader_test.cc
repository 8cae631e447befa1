// --format: telling a samples file's format by its content (io/samples_reader.h), on each format
// and on the edge cases (empty input, a byte-order mark, CRLF, a board's banner, a capture that
// began mid-line), and the dispatch to the reader of that format, from bytes and from a stream.
#include "io/samples_reader.h"

#include <gtest/gtest.h>

#include <sstream>
#include <string>

#include "io/motioncal.h"

namespace ironfit {
namespace {

const std::string kRaw = "Raw:0,0,8192,0,0,0,100,-200,300\n";

SamplesFormat Detect(const std::string& head) { return DetectSamplesFormat(head); }

TEST(SamplesReaderTest, NamesEachFormat) {
  for (SamplesFormat format : {SamplesFormat::kAuto, SamplesFormat::kCsv, SamplesFormat::kMotionCal,
                               SamplesFormat::kUlog}) {
    SamplesFormat parsed = SamplesFormat::kAuto;
    ASSERT_TRUE(ParseSamplesFormat(SamplesFormatName(format), &parsed));
    EXPECT_EQ(parsed, format);
  }
  SamplesFormat parsed = SamplesFormat::kCsv;
  EXPECT_FALSE(ParseSamplesFormat("MotionCal", &parsed));
  EXPECT_FALSE(ParseSamplesFormat("", &parsed));
}

TEST(SamplesReaderTest, DetectsUlogByItsMagic) {
  const std::string magic("ULog\x01\x12\x35\x01", 8);
  EXPECT_EQ(Detect(magic + std::string(8, '\0')), SamplesFormat::kUlog);
  // The magic's text alone is not a log.
  EXPECT_EQ(Detect("ULog,x,y,z\n"), SamplesFormat::kCsv);
}

TEST(SamplesReaderTest, DetectsMotionCalWhenTheFirstSampleIsARawLine) {
  EXPECT_EQ(Detect(kRaw), SamplesFormat::kMotionCal);
  EXPECT_EQ(Detect("Raw:1,2,3"), SamplesFormat::kMotionCal);  // Cut off: still the format.
  EXPECT_EQ(Detect("\xEF\xBB\xBF" + kRaw), SamplesFormat::kMotionCal);
  EXPECT_EQ(Detect("Adafruit AHRS - IMU Calibration!\r\n\r\nSensor:  LIS3MDL\r\n"
                   "Min Value:    -1600.00\r\nRaw:0,0,8192,0,0,0,100,-200,300\r\n"),
            SamplesFormat::kMotionCal);
  EXPECT_EQ(Detect("Cal1:0.000,0.000,0.000,0.000,0.000,0.000,0.000,0.000,0.000,50.000\n" + kRaw),
            SamplesFormat::kMotionCal);
  // The capture began in the middle of a Raw: line: its first line is the rest of it.
  EXPECT_EQ(Detect("0,16,-3,100,-200,300\r\n" + kRaw), SamplesFormat::kMotionCal);
}

TEST(SamplesReaderTest, DetectsCsvOtherwise) {
  EXPECT_EQ(Detect(""), SamplesFormat::kCsv);
  EXPECT_EQ(Detect("x,y,z\n1,2,3\n"), SamplesFormat::kCsv);
  EXPECT_EQ(Detect("\xEF\xBB\xBFx;y;z\r\n1,5;2;3\r\n"), SamplesFormat::kCsv);
  EXPECT_EQ(Detect("# comment\nmx my mz\n1 2 3\n"), SamplesFormat::kCsv);
  // A row of numbers before the first Raw: line: the Raw: line is not the file's sample form.
  EXPECT_EQ(Detect("x,y,z\n1,2,3\n" + kRaw), SamplesFormat::kCsv);
  // Text alone, or a header naming a column Raw.
  EXPECT_EQ(Detect("hello\n"), SamplesFormat::kCsv);
  EXPECT_EQ(Detect("Raw,y,z\n1,2,3\n"), SamplesFormat::kCsv);
  EXPECT_EQ(Detect(" Raw:1,2,3\n"), SamplesFormat::kCsv);
}

TEST(SamplesReaderTest, ReadsEachTextFormatByContent) {
  SampleTable table;
  Status status = ReadSamplesBytes("banner\n" + kRaw, "board.log", {}, &table);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(table.format, "motioncal");
  EXPECT_EQ(table.values.at(0), Eigen::Vector3d(100, -200, 300));
  EXPECT_EQ(table.LineOf(0), 2);

  status = ReadSamplesBytes("x,y,z\n1,2,3\n", "f.csv", {}, &table);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(table.format, "csv");
  EXPECT_EQ(table.values.at(0), Eigen::Vector3d(1, 2, 3));
}

TEST(SamplesReaderTest, AStreamIsReadAsTheSameBytesAre) {
  const std::string text = "banner\r\n" + kRaw + "Cal1:1\n" + kRaw;
  SampleTable from_bytes;
  ASSERT_TRUE(ReadSamplesBytes(text, "stdin", {}, &from_bytes).ok());
  std::istringstream in(text);
  SampleTable from_stream;
  const Status status = ReadSamplesStream(in, "stdin", {}, &from_stream);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(from_stream.format, "motioncal");
  EXPECT_EQ(from_stream.values, from_bytes.values);
  EXPECT_EQ(from_stream.lines, from_bytes.lines);
  EXPECT_EQ(from_stream.other_lines, 2);
}

// --format=csv on MotionCal's stream: the CSV reader's own message, and a hint to the format,
// from bytes and from a stream alike.
TEST(SamplesReaderTest, CsvOnAMotionCalStreamFailsWithAHint) {
  SamplesCsvOptions options;
  options.format = SamplesFormat::kCsv;
  const std::string text = "Adafruit AHRS\n" + kRaw + kRaw;
  SampleTable table;
  const Status from_bytes = ReadSamplesBytes(text, "board.log", options, &table);
  ASSERT_EQ(from_bytes.code(), Status::Code::kBadInput);
  SampleTable plain;
  const Status csv_alone = ReadSamplesCsvText(text, "board.log", options, &plain);
  EXPECT_EQ(from_bytes.message().rfind(csv_alone.message(), 0), 0u) << from_bytes.message();
  EXPECT_NE(from_bytes.message().find("looks like MotionCal's serial stream of Raw: lines: "
                                      "--format=motioncal"),
            std::string::npos)
      << from_bytes.message();
  std::istringstream in(text);
  const Status from_stream = ReadSamplesStream(in, "board.log", options, &table);
  EXPECT_EQ(from_stream.message(), from_bytes.message());
}

TEST(SamplesReaderTest, CsvFailuresOfOtherFilesGetNoHint) {
  SampleTable table;
  const Status status = ReadSamplesBytes("x,y,z\n1,2\n", "f.csv", {}, &table);
  ASSERT_EQ(status.code(), Status::Code::kBadInput);
  EXPECT_EQ(status.message().find("MotionCal"), std::string::npos) << status.message();
}

TEST(SamplesReaderTest, MotionCalOnACsvFileSaysNoRawLines) {
  SamplesCsvOptions options;
  options.format = SamplesFormat::kMotionCal;
  SampleTable table;
  const Status status = ReadSamplesBytes("x,y,z\n1,2,3\n", "f.csv", options, &table);
  EXPECT_EQ(status.message(), "f.csv: 2 lines, none a Raw: sample line");
}

}  // namespace
}  // namespace ironfit
