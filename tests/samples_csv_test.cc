#include "io/samples_csv.h"

#include <gtest/gtest.h>

#include <sstream>

#include "common/parallel_for.h"
#include "tests/samples_read_checks.h"

namespace ironfit {
namespace {

Status Read(const std::string& text, SampleTable* table, SamplesCsvOptions options = {}) {
  std::istringstream in(text);
  return ReadSamplesCsv(in, "f.csv", options, table);
}

SampleTable ReadOk(const std::string& text, SamplesCsvOptions options = {}) {
  return ReadOkWith(Read, text, options);
}

// The message of a read that must fail with kBadInput.
std::string ReadError(const std::string& text, SamplesCsvOptions options = {}) {
  return ReadErrorWith(Read, text, options);
}

TEST(SamplesCsvTest, ReadsCommaSeparatedWithLineNumbers) {
  const SampleTable t = ReadOk("x,y,z\n1,2,3\n# a comment\n\n-4.5,5e1,+6\n");
  ASSERT_EQ(t.values.size(), 2u);
  EXPECT_EQ(t.values[1], Eigen::Vector3d(-4.5, 50, 6));
  EXPECT_EQ(t.LineOf(0), 2);
  EXPECT_EQ(t.LineOf(1), 5);
  EXPECT_EQ(t.columns[0], "x");
}

// Line numbers across the parallel ranges of a large file, with and without skipped lines.
TEST(SamplesCsvTest, LineNumbersSurviveParallelParsing) {
  std::string regular = "x,y,z\n";
  std::string irregular = "# log\nx,y,z\n";
  for (int i = 0; i < 300000; ++i) {
    const std::string row = std::to_string(i) + "," + std::to_string(-i) + ",1\n";
    regular += row;
    irregular += row;
    if (i % 1000 == 999) irregular += "# marker\n\n";
  }
  const SampleTable a = ReadOk(regular);
  ASSERT_EQ(a.values.size(), 300000u);
  EXPECT_TRUE(a.lines.empty());
  EXPECT_EQ(a.LineOf(0), 2);
  EXPECT_EQ(a.LineOf(299999), 300001);
  EXPECT_EQ(a.values[200000], Eigen::Vector3d(200000, -200000, 1));
  const SampleTable b = ReadOk(irregular);
  ASSERT_EQ(b.values.size(), 300000u);
  // Row i sits after the comment, the header and two lines per completed thousand.
  for (int i : {0, 999, 1000, 123456, 299999}) {
    EXPECT_EQ(b.LineOf(i), 3 + i + 2 * (i / 1000)) << i;
    EXPECT_EQ(b.values[i], Eigen::Vector3d(i, -i, 1)) << i;
  }
  const std::string bad = regular + "1,2\n";
  EXPECT_NE(ReadError(bad).find("f.csv:300002: has 2 fields"), std::string::npos);
}

// The one thread setting decides how many ranges the rows are cut into; the table is the same.
TEST(SamplesCsvTest, ReadsTheSameTableWithAnyThreadSetting) {
  std::string text = "imu,x,y,z\n";
  for (int i = 0; i < 400000; ++i) {
    text += std::string(i % 3 == 0 ? "a" : "b") + "," + std::to_string(i) + ",-1,2\n";
    if (i % 5000 == 4999) text += "# marker\n";
  }
  SamplesCsvOptions options;
  options.imu_column = "imu";
  const int before = ParallelThreads();
  SetParallelThreads(1);
  const SampleTable one = ReadOk(text, options);
  SetParallelThreads(4);  // Four ranges: the text is over 5 MB.
  const SampleTable four = ReadOk(text, options);
  SetParallelThreads(before);
  ASSERT_EQ(one.values.size(), 400000u);
  EXPECT_EQ(one.values, four.values);
  EXPECT_EQ(one.lines, four.lines);
  EXPECT_EQ(one.imu, four.imu);
  EXPECT_EQ(one.imu_names, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(four.imu_names, one.imu_names);
  EXPECT_EQ(four.LineOf(399999), 1 + 400000 + 79);  // After the header and 79 markers.
}

TEST(SamplesCsvTest, PicksColumnsByNameAndIgnoresOthers) {
  const SampleTable t = ReadOk("time,mz,ax,my,mx\n0.1,3,9,2,1\n");
  EXPECT_EQ(t.values[0], Eigen::Vector3d(1, 2, 3));
  SamplesCsvOptions options;
  options.columns = {"ax", "mx", "my"};
  EXPECT_EQ(ReadOk("time,mz,ax,my,mx\n0.1,3,9,2,1\n", options).values[0], Eigen::Vector3d(9, 1, 2));
}

TEST(SamplesCsvTest, AcceptsSeparatorsAndLineEndings) {
  const Eigen::Vector3d expected(1.5, -2, 3);
  EXPECT_EQ(ReadOk("x;y;z\r\n1.5;-2;3\r\n").values[0], expected);
  EXPECT_EQ(ReadOk("x;y;z\n1,5;-2;3\n").values[0], expected);  // Decimal comma.
  EXPECT_EQ(ReadOk("x\ty\tz\n1.5\t-2\t3\n").values[0], expected);
  EXPECT_EQ(ReadOk("x y   z\n  1.5  -2 3  \n").values[0], expected);
  EXPECT_EQ(ReadOk("\xEF\xBB\xBFx, y, z\n 1.5 , -2 , 3\n").values[0], expected);
  EXPECT_EQ(ReadOk("\"x\",\"y\",\"z\"\n1.5,-2,3").values[0], expected);  // No final newline.
  EXPECT_EQ(ReadOk("X,Y,Z\n1.5,-2,3\r\n1,1,1\n").values.size(), 2u);     // Mixed endings.
}

TEST(SamplesCsvTest, AmbiguousOrMissingColumnsAreNamed) {
  EXPECT_NE(ReadError("x,y,z,mx,my,mz\n1,2,3,4,5,6\n").find("--columns"), std::string::npos);
  const std::string missing = ReadError("a,b,c\n1,2,3\n");
  EXPECT_NE(missing.find("f.csv:1:"), std::string::npos) << missing;
  EXPECT_NE(missing.find("a,b,c"), std::string::npos) << missing;
  SamplesCsvOptions options;
  options.columns = {"x", "y", "w"};
  EXPECT_NE(ReadError("x,y,z\n1,2,3\n", options).find("'w'"), std::string::npos);
  EXPECT_NE(ReadError("x,y,z,x\n1,2,3,4\n").find("twice"), std::string::npos);
  options.columns = {"x", "x", "z"};
  EXPECT_NE(ReadError("x,y,z\n1,2,3\n", options).find("twice"), std::string::npos);
  SamplesCsvOptions imu_is_field;
  imu_is_field.imu_column = "x";
  EXPECT_NE(ReadError("x,y,z\n1,2,3\n", imu_is_field).find("both a field and the IMU id"),
            std::string::npos);
}

TEST(SamplesCsvTest, ErrorsNameFileLineAndColumn) {
  struct Case {
    std::string text;
    std::string fragment;
  };
  const std::vector<Case> cases = {
      {"x,y,z\n1,2,3\n1,2\n", "f.csv:3: has 2 fields"},
      {"x,y,z\n1,2,3,4\n", "f.csv:2: has 4 fields"},
      {"x,y,z\n1,abc,3\n", "f.csv:2: column 'y' (field 2): 'abc' is not a number"},
      {"x,y,z\n1,2,nan\n", "f.csv:2: column 'z' (field 3): 'nan' is not a finite number"},
      {"x,y,z\n1,2,3\n-inf,2,3\n", "f.csv:3: column 'x' (field 1): '-inf' is not a finite"},
      {"x,y,z\n1e400,2,3\n", "f.csv:2: column 'x' (field 1): '1e400' is out of the range"},
      {"x,y,z\n1,,3\n", "f.csv:2: column 'y' (field 2): empty field"},
      {"x,y,z\n1,2\x01,3\n", "'2\\x01' is not a number"},
      {"x,y,z\n1,2,3 4\n", "'3 4' is not a number"},
      {"x,y,z\n1,+-2,3\n", "'+-2' is not a number"},
      {"x;y;z\n1;2\t3;4\n", "is not a number"},
      {"", "f.csv: empty file"},
      {"# only a comment\n\n", "f.csv: empty file"},
      {"x,y,z\n", "f.csv: has a header but no samples"},
      // Three numbers are a file without a header (tests/samples_csv_inputs_test.cc); more
      // need --columns.
      {"1,2,3,4\n4,5,6,7\n", "f.csv:1: this line holds numbers, not a header: 4 columns"},
      {"x,y,z\n" + std::string(70000, '1') + "\n", "f.csv:2: line is longer than"},
  };
  for (const Case& c : cases) {
    const std::string message = ReadError(c.text);
    EXPECT_NE(message.find(c.fragment), std::string::npos)
        << "message: " << message << "\nexpected: " << c.fragment;
  }
}

TEST(SamplesCsvTest, CountsMustBeWholeAndInRange) {
  SamplesCsvOptions counts;
  counts.integers_only = true;
  counts.min_value = -32768;
  counts.max_value = 32767;
  counts.range_description = "int16 counts";
  EXPECT_EQ(ReadOk("x,y,z\n-32768,0,32767\n", counts).values.size(), 1u);
  const std::string fraction = ReadError("x,y,z\n1,2.5,3\n", counts);
  EXPECT_NE(fraction.find("f.csv:2: column 'y' (field 2): '2.5' is not a whole count"),
            std::string::npos)
      << fraction;
  const std::string range = ReadError("x,y,z\n1,2,3\n1,2,40000\n", counts);
  EXPECT_NE(range.find("f.csv:3: column 'z' (field 3): '40000' is outside -32768..32767"),
            std::string::npos)
      << range;
}

TEST(SamplesCsvTest, GroupsRowsByImu) {
  SamplesCsvOptions options;
  options.imu_column = "imu";
  const SampleTable t = ReadOk("imu,x,y,z\nB,1,1,1\nA,2,2,2\nB,3,3,3\n", options);
  EXPECT_EQ(t.imu_names, (std::vector<std::string>{"B", "A"}));
  EXPECT_EQ(t.imu, (std::vector<uint32_t>{0, 1, 0}));
  options.imu_column = "sensor";
  EXPECT_NE(ReadError("imu,x,y,z\nB,1,1,1\n", options).find("no IMU column 'sensor'"),
            std::string::npos);
  options.imu_column = "imu";
  EXPECT_NE(ReadError("imu,x,y,z\n,1,1,1\n", options).find("f.csv:2: empty IMU id"),
            std::string::npos);
}

TEST(SamplesCsvTest, ReadsOverflowFlagsAndStatusBytes) {
  SamplesCsvOptions options;
  options.find_overflow_column = true;
  const SampleTable hofl = ReadOk("x,y,z,hofl\n1,2,3,0\n1,2,3,1\n", options);
  EXPECT_EQ(hofl.overflow, (std::vector<uint8_t>{0, 1}));
  EXPECT_EQ(hofl.overflow_column, "hofl");
  // ST2: HOFL is bit 3 (0x08); bit 4 (BITM, 0x10) is not an overflow.
  const SampleTable st2 = ReadOk("x,y,z,ST2\n1,2,3,16\n1,2,3,24\n1,2,3,8\n", options);
  EXPECT_EQ(st2.overflow, (std::vector<uint8_t>{0, 1, 1}));
  EXPECT_NE(ReadError("x,y,z,hofl\n1,2,3,yes\n", options).find("f.csv:2: overflow column"),
            std::string::npos);
  EXPECT_TRUE(ReadOk("x,y,z,hofl\n1,2,3,1\n").overflow.empty());  // Not asked for.
}

// One rule for text (common/utf8.h): an IMU id, a column name or any other field of a data row
// that is not well-formed UTF-8 is refused with the line and the bytes, and what is accepted is
// kept byte for byte. ED A0 80 is U+D800, a UTF-16 surrogate: a lenient check once let it in.
TEST(SamplesCsvTest, TextThatIsNotUtf8IsRefusedWithTheLineAndTheBytes) {
  SamplesCsvOptions by_imu;
  by_imu.imu_column = "imu";
  const std::string surrogate = ReadError("imu,x,y,z\na,1,1,1\n\xED\xA0\x80,2,2,2\n", by_imu);
  EXPECT_NE(surrogate.find("f.csv:3: IMU id '\\xed\\xa0\\x80' in column 'imu' is not UTF-8 "
                           "text (Latin-1? save the file as UTF-8)"),
            std::string::npos)
      << surrogate;
  const std::string overlong = ReadError("imu,x,y,z\n\xC0\xAF,2,2,2\n", by_imu);
  EXPECT_NE(overlong.find("f.csv:2: IMU id '\\xc0\\xaf'"), std::string::npos) << overlong;

  const std::string column = ReadError("t,m\xE9x,y,z\n0,1,2,3\n", {});
  EXPECT_NE(column.find("f.csv:1: column name 'm\\xe9x' (column 2) is not UTF-8 text (Latin-1? "
                        "save the file as UTF-8)"),
            std::string::npos)
      << column;
  // A column no one asked for is refused too: apply writes the header and rows back.
  const std::string unused = ReadError(
      "x,y,z,temp \xB0"
      "C\n1,2,3,21\n",
      {});
  EXPECT_NE(unused.find("f.csv:1: column name 'temp \\xb0C' (column 4)"), std::string::npos)
      << unused;
  const std::string field = ReadError("x,y,z,note\n1,2,3,ok\n1,2,3,caf\xE9\n", {});
  EXPECT_NE(field.find("f.csv:3: column 'note' (field 4): 'caf\\xe9' is not UTF-8 text"),
            std::string::npos)
      << field;
  // A comment is neither read nor written back: it may hold anything.
  EXPECT_EQ(ReadOk("# caf\xE9\nx,y,z\n1,2,3\n").values.size(), 1u);

  // A name asked for that no header can hold is said to be so.
  SamplesCsvOptions latin1;
  latin1.columns = {"m\xE9x", "y", "z"};
  EXPECT_NE(ReadError("x,y,z\n1,2,3\n", latin1)
                .find("--columns: 'm\\xe9x' is not UTF-8 text, as a column name must be"),
            std::string::npos);
  SamplesCsvOptions imu_latin1;
  imu_latin1.imu_column = "\xB5";
  EXPECT_NE(ReadError("x,y,z\n1,2,3\n", imu_latin1).find("--imu_column: '\\xb5'"),
            std::string::npos);
}

TEST(SamplesCsvTest, NamesThatAreUtf8AreKeptAsWritten) {
  SamplesCsvOptions options;
  // Matched regardless of ASCII case; the table holds the header's spelling.
  options.columns = {"mÉ_x", "mé_y", "mé_z"};
  options.imu_column = "capteur µ";
  const SampleTable t = ReadOk("capteur µ,MÉ_X,mé_y,mé_z,note\n𝔞-µT,1,2,3,«ok»\n", options);
  EXPECT_EQ(t.columns, (std::array<std::string, 3>{"MÉ_X", "mé_y", "mé_z"}));
  EXPECT_EQ(t.imu_names, (std::vector<std::string>{"𝔞-µT"}));
  EXPECT_EQ(t.values[0], Eigen::Vector3d(1, 2, 3));
  // The names read are the names that find the columns again (what apply does).
  SamplesCsvOptions again = options;
  again.columns.assign(t.columns.begin(), t.columns.end());
  EXPECT_EQ(ReadOk("capteur µ,MÉ_X,mé_y,mé_z,note\n𝔞-µT,1,2,3,«ok»\n", again).values, t.values);
}

// A file name is the file system's bytes: shown escaped, never refused, never raw.
TEST(SamplesCsvTest, AFileNameThatIsNotUtf8IsShownEscaped) {
  SampleTable table;
  std::istringstream in("x,y,z\n1,2\n");
  const Status status = ReadSamplesCsv(in, "r\xE9sultat\n.csv", {}, &table);
  EXPECT_EQ(status.message().rfind("r\\xe9sultat\\x0a.csv:2: has 2 fields", 0), 0u)
      << status.message();
  std::istringstream good("x,y,z\n1,2,3\n");
  ASSERT_TRUE(ReadSamplesCsv(good, "r\xE9sultat.csv", {}, &table).ok());
  EXPECT_EQ(table.source, "r\\xe9sultat.csv");
}

TEST(SamplesCsvTest, MissingFileIsBadInput) {
  SampleTable table;
  const Status status = ReadSamplesCsvFile("/nonexistent/samples.csv", {}, &table);
  EXPECT_EQ(status.code(), Status::Code::kBadInput);
  EXPECT_NE(status.message().find("/nonexistent/samples.csv: cannot open"), std::string::npos);
}

}  // namespace
}  // namespace ironfit
