// The live session (pipeline/live_session.h) and its line reader (io/live_lines.h): lines told
// apart as `fit` tells them in a file, samples kept exactly when farther than the spacing from
// every kept one, and the gates' verdict held for --settle_s before the session is done.
#include "pipeline/live_session.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "io/live_lines.h"
#include "pipeline/spaced_samples.h"
#include "solver/synthetic.h"

namespace ironfit {
namespace {

std::string RawLine(const Eigen::Vector3d& field_ut) {
  char line[128];
  std::snprintf(line, sizeof(line), "Raw:0,0,8192,0,0,0,%d,%d,%d",
                static_cast<int>(std::lround(field_ut.x() * 10)),
                static_cast<int>(std::lround(field_ut.y() * 10)),
                static_cast<int>(std::lround(field_ut.z() * 10)));
  return line;
}

TEST(LiveLineReaderTest, RawLinesAreSamplesAndUniCalAndTextAreOtherLines) {
  LiveLineReader reader{SamplesCsvOptions()};
  EXPECT_EQ(reader.Read("Adafruit AHRS - IMU Calibration!").kind, LiveLineKind::kOther);
  const LiveLine raw = reader.Read("Raw:-20,0,8192,-2,0,0,345,126,171");
  ASSERT_EQ(raw.kind, LiveLineKind::kSample);
  EXPECT_EQ(raw.value, Eigen::Vector3d(345, 126, 171));  // As written: 0.1 µT counts.
  EXPECT_TRUE(raw.has_imu);
  EXPECT_EQ(reader.format(), SamplesFormat::kMotionCal);
  EXPECT_EQ(reader.Read("Uni:-0.02,0.00,9.80,-0.0022,0.0000,0.0000,34.50,12.60,17.10").kind,
            LiveLineKind::kOther);
  EXPECT_EQ(reader.Read("Cal1:0,0,0,0,0,0,0,0,0,0").kind, LiveLineKind::kOther);
  SampleTable table;
  reader.DescribeTable(&table);
  EXPECT_EQ(table.format, "motioncal");
  EXPECT_DOUBLE_EQ(table.declared_ut_per_value, 0.1);
}

TEST(LiveLineReaderTest, ACutRawLineIsBadWithTheReadersReason) {
  LiveLineReader reader{SamplesCsvOptions()};
  ASSERT_EQ(reader.Read("Raw:0,0,8192,0,0,0,1,2,3").kind, LiveLineKind::kSample);
  const LiveLine cut = reader.Read("Raw:0,0,8192,0,0");
  EXPECT_EQ(cut.kind, LiveLineKind::kBad);
  EXPECT_NE(cut.problem.find("5"), std::string::npos) << cut.problem;  // The fields it has.
  const LiveLine tail = reader.Read("0,1,2Raw:0,0,8192,0,0,0,1,2,3");
  EXPECT_EQ(tail.kind, LiveLineKind::kBad);
  EXPECT_NE(tail.problem.find("does not start its line"), std::string::npos) << tail.problem;
}

TEST(LiveLineReaderTest, ACsvHeaderNamesTheColumnsOfTheRowsAfterIt) {
  LiveLineReader reader{SamplesCsvOptions()};
  EXPECT_EQ(reader.Read("time_ms,mx,my,mz").kind, LiveLineKind::kHeader);
  const LiveLine row = reader.Read("1000,10.5,-20,30");
  ASSERT_EQ(row.kind, LiveLineKind::kSample) << row.problem;
  EXPECT_EQ(row.value, Eigen::Vector3d(10.5, -20, 30));
  EXPECT_EQ(reader.Read("# battery 3.9 V").kind, LiveLineKind::kOther);
  EXPECT_EQ(reader.Read("1010,10.5,oops,30").kind, LiveLineKind::kBad);
  SampleTable table;
  reader.DescribeTable(&table);
  EXPECT_EQ(table.columns[0], "mx");
}

TEST(LiveLineReaderTest, RowsWithoutAHeaderAreCsvColumnsByNumber) {
  LiveLineReader reader{SamplesCsvOptions()};
  const LiveLine row = reader.Read("1.5,2.5,3.5");
  ASSERT_EQ(row.kind, LiveLineKind::kSample) << row.problem;
  EXPECT_EQ(row.value, Eigen::Vector3d(1.5, 2.5, 3.5));
  EXPECT_EQ(reader.format(), SamplesFormat::kCsv);
}

// Exactly ArduPilot's rule, whatever the grid: every two kept samples are farther apart than
// the spacing, and every dropped one lies within the spacing of a kept one (by brute force).
TEST(LiveSessionTest, ASampleIsKeptExactlyWhenFartherThanTheSpacingFromEveryKeptOne) {
  LiveOptions options;
  options.spacing_ut = 2.0;
  LiveSession session(options, "test");
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> coordinate(-6.0, 6.0);  // Dense: many close pairs.
  std::vector<Eigen::Vector3d> sent;
  for (int k = 0; k < 3000; ++k) {
    // Whole 0.1 µT counts, as a Raw: line carries them.
    const Eigen::Vector3d field_ut(std::round(coordinate(random) * 10) / 10,
                                   std::round(coordinate(random) * 10) / 10,
                                   std::round(coordinate(random) * 10) / 10);
    sent.push_back(field_ut);
    session.AddLine(RawLine(field_ut));
  }
  const SampleTable kept = session.KeptTable();
  std::vector<Eigen::Vector3d> kept_ut;
  for (const Eigen::Vector3d& value : kept.values) kept_ut.push_back(value * 0.1);
  ASSERT_EQ(static_cast<int64_t>(kept_ut.size()), session.counts().kept);
  EXPECT_EQ(session.counts().kept + session.counts().dropped_close, 3000);
  for (std::size_t a = 0; a < kept_ut.size(); ++a) {
    for (std::size_t b = a + 1; b < kept_ut.size(); ++b) {
      ASSERT_GT((kept_ut[a] - kept_ut[b]).norm(), 2.0 - 1e-9) << a << " " << b;
    }
  }
  for (const Eigen::Vector3d& field_ut : sent) {
    double nearest_ut = 1e9;
    for (const Eigen::Vector3d& k : kept_ut)
      nearest_ut = std::min(nearest_ut, (k - field_ut).norm());
    ASSERT_LE(nearest_ut, 2.0 + 1e-9);
  }
  // Stream line numbers: the first line is always kept.
  EXPECT_EQ(kept.LineOf(0), 1);
}

TEST(LiveSessionTest, EveryGateMustHoldForSettleSecondsOfRefits) {
  SyntheticOptions synthetic_options;
  synthetic_options.samples = 3000;
  synthetic_options.noise_ut = 0.15;
  const SyntheticSamples synthetic = MakeSyntheticSamples(synthetic_options);
  LiveOptions options;
  options.settle_s = 2.0;
  LiveSession session(options, "test");
  for (int k = 0; k < 2000; ++k) session.AddLine(RawLine(synthetic.field_ut[k]));
  ASSERT_TRUE(session.Refit(10.0));
  ASSERT_FALSE(session.run().results.empty());
  ASSERT_TRUE(session.run().results[0].fit_ok) << session.run().results[0].status.message();
  EXPECT_FALSE(session.Settled(10.0));
  EXPECT_FALSE(session.Settled(11.9));
  EXPECT_TRUE(session.Settled(12.0));
  EXPECT_FALSE(session.Refit(12.5)) << "no new sample: no refit";
  // Samples off the sphere (a magnet brought near) fail the rms gate: the hold starts again.
  for (int k = 2000; k < 3000; ++k) {
    session.AddLine(RawLine(synthetic.field_ut[k] * 1.3 + Eigen::Vector3d(20, 0, 0)));
  }
  ASSERT_TRUE(session.Refit(13.0));
  EXPECT_FALSE(session.Settled(20.0));
  EXPECT_EQ(session.HeldSeconds(20.0), 0.0);
}

// fit --spacing_ut: each IMU spaced on its own, in file order, every per-row member kept with
// its row.
TEST(KeepSpacedSamplesTest, EachImuIsSpacedOnItsOwnAndEveryRowMemberFollows) {
  SampleTable table;
  table.values = {{0, 0, 0}, {0, 0, 0}, {1, 0, 0}, {5, 0, 0}, {0.5, 0, 0}};
  table.imu = {0, 1, 0, 0, 1};
  table.imu_names = {"a", "b"};
  table.accel = {{1, 0, 0}, {2, 0, 0}, {3, 0, 0}, {4, 0, 0}, {5, 0, 0}};
  table.first_line = 2;
  SensorChain chain;  // Generic, 1 µT per value.
  // IMU a: row 2 lies 1 µT from its row 0; IMU b: row 4 0.5 µT from its row 1. Row 1 is where
  // row 0 is, but of the other IMU: kept.
  EXPECT_EQ(KeepSpacedSamples(2.0, chain, &table), 2);
  ASSERT_EQ(table.values.size(), 3u);
  EXPECT_EQ(table.imu, (std::vector<uint32_t>{0, 1, 0}));
  EXPECT_EQ(table.lines, (std::vector<int64_t>{2, 3, 5}));
  EXPECT_EQ(table.accel[2], Eigen::Vector3d(4, 0, 0));
}

// A serial line at the wrong rate, a reset mid-line, a board printing anything: each line is a
// sample, another line or a bad one, never a crash, and the counts add up.
TEST(LiveSessionTest, AnyBytesAreCountedAsSamplesOtherOrBadLines) {
  LiveSession session(LiveOptions(), "noise");
  std::mt19937_64 random(11);
  const std::vector<std::string> starts = {
      "Raw:", "Raw:1,2,3,4,5,6,", "x,y,z", "1,2,", "Cal1:", ""};
  for (int k = 0; k < 20000; ++k) {
    std::string line = starts[random() % starts.size()];
    const int extra = static_cast<int>(random() % 40);
    for (int c = 0; c < extra; ++c) {
      // Mostly digits, commas and signs, sometimes any byte.
      const char* alphabet = "0123456789,,,--. e";
      line += random() % 8 == 0 ? static_cast<char>(random() % 256)
                                : alphabet[random() % std::strlen(alphabet)];
    }
    session.AddLine(line);
  }
  const LiveCounts& counts = session.counts();
  EXPECT_EQ(counts.received, 20000);
  EXPECT_EQ(counts.samples + counts.other + counts.bad, counts.received);
  EXPECT_EQ(counts.kept + counts.dropped_close, counts.samples);
  EXPECT_GT(counts.bad, 0);
  EXPECT_GT(counts.samples, 0);
  session.Refit(1.0);  // Whatever was kept: a fit or a reason, never a crash.
  LiveSnapshot snapshot;
  session.FillSnapshot(&snapshot);
  snapshot.source = "/dev/tty\xff";  // A name is bytes: it becomes U+FFFD, never an exception.
  EXPECT_NE(LiveSnapshotText(snapshot).find("/dev/tty\xef\xbf\xbd"), std::string::npos);
}

}  // namespace
}  // namespace ironfit
