#include "tests/bad_input_cases.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "common/utf8.h"
#include "io/truth_json.h"
#include "solver/synthetic.h"
#include "tests/cli_run.h"

namespace ironfit {

std::string ReplaceAll(std::string text, const std::string& from, const std::string& to) {
  for (std::size_t at = text.find(from); at != std::string::npos;
       at = text.find(from, at + to.size())) {
    text.replace(at, from.size(), to);
  }
  return text;
}

Bytes Text(std::string bytes) {
  return [bytes] { return bytes; };
}

BadInputCase Case(std::string name, std::string args, Bytes input) {
  BadInputCase c;
  c.name = std::move(name);
  c.args = std::move(args);
  c.input = std::move(input);
  return c;
}

// gtest prints a failing case's parameter: its name says which row it is.
void PrintTo(const BadInputCase& c, std::ostream* out) { *out << c.name; }

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

// ---------------------------------------------------------------------------------------------
// Inputs.

// A distorted sphere of samples in µT (offset (25, -40, 12), axis ratios 1.1/1/0.92, rotated,
// 0.3 µT noise): what a good recording looks like.
std::vector<Eigen::Vector3d> Sphere(int samples, Coverage coverage = Coverage::kFull) {
  SyntheticOptions options;
  options.samples = samples;
  options.coverage = coverage;
  options.cap_deg = 10.0;
  options.distortion = DistortionFromAxes({1.1, 1.0, 0.92}, {20.0, -30.0, 45.0});
  return MakeSyntheticSamples(options).field_ut;
}

// One row per sample, "PREFIX x,y,z" with 6 decimals (or whole counts).
std::string Rows(const std::vector<Eigen::Vector3d>& samples, const std::string& prefix = "",
                 bool counts = false) {
  std::string text;
  char row[160];
  for (const Eigen::Vector3d& s : samples) {
    std::snprintf(row, sizeof(row), counts ? "%.0f,%.0f,%.0f\n" : "%.6f,%.6f,%.6f\n", s.x(), s.y(),
                  s.z());
    text += prefix + row;
  }
  return text;
}

// 300 good samples in µT under the header x,y,z: line 1 the header, lines 2..301 the rows.
std::string Good() { return "x,y,z\n" + Rows(Sphere(300)); }

// The same field as AK8963 counts at the default ASA (0.15 µT/LSB).
std::string GoodCounts() {
  std::vector<Eigen::Vector3d> counts = Sphere(300);
  for (Eigen::Vector3d& c : counts) c = (c / 0.15).array().round();
  return "x,y,z\n" + Rows(counts, "", true);
}

// text with `row` as its line `line` (1-based); the lines from there on move down one.
std::string WithLine(const std::string& text, int line, const std::string& row) {
  std::size_t at = 0;
  for (int k = 1; k < line; ++k) at = text.find('\n', at) + 1;
  return text.substr(0, at) + row + "\n" + text.substr(at);
}

// text with one more column, `name`, holding `value` on every row.
std::string WithColumn(const std::string& text, const std::string& name, const std::string& value) {
  const std::size_t header_end = text.find('\n');
  return text.substr(0, header_end) + "," + name + "\n" +
         ReplaceAll(text.substr(header_end + 1), "\n", "," + value + "\n");
}

// As Windows' "Unicode" (UTF-16LE with its byte-order mark) saves ASCII text.
std::string Utf16(const std::string& text) {
  std::string utf16 = "\xFF\xFE";
  for (char c : text) utf16 += std::string{c, '\0'};
  return utf16;
}

std::string Crlf(const std::string& text) { return ReplaceAll(text, "\n", "\r\n"); }

// Every other line ends in CRLF, as after an edit on another system.
std::string MixedLineEndings(const std::string& text) {
  std::string out;
  int line = 0;
  for (char c : text) {
    if (c == '\n' && ++line % 2 == 0) out += '\r';
    out += c;
  }
  return out;
}

// A spreadsheet's export in a locale with a decimal comma: ';' between the fields.
std::string DecimalComma(const std::string& text) {
  return ReplaceAll(ReplaceAll(text, ",", ";"), ".", ",");
}

// Every field in double quotes.
std::string Quoted(const std::string& text) {
  std::string out = "\"";
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == ',') {
      out += "\",\"";
    } else if (text[i] == '\n') {
      out += i + 1 < text.size() ? "\"\n\"" : "\"\n";
    } else {
      out += text[i];
    }
  }
  return out;
}

// Rows of the IMU column "sensor": IMU a has a good sphere, IMU b only `b_samples`.
std::string TwoImus(int b_samples) {
  const std::vector<Eigen::Vector3d> all = Sphere(300 + b_samples);
  const std::vector<Eigen::Vector3d> a(all.begin(), all.begin() + 300);
  const std::vector<Eigen::Vector3d> b(all.begin() + 300, all.end());
  return "sensor,x,y,z\n" + Rows(a, "a,") + Rows(b, "b,");
}

// A valid calibration of Good(), made once by `ironfit fit --json`.
const Json& GoodCalibration() {
  static const Json calibration = [] {
    // A directory per process: ctest -j runs each case as a process of its own.
    const std::string dir =
        testing::TempDir() + "/bad_input_calibration." + std::to_string(getpid());
    fs::create_directories(dir);
    WriteFile(dir + "/samples.csv", Good());
    const std::string command = std::string(IRONFIT_BINARY) + " fit --json=" + dir + "/cal.json " +
                                dir + "/samples.csv >/dev/null 2>&1 </dev/null";
    EXPECT_EQ(std::system(command.c_str()), 0) << command;
    const std::string text = Slurp(dir + "/cal.json");
    fs::remove_all(dir);
    return Json::parse(text);
  }();
  return calibration;
}

// The calibration file `ironfit fit FLAGS --json` writes for `samples`.
std::string FitJson(const std::string& samples, const std::string& flags) {
  const std::string dir = testing::TempDir() + "/bad_input_fit." + std::to_string(getpid());
  fs::create_directories(dir);
  WriteFile(dir + "/samples.csv", samples);
  const std::string command = std::string(IRONFIT_BINARY) + " fit " + flags + " --json=" + dir +
                              "/cal.json " + dir + "/samples.csv >/dev/null 2>&1 </dev/null";
  EXPECT_EQ(std::system(command.c_str()), 0) << command;
  const std::string text = Slurp(dir + "/cal.json");
  fs::remove_all(dir);
  return text;
}

// Column and IMU names in UTF-8 beyond ASCII (a 2-byte é and µ, a 4-byte 𝔟): Good()'s rows
// twice, once for each of two IMUs.
const char* const kNonAsciiFlags = "--columns=mé_x,mé_y,mé_z --imu_column=capteur_µ";
std::string NonAsciiNames() {
  const std::string rows = Good().substr(Good().find('\n'));  // From the header's newline on.
  std::string a = ReplaceAll(rows, "\n", "\nµ-a,"), b = ReplaceAll(rows, "\n", "\n𝔟,");
  a.resize(a.size() - std::string("µ-a,").size());  // No row after the last newline.
  b.resize(b.size() - std::string("𝔟,").size());
  return "capteur_µ,mé_x,mé_y,mé_z" + a + b.substr(1);
}

// The good calibration with a change made to it.
Bytes Calibration(std::function<void(Json*)> change) {
  return [change] {
    Json calibration = GoodCalibration();
    change(&calibration);
    return calibration.dump(2);
  };
}

// The good calibration, with its fit's radius written as `number` (text JSON has no NaN).
Bytes CalibrationWithRadius(const std::string& number) {
  return [number] {
    Json calibration = GoodCalibration();
    calibration["imus"][0]["fit"]["radius_ut"] = 12345.5;
    return ReplaceAll(calibration.dump(2), "12345.5", number);
  };
}

// An AK8963 sensor block for the good calibration.
Json Ak8963Sensor(Json asa, Json bits) {
  return {{"model", "ak8963"}, {"asa", asa}, {"bits", bits}, {"sensitivity_ut_per_lsb", 0.15}};
}

// A truth file as `ironfit synth --truth` writes it, with a change made to it.
Bytes Truth(std::function<void(Json*)> change) {
  return [change] {
    SyntheticOptions options;  // Sphere()'s truth; the samples are not needed.
    options.samples = 1;
    options.distortion = DistortionFromAxes({1.1, 1.0, 0.92}, {20.0, -30.0, 45.0});
    Json truth = Json::parse(TruthToJson(MakeSyntheticSamples(options).truth, 0.3).dump());
    change(&truth);
    return truth.dump(2);
  };
}

const auto kUnchanged = [](Json*) {};

// An awkward but valid file was read as the plain one: its calibration file ({out}) holds the
// same min/max to the last bit (the same decimal digits give the same doubles), and so the
// same fit.
void SameNumbersAsGood(const CaseRun& run) {
  const Json& good = GoodCalibration()["imus"][0];
  const Json imu = Json::parse(Slurp(run.dir + "/out"))["imus"][0];
  ASSERT_EQ(good["fit"]["offset_ut"].size(), 3u);  // Else null would equal null below.
  EXPECT_EQ(imu["samples"], good["samples"]);
  EXPECT_EQ(imu["minmax"]["offset_ut"], good["minmax"]["offset_ut"]);
  EXPECT_EQ(imu["minmax"]["scale_ut"], good["minmax"]["scale_ut"]);
  EXPECT_EQ(imu["fit"]["offset_ut"], good["fit"]["offset_ut"]);
  EXPECT_EQ(imu["fit"]["soft_iron"], good["fit"]["soft_iron"]);
}

// ---------------------------------------------------------------------------------------------
// The table.

std::vector<BadInputCase> Cases() {
  return {
      // --- The file's structure -----------------------------------------------------------
      Case("EmptyFile", "fit {in}", Text("")).Expect(2, {"{in}: empty file"}),
      Case("HeaderOnly", "fit {in}", Text("x,y,z\n"))
          .Expect(2, {"{in}: has a header but no samples"}),
      Case("HeaderOnlyWithoutNewline", "fit {in}", Text("x,y,z"))
          .Expect(2, {"{in}: has a header but no samples"}),
      // Three numbers a row are read as x, y, z; with a fourth column first the field columns
      // must be named.
      Case("NoHeader", "fit {in}", [] { return Rows(Sphere(50), "0.5,"); })
          .Expect(2, {"{in}:1: this line holds numbers, not a header", "--columns=2,3,4"}),
      Case("UnknownColumnNames", "fit {in}", Text("a,b,c\n1,2,3\n"))
          .Expect(2, {"{in}:1: no field columns x,y,z", "'a,b,c'", "--columns"}),
      Case("TwoSetsOfFieldColumns", "fit {in}", Text("x,y,z,mx,my,mz\n1,2,3,4,5,6\n"))
          .Expect(2, {"{in}:1: the header has both x,y,z and mx,my,mz"}),
      Case("DuplicateColumnName", "fit {in}", Text("x,y,z,x\n1,2,3,4\n"))
          .Expect(2, {"{in}:1: column 'x' appears twice in the header"}),
      Case("ColumnsFlagNamesAMissingColumn", "fit --columns=bx,by,bz {in}", [] { return Good(); })
          .Expect(2, {"{in}:1: no column 'bx' in the header 'x,y,z'"}),
      Case("ColumnsFlagWithTwoNames", "fit --columns=x,y {in}", [] { return Good(); })
          .Expect(2, {"--columns needs three column names"}),
      Case("MissingImuColumn", "fit --imu_column=sensor {in}", [] { return Good(); })
          .Expect(2, {"{in}:1: no IMU column 'sensor' in the header"}),
      Case("MissingField", "fit {in}", [] { return WithLine(Good(), 7, "1,2"); })
          .Expect(2, {"{in}:7: has 2 fields, the header has 3 (a missing field"}),
      Case("ExtraFields", "fit {in}", [] { return WithLine(Good(), 7, "1,2,3,4"); })
          .Expect(2, {"{in}:7: has 4 fields, the header has 3 (extra fields"}),
      Case("EmptyField", "fit {in}", [] { return WithLine(Good(), 7, "1,,3"); })
          .Expect(2, {"{in}:7: column 'y' (field 2): empty field"}),
      Case("NonNumericText", "fit {in}", [] { return WithLine(Good(), 7, "1,two,3"); })
          .Expect(2, {"{in}:7: column 'y' (field 2): 'two' is not a number"}),
      Case("DoubleSign", "fit {in}", [] { return WithLine(Good(), 7, "+-1,2,3"); })
          .Expect(2, {"{in}:7: column 'x' (field 1): '+-1' is not a number"}),
      Case("NaN", "fit {in}", [] { return WithLine(Good(), 7, "nan,2,3"); })
          .Expect(2, {"{in}:7: column 'x' (field 1): 'nan' is not a finite number"}),
      Case("Infinity", "fit {in}", [] { return WithLine(Good(), 7, "1,-inf,3"); })
          .Expect(2, {"{in}:7: column 'y' (field 2): '-inf' is not a finite number"}),
      Case("BeyondDouble", "fit {in}", [] { return WithLine(Good(), 7, "1,2,1e400"); })
          .Expect(2, {"{in}:7: column 'z' (field 3): '1e400' is out of the range of a double"}),
      // Denormals are numbers (from_chars reads them): the row is read, and the fit takes it for
      // the outlier it is.
      Case("DenormalsAreRead", "fit {in}",
           [] { return WithLine(Good(), 7, "1e-310,-4.9e-324,2.2250738585072014e-308"); })
          .Expect(0, {"IMU 0: 301 samples read, 300 used, 0 saturated, 1 outliers"}),
      Case("SampleBeyondAnyMagnetometer", "fit --json={out} {in}",
           [] { return WithLine(Good(), 7, "2e8,0,0"); })
          .Expect(2, {"{in}:7: column 'x' (field 1): '2e8' is outside", "beyond any magnetometer"}),
      Case("SampleBeyondAnyMagnetometerInGauss", "fit --input_scale=100 {in}",
           [] { return WithLine(Good(), 7, "0,-2e6,0"); })
          .Expect(2, {"{in}:7: column 'y' (field 2): '-2e6' is outside -1e+06..1e+06",
                      "beyond any magnetometer"}),
      Case("LineOf1MB", "fit {in}", [] { return WithLine(Good(), 7, std::string(1 << 20, '1')); })
          .Expect(2, {"{in}:7: line is longer than 65536 bytes"}),
      Case("HeaderOf1MB", "fit {in}",
           [] { return "x,y,z" + std::string(1 << 20, ' ') + "\n" + Rows(Sphere(20)); })
          .Expect(2, {"{in}:1: line is longer than 65536 bytes"}),
      Case("BinaryFile", "fit {in}",
           [] {
             // An executable's first bytes, then pseudo-random bytes of every value.
             std::string bytes = std::string("\177ELF\2\1\1", 7) + std::string(9, '\0');
             uint32_t state = 12345;
             for (int i = 0; i < 4096; ++i) {
               state = state * 1664525u + 1013904223u;
               bytes += static_cast<char>(state >> 24);
             }
             return bytes;
           })
          .Expect(2, {"{in}:1: the header holds", "binary (control) bytes"}),
      Case("BinaryBytesInARow", "fit {in}",
           [] { return WithLine(Good(), 7, "\x01\x02\x1b[2J,\xff\xfe,3"); })
          .Expect(2, {"{in}:7: column 'x' (field 1): '\\x01\\x02\\x1b[2J' is not a number"}),
      Case("NulInARow", "fit {in}", [] { return WithLine(Good(), 7, std::string("1,2\0,3", 6)); })
          .Expect(2, {"{in}:7: column 'y' (field 2): '2\\x00' is not a number"}),
      Case("NulInTheHeader", "fit {in}",
           [] { return std::string("x,y\0,z\n", 7) + Rows(Sphere(20)); })
          .Expect(2, {"{in}:1: the header holds 1 binary (control) byte:"}),
      Case("EndsMidLine", "fit {in}",
           [] {
             std::string text = Good();
             return text.substr(0, text.rfind(','));  // "x,y" of the last row, no newline.
           })
          .Expect(2, {"{in}:301: has 2 fields, the header has 3"}),
      Case("EndsAfterASeparator", "fit {in}",
           [] {
             std::string text = Good();
             return text.substr(0, text.rfind(',') + 1);
           })
          .Expect(2, {"{in}:301: column 'z' (field 3): empty field"}),
      Case("CommentsOnly", "fit {in}", Text("# recorded on the bench\n# nothing was logged\n"))
          .Expect(2, {"{in}: empty file: only blank lines and # comments"}),
      Case("BlankLinesOnly", "fit {in}", Text("\n\n   \n\t\n"))
          .Expect(2, {"{in}: empty file: only blank lines and # comments"}),
      Case("StdinEmpty", "fit -").Expect(2, {"stdin: empty file"}),
      Case("HundredsOfColumns", "fit --json={out} {in}",
           [] {
             std::string header, zeros;
             for (int k = 0; k < 500; ++k) {
               header += "c" + std::to_string(k) + ",";
               zeros += "0,";
             }
             return header + "x,y,z\n" + Rows(Sphere(300), zeros);
           })
          .Expect(0, {"IMU 0: 300 samples read, 300 used"})
          .Check(SameNumbersAsGood),
      Case("TooManyColumns", "fit {in}",
           [] {
             std::string header = "x,y,z";
             for (int k = 0; k < 5000; ++k) header += ",c" + std::to_string(k);
             return header + "\n";
           })
          .Expect(2, {"{in}:1: the header has 5003 columns; at most 4096"}),
      Case("TabHeaderSemicolonRows", "fit {in}",
           [] { return "x\ty\tz\n" + ReplaceAll(Rows(Sphere(20)), ",", ";"); })
          .Expect(2, {"{in}:2: has 1 field, the header has 3",
                      "the header separates fields with a tab, this line has ';'"}),
      Case("TabAndSemicolonInOneRow", "fit {in}",
           [] { return WithLine(DecimalComma(Good()), 7, "1;2\t3"); })
          .Expect(2, {"{in}:7: has 2 fields, the header has 3",
                      "the header separates fields with ';', this line has a tab"}),
      // A decimal comma needs another separator: with commas it is a row of six fields.
      Case("DecimalCommaWithCommaSeparator", "fit {in}",
           [] { return WithLine(Good(), 7, "1,5,2,5,3,5"); })
          .Expect(2, {"{in}:7: has 6 fields, the header has 3 (extra fields"}),
      // Old Mac OS line ends: one line of CRs. The message must say so, not "binary".
      Case("CarriageReturnsOnly", "fit {in}", [] { return ReplaceAll(Good(), "\n", "\r"); })
          .Expect(2, {"{in}:1: lines end in a bare carriage return"}),
      // Endless input: the read stops at the first line that is too long, or at a header that
      // is no good, instead of filling memory.
      Case("DevZero", "fit /dev/zero").Expect(2, {"/dev/zero:1: line is longer than 65536 bytes"}),
      Case("EndlessGarbageOnStdin", "fit -")
          .StdinFrom("yes 'not a header'")
          .Expect(2, {"stdin:1: no field columns x,y,z", "'not,a,header'"}),
      Case("EndlessZerosAfterAHeader", "fit -")
          .StdinFrom("printf 'x,y,z\\n1,2,3\\n'; cat /dev/zero")
          .Expect(2, {"stdin:3: line is longer than 65536 bytes"}),
      Case("ApplyToDevZero", "apply --calibration={aux} /dev/zero")
          .Aux(Calibration(kUnchanged))
          .Expect(2, {"/dev/zero:1: line is longer than 65536 bytes"}),
      Case("Utf16File", "fit {in}", [] { return Utf16(Good()); })
          .Expect(2, {"{in}:1: UTF-16 text (byte-order mark FF FE): save the file as UTF-8"}),
      Case("Utf16OnStdin", "fit - <{in}", [] { return Utf16(Good()); })
          .Expect(2, {"stdin:1: UTF-16 text (byte-order mark FF FE): save the file as UTF-8"}),
      Case("RepeatedHeader", "fit {in}", [] { return Good() + Good(); })
          .Expect(2, {"{in}:302: the header again (files joined together?)"}),
      Case("ImuColumnIsAFieldColumn", "fit --imu_column=x {in}", [] { return Good(); })
          .Expect(2, {"{in}:1: column 'x' cannot be both a field and the IMU id"}),
      Case("ColumnsFlagNamesAColumnTwice", "fit --columns=x,y,x {in}", [] { return Good(); })
          .Expect(2, {"--columns names a column twice"}),
      Case("InputMissing", "fit {dir}/none.csv")
          .Expect(2, {"{dir}/none.csv: cannot open: No such file or directory"}),
      Case("DirectoryWithoutCsvFiles", "fit {dir}")
          .Expect(2, {"{dir}: no .csv files in this directory"}),
      // A file name that is not UTF-8 (Latin-1 from an old logger): read, and shown (and
      // written into the JSON) with the byte that is no text escaped, as \xe9.
      Case("FileNameNotUtf8", "fit --json={out} {in}", [] { return Good(); })
          .InputName("r\xe9sultat.csv")
          .Expect(0, {"r\\xe9sultat.csv"})
          .Check([](const CaseRun& run) {
            const Json json = Json::parse(Slurp(run.dir + "/out"));
            EXPECT_EQ(json["input"]["source"].get<std::string>(), run.dir + "/r\\xe9sultat.csv");
            SameNumbersAsGood(run);
          }),

      // --- Valid but awkward: read, with the same numbers --------------------------------
      Case("Utf8ByteOrderMark", "fit --json={out} {in}", [] { return "\xEF\xBB\xBF" + Good(); })
          .Expect(0, {"IMU 0: 300 samples read, 300 used"})
          .Check(SameNumbersAsGood),
      Case("CrlfLineEndings", "fit --json={out} {in}", [] { return Crlf(Good()); })
          .Expect(0, {"IMU 0: 300 samples read, 300 used"})
          .Check(SameNumbersAsGood),
      Case("MixedLineEndings", "fit --json={out} {in}", [] { return MixedLineEndings(Good()); })
          .Expect(0, {"IMU 0: 300 samples read, 300 used"})
          .Check(SameNumbersAsGood),
      Case("DecimalCommaWithSemicolons", "fit --json={out} {in}",
           [] { return DecimalComma(Good()); })
          .Expect(0, {"IMU 0: 300 samples read, 300 used"})
          .Check(SameNumbersAsGood),
      Case("QuotedFields", "fit --json={out} {in}", [] { return Quoted(Good()); })
          .Expect(0, {"IMU 0: 300 samples read, 300 used"})
          .Check(SameNumbersAsGood),
      Case("FinalLineWithoutNewline", "fit --json={out} {in}",
           [] {
             std::string text = Good();
             text.pop_back();
             return text;
           })
          .Expect(0, {"IMU 0: 300 samples read, 300 used"})
          .Check(SameNumbersAsGood),
      Case("TrailingCommaOnEveryLine", "fit --json={out} {in}",
           [] { return ReplaceAll(Good(), "\n", ",\n"); })
          .Expect(0, {"IMU 0: 300 samples read, 300 used"})
          .Check(SameNumbersAsGood),
      // Another column's name in UTF-8 is read; in Latin-1 it is refused (below): apply writes
      // the header back.
      Case("Utf8InAnotherColumnsName", "fit --json={out} {in}",
           [] { return WithColumn(Good(), "temp °C", "21"); })
          .Expect(0, {"IMU 0: 300 samples read, 300 used"})
          .Check(SameNumbersAsGood),
      Case("TabSeparated", "fit --json={out} {in}", [] { return ReplaceAll(Good(), ",", "\t"); })
          .Expect(0, {"IMU 0: 300 samples read, 300 used"})
          .Check(SameNumbersAsGood),
      Case("RunsOfSpaces", "fit --json={out} {in}", [] { return ReplaceAll(Good(), ",", "   "); })
          .Expect(0, {"IMU 0: 300 samples read, 300 used"})
          .Check(SameNumbersAsGood),
      Case("CommentsAndBlankLinesBetweenRows", "fit --json={out} {in}",
           [] {
             return "# logged by the bench rig\n\n" +
                    WithLine(WithLine(Good(), 100, "# paused"), 200, "");
           })
          .Expect(0, {"IMU 0: 300 samples read, 300 used"})
          .Check(SameNumbersAsGood),
      Case("StdinRedirected", "fit --json={out} - <{in}", [] { return Good(); })
          .Expect(0, {"stdin", "IMU 0: 300 samples read, 300 used"})
          .Check(SameNumbersAsGood),

      // --- Counts sensors -----------------------------------------------------------------
      Case("CountsAboveInt16", "fit --sensor=ak8963 {in}",
           [] { return WithLine(GoodCounts(), 7, "40000,1,2"); })
          .Expect(2, {"{in}:7: column 'x' (field 1): '40000' is outside -32768..32767, the "
                      "AK8963's 16-bit output counts"}),
      Case("CountsBelowInt16", "fit --sensor=lis2mdl {in}",
           [] { return WithLine(GoodCounts(), 7, "1,-40000,2"); })
          .Expect(2, {"{in}:7: column 'y' (field 2): '-40000' is outside -32768..32767, the "
                      "LIS2MDL's int16 output counts"}),
      Case("CountsBeyond14Bit", "fit --sensor=ak8963 --ak8963_bits=14 {in}",
           [] { return WithLine(GoodCounts(), 7, "1,2,9000"); })
          .Expect(2, {"{in}:7: column 'z' (field 3): '9000' is outside -8192..8191"}),
      Case("FractionalCount", "fit --sensor=ak8963 {in}",
           [] { return WithLine(GoodCounts(), 7, "1.5,2,3"); })
          .Expect(2, {"{in}:7: column 'x' (field 1): '1.5' is not a whole count"}),
      Case("EverySampleSaturated", "fit --sensor=ak8963 {in}",
           [] {
             std::string text = "x,y,z\n";
             for (int k = 0; k < 300; ++k) text += "32760," + std::to_string(k) + ",-32760\n";
             return text;
           })
          .Expect(3, {"IMU 0: only 0 usable samples (300 saturated)"}),
      Case("OverflowFlagNotANumber", "fit --sensor=ak8963 {in}",
           [] { return WithLine(WithColumn(GoodCounts(), "hofl", "0"), 7, "1,2,3,yes"); })
          .Expect(2, {"{in}:7: overflow column 'hofl': 'yes' is not a flag or status byte"}),
      Case("StatusByteOutOfRange", "fit --sensor=ak8963 {in}",
           [] { return WithLine(WithColumn(GoodCounts(), "st2", "16"), 7, "1,2,3,300"); })
          .Expect(2, {"{in}:7: overflow column 'st2': '300' is not a flag or status byte"}),
      Case("OverflowColumnFlagNamesAMissingColumn", "fit --sensor=ak8963 --hofl_column=ovf {in}",
           [] { return GoodCounts(); })
          .Expect(2, {"{in}:1: no overflow column 'ovf' in the header"}),

      // --- Data that cannot determine the calibration (exit 3) ---------------------------
      Case("FiveSamples", "fit {in}", [] { return "x,y,z\n" + Rows(Sphere(5)); })
          .Expect(3, {"IMU 0: only 5 usable samples; at least 6 are needed"}),
      Case("FewerSamplesThanTheModelNeeds", "fit {in}", [] { return "x,y,z\n" + Rows(Sphere(8)); })
          .Expect(3, {"the full model has 9 parameters and needs at least 18 samples, not 8"}),
      Case("AllSamplesIdentical", "fit {in}",
           [] {
             return "x,y,z\n" + Rows(std::vector<Eigen::Vector3d>(300, {10.0, -20.0, 30.0}));
           })
          .Expect(3, {"axis x has no spread (every sample reads the same x)"}),
      Case("SamplesOnOneLine", "fit {in}",
           [] {
             std::vector<Eigen::Vector3d> line;
             for (int k = 0; k < 300; ++k) line.push_back(Eigen::Vector3d(1, 2, 3) * (k - 150));
             return "x,y,z\n" + Rows(line);
           })
          .Expect(3, {"the samples lie near one line, along ("}),
      Case("SamplesOnOnePlane", "fit {in}",
           [] { return "x,y,z\n" + Rows(Sphere(300, Coverage::kPlane)); })
          .Expect(3, {"the samples lie near one plane, normal ("}),
      Case("SamplesOnASmallCap", "fit {in}",
           [] { return "x,y,z\n" + Rows(Sphere(300, Coverage::kCap)); })
          .Expect(3, {"IMU 0: the samples do not determine the full model (conditioning",
                      "a small cap"}),
      // Found by fit_pipeline_fuzzer (fuzz/regressions/): the robust stage ended with an
      // indefinite soft iron, `fit --json` wrote it as the outlier rule and `apply` refused the
      // file. The input without the fuzzer's option byte (3: lis2mdl); the gates are off, the
      // case is about the file that apply must accept.
      Case("FuzzIndefiniteRobustSoftIron",
           "fit --sensor=lis2mdl --max_rms_percent=0 --min_coverage=0 --max_direction_error_deg=0 "
           "--field_range_ut=0,0 --max_offset_ut=0 --json={out} {in}",
           [] {
             return Slurp(std::string(IRONFIT_SOURCE_DIR) +
                          "/fuzz/regressions/fit_pipeline_fuzzer/"
                          "robust_soft_iron_not_positive_definite.csv")
                 .substr(1);
           })
          .Expect(0, {"IMU 0: 120 samples read, 118 used, 0 saturated, 2 outliers"})
          .Check([](const CaseRun& run) {
            const std::string command = std::string(IRONFIT_BINARY) + " apply --calibration='" +
                                        run.dir + "/out' --output=/dev/null '" + run.dir +
                                        "/samples.csv' 2>/dev/null";
            EXPECT_EQ(std::system(command.c_str()), 0) << "apply refused the fit's own file";
          }),
      // The header lookup ignores case, so --columns must too (found reviewing the fuzzer).
      Case("ColumnsFlagNamesAColumnTwiceInAnotherCase", "fit --columns=x,X,y {in}",
           [] { return std::string("x,y,z\n1,2,3\n"); })
          .Expect(2, {"--columns names a column twice"}),
      // Found while writing the CSV fuzzer's invariants (fuzz/regressions/samples_csv_fuzzer/).
      Case("OverflowFlagIsAFieldColumn", "fit --sensor=ak8963 --hofl_column=z {in}",
           [] { return std::string("x,y,z\n1,2,3\n"); })
          .Expect(2, {"{in}:1: column 'z' cannot be the overflow flag: it is a field column"}),
      Case("OverflowFlagIsTheImuColumn", "fit --imu_column=imu --hofl_column=imu {in}",
           [] { return std::string("x,y,z,imu\n1,2,3,0\n"); })
          .Expect(2, {"{in}:1: column 'imu' cannot be the overflow flag: it is the IMU column"}),
      // One IMU's failure does not cost the others their calibration: IMU a is fitted and in
      // the JSON, IMU b has its error there, and the status is b's.
      Case("OneImuWithTooFewSamples", "fit --imu_column=sensor --json={out} {in}",
           [] { return TwoImus(4); })
          .Expect(3, {"IMU b: only 4 usable samples"})
          .Check([](const CaseRun& run) {
            const Json json = Json::parse(Slurp(run.dir + "/out"));
            ASSERT_EQ(json["imus"].size(), 2u);
            const Json& a = json["imus"][0];
            EXPECT_EQ(a["imu"], "a");
            EXPECT_FALSE(a.contains("error"));
            ASSERT_TRUE(a.contains("fit"));
            EXPECT_NEAR(a["fit"]["offset_ut"][0].get<double>(), 25.0, 0.5);
            EXPECT_NEAR(a["fit"]["offset_ut"][1].get<double>(), -40.0, 0.5);
            EXPECT_NEAR(a["fit"]["offset_ut"][2].get<double>(), 12.0, 0.5);
            EXPECT_EQ(json["imus"][1]["imu"], "b");
            EXPECT_TRUE(json["imus"][1].contains("error"));
            EXPECT_NE(run.out.find("IMU a: 300 samples read, 300 used"), std::string::npos);
          }),
      Case("EmptyImuId", "fit --imu_column=sensor {in}",
           [] { return WithLine(TwoImus(20), 7, ",1,2,3"); })
          .Expect(2, {"{in}:7: empty IMU id in column 'sensor'"}),
      // IMU names go into the report, the JSON and the header: not as bytes that are no text.
      Case("ImuIdNotUtf8", "fit --imu_column=sensor --json={out} {in}",
           [] {
             return WithLine(TwoImus(20), 7,
                             "\xb5"
                             "a,1,2,3");
           })
          .Expect(2, {"{in}:7: IMU id '\\xb5a' in column 'sensor' is not UTF-8 text"}),
      // ED A0 80 is U+D800, a UTF-16 surrogate: no UTF-8 text holds it (a lenient check once
      // let it through into the report and, as U+FFFD, into the JSON).
      Case("ImuIdIsASurrogate", "fit --imu_column=sensor --json={out} {in}",
           [] { return WithLine(TwoImus(20), 7, "\xed\xa0\x80,1,2,3"); })
          .Expect(2, {"{in}:7: IMU id '\\xed\\xa0\\x80' in column 'sensor' is not UTF-8 text "
                      "(Latin-1? save the file as UTF-8)"}),
      Case("ImuIdIsOverlong", "fit --imu_column=sensor {in}",
           [] { return WithLine(TwoImus(20), 7, "\xc0\xaf,1,2,3"); })
          .Expect(2, {"{in}:7: IMU id '\\xc0\\xaf' in column 'sensor' is not UTF-8 text"}),
      Case("FieldColumnNameNotUtf8", "fit --columns=mé_x,mé_y,mé_z --json={out} {in}",
           [] { return "m\xe9_x,m\xe9_y,m\xe9_z" + Good().substr(5); })
          .Expect(2, {"{in}:1: column name 'm\\xe9_x' (column 1) is not UTF-8 text (Latin-1? "
                      "save the file as UTF-8)"}),
      Case("Latin1InAnotherColumnsName", "fit --json={out} {in}",
           [] { return WithColumn(Good(), "temp \260C", "21"); })
          .Expect(2, {"{in}:1: column name 'temp \\xb0C' (column 4) is not UTF-8 text"}),
      Case("Latin1InAnotherColumn", "fit --json={out} {in}",
           [] { return WithLine(WithColumn(Good(), "note", "ok"), 9, "1,2,3,caf\xe9"); })
          .Expect(2, {"{in}:9: column 'note' (field 4): 'caf\\xe9' is not UTF-8 text"}),
      Case("ColumnsFlagNotUtf8", "fit --columns=m\xe9_x,y,z {in}", [] { return Good(); })
          .Expect(2, {"--columns: 'm\\xe9_x' is not UTF-8 text, as a column name must be"}),
      Case("ImuIdWithAnEscapeSequence", "fit --imu_column=sensor {in}",
           [] { return WithLine(TwoImus(20), 7, "\x1b[2Ja,1,2,3"); })
          .Expect(2, {"{in}:7: IMU id '\\x1b[2Ja' in column 'sensor' holds control characters"}),
      Case("TooManyImus", "fit --imu_column=sensor {in}",
           [] {
             std::string text = "sensor,x,y,z\n";
             for (int k = 0; k < 300; ++k) text += std::to_string(k) + ",1,2,3\n";
             return text;
           })
          .Expect(2, {"{in}:258: column 'sensor' has more than 256 different values"}),

      // --- Flags ----------------------------------------------------------------------------
      Case("UnknownFlag", "fit --no_such_flag {in}", [] { return Good(); })
          .Expect(2, {"unknown flag --no_such_flag"}),
      Case("FlagWithoutValue", "fit {in} --json", [] { return Good(); })
          .Expect(2, {"--json needs a value"}),
      Case("NoInputFile", "fit").Expect(2, {"fit needs a samples file"}),
      Case("UnknownSensor", "fit --sensor=hmc5883 {in}", [] { return Good(); })
          .Expect(2, {"--sensor: 'hmc5883' is not a known sensor", "did you mean hmc5883l?"}),
      Case("UnknownModel", "fit --model=cubic {in}", [] { return Good(); })
          .Expect(2, {"--model: 'cubic' is not full, diagonal, sphere or auto"}),
      Case("UnknownLoss", "fit --loss=l1 {in}", [] { return Good(); })
          .Expect(2, {"--loss: 'l1' is not cauchy, huber or none"}),
      Case("AsaWithTwoValues", "fit --sensor=ak8963 --asa=176,178 {in}",
           [] { return GoodCounts(); })
          .Expect(2, {"--asa needs 3 comma-separated numbers, not '176,178'"}),
      Case("AsaAbove255", "fit --sensor=ak8963 --asa=176,300,165 {in}", [] { return GoodCounts(); })
          .Expect(2, {"--asa: fuse-ROM value 300 is not a whole number 0..255"}),
      Case("AsaNegative", "fit --sensor=ak8963 --asa=-1,178,165 {in}", [] { return GoodCounts(); })
          .Expect(2, {"--asa: fuse-ROM value -1 is not a whole number 0..255"}),
      Case("AsaFractional", "fit --sensor=ak8963 --asa=176.5,178,165 {in}",
           [] { return GoodCounts(); })
          .Expect(2, {"--asa: fuse-ROM value 176.5 is not a whole number 0..255"}),
      Case("AsaNotNumbers", "fit --sensor=ak8963 --asa=a,b,c {in}", [] { return GoodCounts(); })
          .Expect(2, {"--asa: 'a' is not a finite number"}),
      Case("AsaForAGenericSensor", "fit --asa=176,178,165 {in}", [] { return Good(); })
          .Expect(2, {"--asa applies only to --sensor=ak8963"}),
      Case("Ak8963BitsTwelve", "fit --sensor=ak8963 --ak8963_bits=12 {in}",
           [] { return GoodCounts(); })
          .Expect(2, {"--ak8963_bits must be 16 or 14, not 12"}),
      Case("FieldNegative", "fit --field_ut=-48 {in}", [] { return Good(); })
          .Expect(2, {"--field_ut=-48 must be a positive field in µT"}),
      Case("FieldZero", "fit --field_ut=0 {in}", [] { return Good(); })
          .Expect(2, {"--field_ut=0 must be a positive field in µT"}),
      Case("FieldNaN", "fit --field_ut=nan {in}", [] { return Good(); })
          .Expect(2, {"--field_ut=nan must be a positive field in µT"}),
      Case("FieldNotANumber", "fit --field_ut=48uT {in}", [] { return Good(); })
          .Expect(2, {"--field_ut: '48uT' is not a valid double"}),
      Case("InputScaleZero", "fit --input_scale=0 {in}", [] { return Good(); })
          .Expect(2, {"--input_scale must be a positive number of µT per input unit"}),
      Case("SensitivityNegative", "fit --sensor=ak8963 --sensitivity_ut=-0.15 {in}",
           [] { return GoodCounts(); })
          .Expect(2, {"--sensitivity_ut must be a positive number of µT per LSB"}),
      Case("SensitivityBeyondAnyMagnetometer",
           "fit --sensor=ak8963 --sensitivity_ut=1e300 --json={out} {in}",
           [] { return GoodCounts(); })
          .Expect(2, {"--sensitivity_ut=1e+300 is no magnetometer's µT per LSB"}),
      Case("InputScaleBelowAnyUnit", "fit --input_scale=1e-300 {in}", [] { return Good(); })
          .Expect(2, {"--input_scale=1e-300 µT per input unit is no unit of field"}),
      Case("FieldBeyondAnyMagnetometer", "fit --field_ut=1e300 --json={out} {in}",
           [] { return Good(); })
          .Expect(2, {"--field_ut=1e+300 µT is beyond any magnetometer"}),

      // --- Truth files (fit --truth) ------------------------------------------------------
      Case("TruthValid", "fit --truth={aux} {in}", [] { return Good(); })
          .Aux(Truth(kUnchanged))
          .Expect(0, {"IMU 0: 300 samples read, 300 used"}),
      Case("TruthNotJson", "fit --truth={aux} {in}", [] { return Good(); })
          .Aux(Text("offset 25 -40 12\n"))
          .Expect(2, {"{aux}: not JSON"}),
      Case("TruthNumberBeyondDouble", "fit --truth={aux} {in}", [] { return Good(); })
          .Aux(Text("{\"offset_ut\": [1e400, 0, 0]}"))
          .Expect(2, {"{aux}: not JSON", "number overflow parsing '1e400'"}),
      Case("TruthSingular", "fit --truth={aux} {in}", [] { return Good(); })
          .Aux(Truth([](Json* t) {
            (*t)["soft_iron"] = {{1, 0, 0}, {0, 0, 0}, {0, 0, 1}};
          }))
          .Expect(2, {"{aux}: \"soft_iron\" is singular"}),
      Case("TruthWithoutRadius", "fit --truth={aux} {in}", [] { return Good(); })
          .Aux(Truth([](Json* t) { t->erase("radius_ut"); }))
          .Expect(2, {"{aux}: \"radius_ut\" must be a positive number"}),
      Case("TruthMissing", "fit --truth={dir}/none.json {in}", [] { return Good(); })
          .Expect(2, {"{dir}/none.json: cannot open: No such file or directory"}),

      // --- Calibration files (apply --calibration) -----------------------------------------
      Case("CalibrationValid", "apply --calibration={aux} --output={out} {in}",
           [] { return Good(); })
          .Aux(Calibration(kUnchanged))
          .Expect(0, {"applied {aux} to 300 rows of {in}"}),
      // Names that are UTF-8 but not ASCII round-trip: fit --json writes them as read, and
      // apply of that file to the very samples finds the columns and the IMUs again.
      Case("NonAsciiNamesRoundTrip", "apply --calibration={aux} --output={out} {in}",
           [] { return NonAsciiNames(); })
          .Aux([] { return FitJson(NonAsciiNames(), kNonAsciiFlags); })
          .Expect(0, {"applied {aux} to 600 rows of {in}"})
          .Check([](const CaseRun& run) {
            const Json calibration = Json::parse(Slurp(run.dir + "/aux.json"));
            EXPECT_EQ(calibration["input"]["columns"], Json({"mé_x", "mé_y", "mé_z"}));
            EXPECT_EQ(calibration["input"]["imu_column"], "capteur_µ");
            EXPECT_EQ(calibration["imus"][0]["imu"], "µ-a");
            EXPECT_EQ(calibration["imus"][1]["imu"], "𝔟");
            const std::string applied = Slurp(run.dir + "/out");
            EXPECT_EQ(applied.rfind("capteur_µ,mé_x,mé_y,mé_z,cal_x_ut,", 0), 0u) << applied;
            EXPECT_EQ(std::count(applied.begin(), applied.end(), '\n'), 601);
            EXPECT_TRUE(IsUtf8(applied));
          }),
      // apply refuses what fit refuses: it would write the row back.
      Case("ApplyToImuIdThatIsASurrogate", "apply --calibration={aux} --output={out} {in}",
           [] { return WithLine(TwoImus(20), 7, "\xed\xa0\x80,1,2,3"); })
          .Aux(Calibration([](Json* c) {
            (*c)["input"]["imu_column"] = "sensor";
            (*c)["imus"][0]["imu"] = "a";
          }))
          .Expect(2, {"{in}:7: IMU id '\\xed\\xa0\\x80' in column 'sensor' is not UTF-8 text"}),
      Case("CalibrationNotUtf8", "apply --calibration={aux} --output={out} {in}",
           [] { return Good(); })
          .Aux([] {
            Json calibration = GoodCalibration();
            calibration["imus"][0]["imu"] = "caf@";
            return ReplaceAll(calibration.dump(2), "caf@", "caf\xe9");
          })
          .Expect(2, {"{aux}:", ": bytes that are not UTF-8 text (Latin-1?) in '", "caf\\xe9",
                      "': save the file as UTF-8"}),
      Case("CalibrationImuNameWithControlCharacters",
           "apply --calibration={aux} --output={out} {in}", [] { return Good(); })
          .Aux(Calibration([](Json* c) { (*c)["imus"][0]["imu"] = "\x1b[2J"; }))
          .Expect(2, {"{aux}: imus[0].imu '\\x1b[2J' holds control characters"}),
      Case("CalibrationNotJson", "apply --calibration={aux} --output={out} {in}",
           [] { return Good(); })
          .Aux(Text("offset_ut = 25, -40, 12\n"))
          .Expect(2, {"{aux}: not a calibration file: not JSON", "line 1, column 1"}),
      Case("CalibrationEmpty", "apply --calibration={aux} --output={out} {in}",
           [] { return Good(); })
          .Aux(Text(""))
          .Expect(2, {"{aux}: not a calibration file: not JSON"}),
      Case("CalibrationOtherVersion", "apply --calibration={aux} --output={out} {in}",
           [] { return Good(); })
          .Aux(Calibration([](Json* c) { (*c)["format"] = "ironfit.calibration/2"; }))
          .Expect(2, {"{aux}: format 'ironfit.calibration/2'; this ironfit reads "
                      "ironfit.calibration/1"}),
      Case("CalibrationOfAnotherProgram", "apply --calibration={aux} --output={out} {in}",
           [] { return Good(); })
          .Aux(Text("{\"offset\": [1, 2, 3]}"))
          .Expect(2, {"{aux}: not a calibration file: no \"format\" member"}),
      Case("CalibrationSingular", "apply --calibration={aux} --output={out} {in}",
           [] { return Good(); })
          .Aux(Calibration([](Json* c) {
            (*c)["imus"][0]["fit"]["soft_iron"] = {{1, 0, 0}, {0, 0, 0}, {0, 0, 1}};
          }))
          .Expect(2, {"{aux}: imus[0].fit.soft_iron is singular or not positive definite"}),
      Case("CalibrationNotSymmetric", "apply --calibration={aux} --output={out} {in}",
           [] { return Good(); })
          .Aux(Calibration([](Json* c) { (*c)["imus"][0]["fit"]["soft_iron"][0][1] = 0.5; }))
          .Expect(2, {"{aux}: imus[0].fit.soft_iron is not symmetric"}),
      Case("CalibrationNotPositiveDefinite", "apply --calibration={aux} --output={out} {in}",
           [] { return Good(); })
          .Aux(Calibration([](Json* c) {
            (*c)["imus"][0]["fit"]["soft_iron"] = {{-1, 0, 0}, {0, -1, 0}, {0, 0, -1}};
          }))
          .Expect(2, {"{aux}: imus[0].fit.soft_iron is singular or not positive definite"}),
      // JSON has no NaN: a writer that prints one makes a file that is not JSON, and
      // nlohmann::json writes null for it.
      Case("CalibrationNaNLiteral", "apply --calibration={aux} --output={out} {in}",
           [] { return Good(); })
          .Aux(CalibrationWithRadius("NaN"))
          .Expect(2, {"{aux}: not a calibration file: not JSON"}),
      Case("CalibrationNaNAsNull", "apply --calibration={aux} --output={out} {in}",
           [] { return Good(); })
          .Aux(Calibration([](Json* c) { (*c)["imus"][0]["fit"]["offset_ut"][1] = NAN; }))
          .Expect(2, {"{aux}: imus[0].fit.offset_ut must be 3 finite numbers"}),
      Case("CalibrationNumberBeyondDouble", "apply --calibration={aux} --output={out} {in}",
           [] { return Good(); })
          .Aux(CalibrationWithRadius("1e400"))
          .Expect(2,
                  {"{aux}: not a calibration file: not JSON", "number overflow parsing '1e400'"}),
      Case("CalibrationWithoutRadius", "apply --calibration={aux} --output={out} {in}",
           [] { return Good(); })
          .Aux(Calibration([](Json* c) { (*c)["imus"][0]["fit"].erase("radius_ut"); }))
          .Expect(2, {"{aux}: imus[0].fit.radius_ut is missing"}),
      Case("CalibrationNegativeRadius", "apply --calibration={aux} --output={out} {in}",
           [] { return Good(); })
          .Aux(CalibrationWithRadius("-48"))
          .Expect(2, {"{aux}: imus[0].fit.radius_ut must be positive"}),
      Case("CalibrationSoftIronOfNoMagnetometer", "apply --calibration={aux} --output={out} {in}",
           [] { return Good(); })
          .Aux(Calibration([](Json* c) {
            (*c)["imus"][0]["fit"]["soft_iron"] = {{1e200, 0, 0}, {0, 1e200, 0}, {0, 0, 1e200}};
          }))
          .Expect(2, {"{aux}: imus[0].fit.soft_iron scales by less than 1e-6 or more than 1e6"}),
      Case("CalibrationOffsetOfNoMagnetometer", "apply --calibration={aux} --output={out} {in}",
           [] { return Good(); })
          .Aux(Calibration([](Json* c) {
            (*c)["imus"][0]["fit"]["offset_ut"] = {1e308, 0, 0};
          }))
          .Expect(2, {"{aux}: imus[0].fit.offset_ut is beyond any magnetometer"}),
      Case("CalibrationRadiusOfNoMagnetometer", "apply --calibration={aux} --output={out} {in}",
           [] { return Good(); })
          .Aux(CalibrationWithRadius("1e308"))
          .Expect(2, {"{aux}: imus[0].fit.radius_ut is beyond any magnetometer"}),
      Case("CalibrationWithoutImus", "apply --calibration={aux} --output={out} {in}",
           [] { return Good(); })
          .Aux(Calibration([](Json* c) { (*c)["imus"] = Json::array(); }))
          .Expect(2, {"{aux}: \"imus\" must be a non-empty array"}),
      // 1e300 is beyond int too: the range check must come before the conversion.
      Case("CalibrationAsaOutOfRange", "apply --calibration={aux} --output={out} {in}",
           [] { return GoodCounts(); })
          .Aux(Calibration([](Json* c) {
            (*c)["sensor"] = Ak8963Sensor({176, 1e300, 165}, 16);
          }))
          .Expect(2, {"{aux}: sensor.asa must be whole numbers 0..255"}),
      Case("CalibrationBitsTwelve", "apply --calibration={aux} --output={out} {in}",
           [] { return GoodCounts(); })
          .Aux(Calibration([](Json* c) {
            (*c)["sensor"] = Ak8963Sensor({176, 178, 165}, 12);
          }))
          .Expect(2, {"{aux}: sensor.bits must be 16 or 14"}),
      Case("CalibrationDeeplyNested", "apply --calibration={aux} --output={out} {in}",
           [] { return Good(); })
          .Aux([] { return std::string(100000, '[') + std::string(100000, ']'); })
          .Expect(2, {"{aux}: not a calibration file: no \"format\" member"}),
      Case("CalibrationForAnotherSensor", "apply --sensor=lis2mdl --calibration={aux} {in}",
           [] { return GoodCounts(); })
          .Aux(Calibration(kUnchanged))
          .Expect(2, {"{aux} is a calibration for generic", "not for the sensor the flags give"}),
      Case("CalibrationWithoutTheImu",
           "apply --imu_column=sensor --calibration={aux} --output={out} {in}",
           [] { return TwoImus(20); })
          .Aux(Calibration(kUnchanged))
          .Expect(2, {"IMU 'a' of the samples has no calibration in {aux} (it has IMU 0)"}),
      // The rule as it stands: an IMU that the fit could not calibrate stops the whole apply,
      // with the fit's reason.
      Case("CalibrationWithAFailedImu",
           "apply --imu_column=sensor --calibration={aux} --output={out} {in}",
           [] { return TwoImus(20); })
          .Aux(Calibration([](Json* c) {
            (*c)["imus"][0]["imu"] = "a";
            (*c)["imus"].push_back({{"imu", "b"}, {"error", "only 4 usable samples"}});
          }))
          .Expect(2, {"IMU 'b' was not calibrated in {aux}: only 4 usable samples"}),
      Case("CalibrationMissing", "apply --calibration={dir}/none.json {in}", [] { return Good(); })
          .Expect(2, {"{dir}/none.json: cannot open: No such file or directory"}),
      Case("ApplyToABadSamplesFile", "apply --calibration={aux} --output={out} {in}",
           [] { return WithLine(Good(), 7, "1,two,3"); })
          .Aux(Calibration(kUnchanged))
          .Expect(2, {"{in}:7: column 'y' (field 2): 'two' is not a number"}),

      // --- Output paths ---------------------------------------------------------------------
      Case("JsonIntoAMissingDirectory", "fit --json={dir}/no_such_dir/cal.json {in}",
           [] { return Good(); })
          .Expect(2, {"{dir}/no_such_dir/cal.json", "No such file or directory"}),
      // Root ignores permission bits, so a read-only directory would not stop this run; no one,
      // root included, can make a file under a regular file (ENOTDIR).
      Case("JsonUnderARegularFile", "fit --json={in}/cal.json {in}", [] { return Good(); })
          .Expect(2, {"{in}/cal.json", "Not a directory"}),
      Case("ReportUnderARegularFile", "fit --report={in}/report.html {in}", [] { return Good(); })
          .Expect(2, {"{in}/report.html", "Not a directory"}),
      Case("PlotsUnderARegularFile", "fit --plots={in}/plots {in}", [] { return Good(); })
          .Expect(2, {"--plots={in}/plots: cannot make the directory: Not a directory"}),
      Case("JsonOverTheInput", "fit --json={in} {in}", [] { return Good(); })
          .Expect(2, {"{in}", "inputs are never written"}),
      Case("JsonOverTheTruthFile", "fit --truth={aux} --json={aux} {in}", [] { return Good(); })
          .Aux(Truth(kUnchanged))
          .Expect(2, {"{aux}", "inputs are never written"}),
      // Never run as it stands: as root, the temporary file goes into /dev and is renamed over
      // /dev/null, which becomes a regular file for every process on the machine.
      Case("JsonToDevNull", "fit --json=/dev/null {in}", [] { return Good(); })
          .Expect(0, {"IMU 0: 300 samples read"})
          .Check([](const CaseRun&) {
            struct stat info = {};
            ASSERT_EQ(stat("/dev/null", &info), 0);
            EXPECT_TRUE(S_ISCHR(info.st_mode)) << "/dev/null was replaced";
          }),
      Case("ApplyOutputIntoAMissingDirectory",
           "apply --calibration={aux} --output={dir}/no_such_dir/out.csv {in}",
           [] { return Good(); })
          .Aux(Calibration(kUnchanged))
          .Expect(2, {"{dir}/no_such_dir/out.csv", "No such file or directory"}),
      Case("ApplyOutputOverTheInput", "apply --calibration={aux} --output={in} {in}",
           [] { return Good(); })
          .Aux(Calibration(kUnchanged))
          .Expect(2, {"--output={in} names an input file; inputs are never written"}),
      Case("ApplyOutputOverTheCalibration", "apply --calibration={aux} --output={aux} {in}",
           [] { return Good(); })
          .Aux(Calibration(kUnchanged))
          .Expect(2, {"--output={aux} names an input file; inputs are never written"}),
  };
}

}  // namespace

std::vector<BadInputCase> BadInputCases() { return Cases(); }

}  // namespace ironfit
