// The samples CSV reader on the files loggers and apps write (io/samples_csv.h): no header,
// columns by number, phyphox's names and units, RFC 4180 quotes, bad rows skipped, a last line
// cut off, accelerometer columns, a column that looks like a sensor id; and a bundled recording
// rewritten in each of those forms, read back to the same values.
#include <gtest/gtest.h>

#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>

#include "common/parallel_for.h"
#include "io/samples_csv.h"
#include "tests/testing.h"

namespace ironfit {
namespace {

Status Read(const std::string& text, SampleTable* table, const SamplesCsvOptions& options) {
  return ReadSamplesCsvText(text, "f.csv", options, table);
}

SampleTable ReadOk(const std::string& text, const SamplesCsvOptions& options = {}) {
  SampleTable table;
  const Status status = Read(text, &table, options);
  EXPECT_TRUE(status.ok()) << status.message() << "\nreading: " << text;
  return table;
}

std::string ReadError(const std::string& text, const SamplesCsvOptions& options = {}) {
  SampleTable table;
  const Status status = Read(text, &table, options);
  EXPECT_EQ(status.code(), Status::Code::kBadInput) << "read succeeded: " << text;
  return status.message();
}

#define EXPECT_HAS(message, fragment) \
  EXPECT_NE((message).find(fragment), std::string::npos) << "message: " << (message)

SamplesCsvOptions Columns(std::vector<std::string> columns) {
  SamplesCsvOptions options;
  options.columns = std::move(columns);
  return options;
}

SamplesCsvOptions Skipping(SamplesCsvOptions options = {}) {
  options.bad_rows = BadRows::kSkip;
  return options;
}

TEST(SamplesCsvInputsTest, AFirstLineOfThreeNumbersIsXyzWithoutAHeader) {
  const SampleTable t = ReadOk("# Magneto\n1.5 -2 3\n4 5 6\n");
  ASSERT_EQ(t.values.size(), 2u);
  EXPECT_EQ(t.values[0], Eigen::Vector3d(1.5, -2, 3));
  EXPECT_EQ(t.LineOf(0), 2);  // The first line of numbers is a row, after the comment.
  EXPECT_EQ(t.LineOf(1), 3);
  EXPECT_EQ(t.header_line, 0);
  EXPECT_EQ(t.columns, (std::array<std::string, 3>{"1", "2", "3"}));
  // A decimal comma with semicolons: the commas are not separators.
  EXPECT_EQ(ReadOk("1,5;-2;3\n").values[0], Eigen::Vector3d(1.5, -2, 3));
  EXPECT_EQ(ReadOk("1,-2,3").values[0], Eigen::Vector3d(1, -2, 3));
  // Its rows are checked as any: a row's message names its line and the first line's fields.
  EXPECT_HAS(ReadError("1,2,3\n4,5\n"), "f.csv:2: has 2 fields, the first line has 3");
  EXPECT_HAS(ReadError("1,2\n"), "f.csv:1: this line holds numbers, not a header: 2 columns");
}

TEST(SamplesCsvInputsTest, MoreThanThreeNumbersNeedColumnsByNumber) {
  const std::string four = ReadError("0.01,1,2,3\n0.02,4,5,6\n");
  EXPECT_HAS(four, "f.csv:1: this line holds numbers, not a header: 4 columns");
  EXPECT_HAS(four, "read without one, they are numbered from 1");
  EXPECT_HAS(four, "--columns=2,3,4");
  // The likely field is last: after a time stamp and the accelerometer and gyroscope.
  EXPECT_HAS(ReadError("0,1,2,3,4,5,6,7,8,9\n"), "--columns=8,9,10");
  const SampleTable t = ReadOk("0.01,1,2,3\n0.02,4,5,6\n", Columns({"2", "3", "4"}));
  EXPECT_EQ(t.values[1], Eigen::Vector3d(4, 5, 6));
  EXPECT_EQ(t.columns, (std::array<std::string, 3>{"2", "3", "4"}));
  EXPECT_EQ(ReadOk("0.01,1,2,3\n", Columns({"4", "2", "3"})).values[0], Eigen::Vector3d(3, 1, 2));
  const std::string beyond = ReadError("0.01,1,2,3\n", Columns({"2", "3", "5"}));
  EXPECT_HAS(beyond,
             "f.csv:1: no column '5' (the file has no header line: its 4 columns are "
             "numbered from 1)");
  EXPECT_HAS(ReadError("0.01,1,2,3\n", Columns({"x", "y", "z"})), "no column 'x'");
}

TEST(SamplesCsvInputsTest, ColumnsByNumberWithAHeaderAndNamesThatAreNumbers) {
  EXPECT_EQ(ReadOk("t,a,b,c\n0,1,2,3\n", Columns({"2", "3", "4"})).values[0],
            Eigen::Vector3d(1, 2, 3));
  // A header name that is a number is matched as a name first: "1" is the fourth column.
  EXPECT_EQ(ReadOk("t,3,2,1\n0,30,20,10\n", Columns({"1", "2", "3"})).values[0],
            Eigen::Vector3d(10, 20, 30));
  // A name and a number for the same column.
  EXPECT_HAS(ReadError("t,x,y,z\n0,1,2,3\n", Columns({"x", "2", "z"})),
             "'x' and '2' are the same column (2)");
}

TEST(SamplesCsvInputsTest, SpacesAroundNamesInFlagsAreIgnored) {
  SamplesCsvOptions options = Columns({"MagX", " MagY", " MagZ "});
  options.imu_column = " imu ";
  options.accel_columns = {" ax", "ay ", " 4"};
  const SampleTable t = ReadOk("imu,ax,ay,az,MagX,MagY,MagZ\nA,0.1,0.2,0.9,1,2,3\n", options);
  EXPECT_EQ(t.values[0], Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(t.imu_names, (std::vector<std::string>{"A"}));
  ASSERT_EQ(t.accel.size(), 1u);
  EXPECT_EQ(t.accel[0], Eigen::Vector3d(0.1, 0.2, 0.9));  // Column 4 is az.
  EXPECT_HAS(ReadError("x,y,z\n1,2,3\n", Columns({"x", " ", "z"})), "--columns: empty column name");
  EXPECT_HAS(ReadError("x,y,z\n1,2,3\n", Columns({"x", " X", "z"})), "names a column twice");
}

TEST(SamplesCsvInputsTest, PhyphoxNamesAndUnitsInTheHeader) {
  const SampleTable t = ReadOk(
      "\"Time (s)\",\"Magnetic field x (µT)\",\"Magnetic field y (µT)\",\"Magnetic field z "
      "(µT)\",\"Absolute field (µT)\"\n0.01,-13.6,27.4,-17.0,34.8\n");
  EXPECT_EQ(t.values[0], Eigen::Vector3d(-13.6, 27.4, -17.0));
  EXPECT_EQ(t.columns[0], "Magnetic field x (µT)");
  EXPECT_EQ(t.declared_ut_per_value, 1.0);
  struct Case {
    const char* unit;
    double ut_per_value;
  };
  for (const Case& c : std::vector<Case>{{"µT", 1},
                                         {"\xCE\xBCT", 1},  // GREEK SMALL LETTER MU.
                                         {"uT", 1},
                                         {"mT", 1000},
                                         {"nT", 0.001},
                                         {"G", 100},
                                         {"gauss", 100},
                                         {"mG", 0.1},
                                         {"counts", 0},
                                         {"m/s^2", 0}}) {
    const std::string u = c.unit;
    const std::string header = "mx (" + u + "),my (" + u + "),mz [" + u + "]\n1,2,3\n";
    EXPECT_EQ(ReadOk(header).declared_ut_per_value, c.ut_per_value) << header;
  }
  EXPECT_EQ(ReadOk("x,y,z\n1,2,3\n").declared_ut_per_value, 0.0);
  // Units that disagree declare nothing: the sensor flags say.
  EXPECT_EQ(ReadOk("x (uT),y (uT),z (mG)\n1,2,3\n").declared_ut_per_value, 0.0);
  // --columns finds a column by its name without the unit too.
  EXPECT_EQ(ReadOk("t (s),a (uT),b (uT),c (uT)\n0,1,2,3\n", Columns({"a", "b", "c"})).values[0],
            Eigen::Vector3d(1, 2, 3));
}

TEST(SamplesCsvInputsTest, QuotedFieldsFollowRfc4180) {
  SamplesCsvOptions by_imu;
  by_imu.imu_column = "sensor, name";
  const SampleTable t = ReadOk(
      "\"sensor, name\",\"x\",y,z\n\"c,d\",1,2,3\n\"a\"\"b\",\"4\", \"5\" "
      ",6\n\"\"\"q\"\"\",7,8,9\n",
      by_imu);
  EXPECT_EQ(t.imu_names, (std::vector<std::string>{"c,d", "a\"b", "\"q\""}));
  EXPECT_EQ(t.values[1], Eigen::Vector3d(4, 5, 6));
  EXPECT_EQ(t.values[2], Eigen::Vector3d(7, 8, 9));
  // Spaces separate, and a quoted name holds spaces.
  const SampleTable spaced = ReadOk("\"Time (s)\" \"x (uT)\" \"y (uT)\" \"z (uT)\"\n0 1 2 3\n");
  EXPECT_EQ(spaced.values[0], Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(spaced.columns[2], "z (uT)");
  EXPECT_HAS(ReadError("x,y,z\n1,\"2,3\n"),
             "f.csv:2: field 2: a quote (\") is opened and not closed on this line");
  EXPECT_HAS(ReadError("x,y,z\n1,\"2\"3,3\n"), "f.csv:2: field 2: text after the closing quote");
  EXPECT_HAS(ReadError("\"x,y,z\n1,2,3\n"), "f.csv:1: the header's field 1: a quote");
  // A quoted separator is text: one field, so a row of "1,2" in quotes has two fields.
  EXPECT_HAS(ReadError("x,y,z\n\"1,2\",3\n"), "f.csv:2: has 2 fields");
}

TEST(SamplesCsvInputsTest, BadRowsAreSkippedCountedAndListed) {
  const std::string text =
      "x,y,z\n1,2,3\n1,abc,3\n4,5,6\n7,8\n# note\n9,9,9,9\n,1,1\n1,2,nan\n1,2,1e999\n10,11,12\n";
  const std::string stopped = ReadError(text);
  EXPECT_HAS(stopped, "f.csv:3: column 'y' (field 2): 'abc' is not a number");
  const SampleTable t = ReadOk(text, Skipping());
  ASSERT_EQ(t.values.size(), 3u);
  EXPECT_EQ(t.values[2], Eigen::Vector3d(10, 11, 12));
  EXPECT_EQ(t.LineOf(1), 4);
  EXPECT_EQ(t.LineOf(2), 11);
  EXPECT_EQ(t.skipped_row_count, 6);
  ASSERT_EQ(t.skipped_rows.size(), kListedSkippedRows);
  EXPECT_EQ(t.skipped_rows[0].line, 3);
  EXPECT_EQ(t.skipped_rows[0].reason, "column 'y' (field 2): 'abc' is not a number");
  EXPECT_EQ(t.skipped_rows[1].line, 5);
  EXPECT_HAS(t.skipped_rows[1].reason, "has 2 fields");
  EXPECT_EQ(t.skipped_rows[4].line, 9);  // Lines 3, 5, 7, 8, 9 listed; 10 counted.
  // Nothing of a skipped row is kept: not its IMU id, not its flag.
  SamplesCsvOptions imu = Skipping();
  imu.imu_column = "imu";
  imu.overflow_column = "hofl";
  const SampleTable by_imu = ReadOk("imu,x,y,z,hofl\nA,1,2,3,0\nB,1,2,3,yes\nC,x,2,3,1\n", imu);
  EXPECT_EQ(by_imu.imu_names, (std::vector<std::string>{"A"}));
  EXPECT_EQ(by_imu.imu.size(), 1u);
  EXPECT_EQ(by_imu.overflow.size(), 1u);
  EXPECT_EQ(by_imu.skipped_row_count, 2);
  const std::string all_bad = ReadError("x,y,z\na,b,c\n1,2\n", Skipping());
  EXPECT_HAS(all_bad, "f.csv: no samples: all 2 rows were skipped as bad (the first, line 2:");
}

TEST(SamplesCsvInputsTest, SkippedRowsAreTheSameWithAnyThreadSetting) {
  std::string text = "x,y,z\n";
  for (int i = 0; i < 400000; ++i) {
    text += i % 1000 == 7 ? "1,bad,3\n" : std::to_string(i) + ",2,3\n";
  }
  const int before = ParallelThreads();
  SetParallelThreads(1);
  const SampleTable one = ReadOk(text, Skipping());
  SetParallelThreads(4);  // The text is over 4 MB: four ranges.
  const SampleTable four = ReadOk(text, Skipping());
  SetParallelThreads(before);
  EXPECT_EQ(one.skipped_row_count, 400);
  EXPECT_EQ(four.skipped_row_count, 400);
  ASSERT_EQ(four.skipped_rows.size(), kListedSkippedRows);
  for (std::size_t k = 0; k < kListedSkippedRows; ++k) {
    EXPECT_EQ(four.skipped_rows[k].line, one.skipped_rows[k].line);
    EXPECT_EQ(four.skipped_rows[k].line, 2 + 7 + 1000 * static_cast<int64_t>(k));
  }
  EXPECT_EQ(one.values, four.values);
  EXPECT_EQ(one.lines, four.lines);
  EXPECT_EQ(four.LineOf(four.values.size() - 1), 400001);
}

// The rule of io/samples_csv.h: a last line without a line end that does not parse, or whose
// last field has fewer decimals than that of every row before it (up to 16), is cut off.
TEST(SamplesCsvInputsTest, ALastLineCutOffIsRefusedOrSkipped) {
  const std::string rows = "x,y,z\n1.000001,2.000001,4.009551\n1.000002,2.000002,4.009552\n";
  const std::string cut = rows + "1.000003,2.000003,4.0095";  // Written up to here.
  const std::string stopped = ReadError(cut);
  EXPECT_HAS(stopped,
             "f.csv:4: its last field '4.0095' has 4 decimals, the 2 rows before it at "
             "least 6");
  EXPECT_HAS(stopped, "looks cut off");
  EXPECT_HAS(stopped, "--bad_rows=skip");
  const SampleTable skipped = ReadOk(cut, Skipping());
  EXPECT_EQ(skipped.values.size(), 2u);
  EXPECT_EQ(skipped.skipped_row_count, 1);
  ASSERT_EQ(skipped.skipped_rows.size(), 1u);
  EXPECT_EQ(skipped.skipped_rows[0].line, 4);
  EXPECT_HAS(skipped.skipped_rows[0].reason, "looks cut off");
  // Cut before its last field: fewer fields.
  const std::string short_row = ReadError(rows + "1.000003,2.00");
  EXPECT_HAS(short_row, "f.csv:4: has 2 fields");
  EXPECT_HAS(short_row, "looks cut off");
  EXPECT_HAS(short_row, "--bad_rows=skip");
  EXPECT_EQ(ReadOk(rows + "1.000003,2.00", Skipping()).values.size(), 2u);
  EXPECT_HAS(ReadError(rows + "1.000003,"), "looks cut off");  // An empty last field.
  // Whole: as many decimals as the rows before, or more; or integers; or no row before it.
  EXPECT_EQ(ReadOk(rows + "1.000003,2.000003,4.009553").values.size(), 3u);
  EXPECT_EQ(ReadOk(rows + "1,2,4.1234567").values.size(), 3u);
  EXPECT_EQ(ReadOk("x,y,z\n1,2,3\n4,5,6").values.size(), 2u);
  EXPECT_EQ(ReadOk("x,y,z\n1.5,2,3.5\n4,5,6.25").values.size(), 2u);  // 2 decimals, at least 1.
  EXPECT_EQ(ReadOk("x,y,z\n1,2,3.5").values.size(), 1u);
  // A line end after it: a row like any, even with fewer decimals.
  EXPECT_EQ(ReadOk(rows + "1.000003,2.000003,4.0095\n").values.size(), 3u);
  // The price of the rule: a hand-made last row with fewer decimals than all before it.
  EXPECT_HAS(ReadError("x,y,z\n1.25,2.25,3.25\n1,2,3"), "f.csv:3: its last field '3' has 0");
}

TEST(SamplesCsvInputsTest, AccelerometerColumnsAreKeptWithTheSamples) {
  SamplesCsvOptions options;
  options.accel_columns = {"ax", "ay", "az"};
  const std::string text = "t,ax,ay,az,x,y,z\n0,0.1,0.2,0.9,1,2,3\n1,0.0,-0.1,1.0,4,5,6\n";
  const SampleTable t = ReadOk(text, options);
  ASSERT_EQ(t.accel.size(), 2u);
  EXPECT_EQ(t.accel[1], Eigen::Vector3d(0.0, -0.1, 1.0));
  EXPECT_EQ(t.values[1], Eigen::Vector3d(4, 5, 6));
  EXPECT_EQ(t.accel_unit, "");
  EXPECT_TRUE(ReadOk(text).accel.empty());  // Not asked for.
  const std::string bad = "t,ax,ay,az,x,y,z\n0,0.1,g,0.9,1,2,3\n1,0,0,1,4,5,6\n";
  EXPECT_HAS(ReadError(bad, options),
             "f.csv:2: accelerometer column 'ay' (field 3): 'g' is not a finite number");
  const SampleTable skipped = ReadOk(bad, Skipping(options));
  EXPECT_EQ(skipped.accel.size(), skipped.values.size());
  EXPECT_EQ(skipped.accel[0], Eigen::Vector3d(0, 0, 1));
  options.accel_columns = {"ax", "ay", "x"};
  EXPECT_HAS(ReadError(text, options), "column 'x' cannot be both a field and an accelerometer");
  options.accel_columns = {"ax", "ay", "w"};
  EXPECT_HAS(ReadError(text, options), "f.csv:1: no accelerometer column 'w' in the header");
  options.accel_columns = {"2", "3", "4"};
  EXPECT_EQ(ReadOk(text, options).accel[0], Eigen::Vector3d(0.1, 0.2, 0.9));
}

TEST(SamplesCsvInputsTest, AColumnThatLooksLikeASensorIdIsSuspected) {
  const SampleTable two = ReadOk("I,x,y,z\n0,1,2,3\n1,1,2,3\n0,4,5,6\n");
  EXPECT_EQ(two.suspected_imu_column, "I");
  EXPECT_EQ(two.suspected_imu_values, 2u);
  EXPECT_EQ(ReadOk("Device_ID,x,y,z\na,1,2,3\nb,1,2,3\nc,1,2,3\n").suspected_imu_values, 3u);
  EXPECT_EQ(ReadOk("sensor,x,y,z\n0,1,2,3\n0,1,2,3\n").suspected_imu_column, "");  // One value.
  std::string many = "id,x,y,z\n";
  for (int i = 0; i < 17; ++i) many += std::to_string(i) + ",1,2,3\n";
  EXPECT_EQ(ReadOk(many).suspected_imu_column, "");  // A row counter, not a sensor.
  EXPECT_EQ(ReadOk("temp,x,y,z\n0,1,2,3\n1,1,2,3\n").suspected_imu_column, "");
  SamplesCsvOptions given;
  given.imu_column = "I";
  EXPECT_EQ(ReadOk("I,x,y,z\n0,1,2,3\n1,1,2,3\n", given).suspected_imu_column, "");
}

// datasets/ckexplorer-lsm9ds1/samples.csv rewritten as other loggers write it.
class RewrittenRecordingTest : public ::testing::Test {
 protected:
  void SetUp() override {
    text_ = Slurp(std::string(IRONFIT_SOURCE_DIR) + "/datasets/ckexplorer-lsm9ds1/samples.csv");
    original_ = ReadOk(text_);
    ASSERT_GT(original_.values.size(), 1000u);
    std::istringstream in(text_);
    std::string line;
    std::getline(in, line);  // x,y,z
    while (std::getline(in, line)) rows_.push_back(line);
  }
  // Each row's fields given to `rewrite`, the results as lines.
  template <typename Rewrite>
  std::string Rewritten(const std::string& header, Rewrite rewrite) const {
    std::string out = header;
    for (std::size_t i = 0; i < rows_.size(); ++i) {
      std::vector<std::string> fields;
      std::istringstream row(rows_[i]);
      for (std::string field; std::getline(row, field, ',');) fields.push_back(field);
      out += rewrite(i, fields) + "\n";
    }
    return out;
  }

  std::string text_;
  SampleTable original_;
  std::vector<std::string> rows_;
};

// The decimal point moved two places right: the same digits, in µT for a file in gauss.
std::string TimesHundred(const std::string& number) {
  const std::size_t point = number.find('.');
  std::string digits = number;
  std::string fraction = point == std::string::npos ? "" : number.substr(point + 1);
  std::string whole = point == std::string::npos ? number : number.substr(0, point);
  fraction.resize(std::max<std::size_t>(fraction.size(), 2), '0');
  whole += fraction.substr(0, 2);
  fraction = fraction.substr(2);
  return whole + (fraction.empty() ? "" : "." + fraction);
}

TEST_F(RewrittenRecordingTest, MagnetosHeaderlessXyzGivesTheSameValues) {
  const std::string magneto = Rewritten("", [](std::size_t, const std::vector<std::string>& f) {
    return f[0] + " " + f[1] + " " + f[2];
  });
  const SampleTable t = ReadOk(magneto);
  EXPECT_EQ(t.values, original_.values);
  EXPECT_EQ(t.separator, ' ');
}

TEST_F(RewrittenRecordingTest, ATimeStampFirstWithoutAHeaderGivesTheSameValues) {
  const std::string stamped = Rewritten("", [](std::size_t i, const std::vector<std::string>& f) {
    return std::to_string(0.01 * static_cast<double>(i)) + "," + f[0] + "," + f[1] + "," + f[2];
  });
  EXPECT_HAS(ReadError(stamped), "--columns=2,3,4");
  EXPECT_EQ(ReadOk(stamped, Columns({"2", "3", "4"})).values, original_.values);
}

TEST_F(RewrittenRecordingTest, PhyphoxInMicroteslaGivesTheSameValues) {
  const std::string phyphox = Rewritten(
      "\"Time (s)\",\"Magnetic field x (µT)\",\"Magnetic field y (µT)\",\"Magnetic field z "
      "(µT)\"\n",
      [](std::size_t i, const std::vector<std::string>& f) {
        return std::to_string(0.01 * static_cast<double>(i)) + "," + TimesHundred(f[0]) + "," +
               TimesHundred(f[1]) + "," + TimesHundred(f[2]);
      });
  const SampleTable t = ReadOk(phyphox);
  ASSERT_EQ(t.values.size(), original_.values.size());
  EXPECT_EQ(t.declared_ut_per_value, 1.0);
  // The same decimal digits: each parse is correctly rounded, and so is the division by 100,
  // so the two differ by at most two roundings.
  const double eps = std::numeric_limits<double>::epsilon();
  for (std::size_t i = 0; i < t.values.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      const double gauss = original_.values[i][k];
      EXPECT_NEAR(t.values[i][k] / 100.0, gauss, 2 * eps * std::abs(gauss)) << i;
    }
  }
}

TEST_F(RewrittenRecordingTest, ItsLastLineCutOffIsRefusedOrSkipped) {
  // The last row "...,-0.06258" written up to "-0.06", as an unplugged logger leaves it. This
  // file's numbers have 3 to 5 decimals (the shortest that round-trip): a cut that leaves 3 or
  // more looks whole to the rule, and is read as a number.
  const std::string cut = text_.substr(0, text_.size() - 4);
  ASSERT_EQ(cut.substr(cut.size() - 5), "-0.06");
  const std::string message = ReadError(cut);
  EXPECT_HAS(message, "f.csv:" + std::to_string(rows_.size() + 1) + ": its last field");
  EXPECT_HAS(message, "--bad_rows=skip");
  const SampleTable t = ReadOk(cut, Skipping());
  ASSERT_EQ(t.values.size(), original_.values.size() - 1);
  EXPECT_TRUE(std::equal(t.values.begin(), t.values.end(), original_.values.begin()));
  EXPECT_EQ(t.skipped_row_count, 1);
}

}  // namespace
}  // namespace ironfit

namespace ironfit {
namespace {

// Whole numbers take a shortcut past std::from_chars (io/csv_rows.cc); every field must still
// read as the double from_chars gives, bit for bit (−0 included), and anything that is not a
// whole number of at most 15 digits must take the general path to the same value.
TEST(SamplesCsvInputsTest, WholeNumbersReadAsFromCharsReadsThem) {
  const std::vector<std::string> fields = {"0",
                                           "-0",
                                           "7",
                                           "-7",
                                           "007",
                                           "-00120",
                                           "32767",
                                           "-32768",
                                           "123456789012345",
                                           "-999999999999999",
                                           "1234567890123456",
                                           "9007199254740993",
                                           "12.5",
                                           "-0.0",
                                           "1e3",
                                           "-2E-2",
                                           "15.",
                                           "+42",
                                           "4096"};
  std::string text = "x,y,z\n";
  std::vector<double> expected;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const std::string row[3] = {fields[i], fields[(i + 5) % fields.size()],
                                fields[(i + 11) % fields.size()]};
    text += row[0] + "," + row[1] + "," + row[2] + "\n";
    for (const std::string& field : row) {
      const char* begin = field.data() + (field[0] == '+' ? 1 : 0);
      double value = 0.0;
      std::from_chars(begin, field.data() + field.size(), value);
      expected.push_back(value);
    }
  }
  const SampleTable table = ReadOk(text);
  ASSERT_EQ(table.values.size(), fields.size());
  for (std::size_t i = 0; i < fields.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      const double read = table.values[i][k];
      const double want = expected[3 * i + k];
      EXPECT_EQ(std::memcmp(&read, &want, sizeof(double)), 0)
          << "row " << i << " field " << k << ": " << read << " instead of " << want;
    }
  }
}

}  // namespace
}  // namespace ironfit
