// End-to-end: `ironfit apply` round-trips `ironfit fit --json` to the fit's own residuals, keeps
// every row as written, refuses files it cannot apply, and gives the verdict of its gates (exit
// 4 on another board's recording, 0 on a held-out half); `ironfit fit` on several files.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cfloat>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "common/utf8.h"
#include "tests/check_recordings.h"
#include "tests/cli_run.h"

namespace ironfit {
namespace {

CliRun Ironfit(const std::string& arguments) { return RunIronfit(arguments, "apply"); }

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::vector<std::string> Fields(const std::string& line) {
  std::vector<std::string> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t end = line.find(',', start);
    fields.push_back(line.substr(start, end - start));
    if (end == std::string::npos) return fields;
    start = end + 1;
  }
}

// AK8963 counts with realistic ASA values, 3 % spikes and 2 % saturated samples.
const char kSensor[] = "--sensor=ak8963 --asa=176,178,165";
std::string MakeSamples(const std::string& name, int seed) {
  const std::string path = TempPath(name);
  const CliRun run = Ironfit(std::string("synth ") + kSensor +
                             " --samples=6000 --axis_scales=1.1,1,0.92 --rotation_deg=20,-30,45 "
                             "--outlier_fraction=0.03 --saturated_fraction=0.02 --seed=" +
                             std::to_string(seed) + " --output=" + path);
  EXPECT_EQ(run.exit_status, 0) << run.err;
  return path;
}

TEST(ApplyCliTest, RoundTripsToTheFitsOwnResiduals) {
  const std::string samples = MakeSamples("samples.csv", 5);
  const std::string json_path = TempPath("cal.json");
  const std::string applied_path = TempPath("applied.csv");
  ASSERT_EQ(
      Ironfit(std::string("fit ") + kSensor + " --json=" + json_path + " " + samples).exit_status,
      0);
  const CliRun run =
      Ironfit("apply --calibration=" + json_path + " --output=" + applied_path + " " + samples);
  ASSERT_EQ(run.exit_status, 0) << run.err;
  const nlohmann::json cal = nlohmann::json::parse(Slurp(json_path));
  const nlohmann::json& imu = cal["imus"][0];
  const double radius = imu["fit"]["radius_ut"].get<double>();

  const std::vector<std::string> in = Lines(Slurp(samples));
  const std::vector<std::string> out = Lines(Slurp(applied_path));
  ASSERT_EQ(out.size(), in.size());
  EXPECT_EQ(out[0], in[0] + ",cal_x_ut,cal_y_ut,cal_z_ut,cal_norm_ut,cal_flag");
  std::size_t saturated = 0, outliers = 0, used = 0;
  double sum_squares = 0.0, max_abs = 0.0;
  for (std::size_t i = 1; i < out.size(); ++i) {
    ASSERT_EQ(out[i].substr(0, in[i].size() + 1), in[i] + ",") << "row " << i << " as written";
    const std::vector<std::string> f = Fields(out[i]);
    ASSERT_EQ(f.size(), 8u) << out[i];
    const double x = std::stod(f[3]), y = std::stod(f[4]), z = std::stod(f[5]);
    EXPECT_NEAR(std::stod(f[6]), std::sqrt(x * x + y * y + z * z), 2e-6) << out[i];
    if (f[7] == "saturated") {
      ++saturated;
    } else if (f[7] == "outlier") {
      ++outliers;
    } else {
      ASSERT_EQ(f[7], "");
      const double r = std::stod(f[6]) - radius;
      sum_squares += r * r;
      max_abs = std::max(max_abs, std::abs(r));
      ++used;
    }
  }
  EXPECT_EQ(saturated, imu["samples"]["saturated"].get<std::size_t>());
  EXPECT_EQ(outliers, imu["samples"]["outliers"].get<std::size_t>());
  EXPECT_EQ(used, imu["samples"]["used"].get<std::size_t>());
  EXPECT_GT(saturated, 0u);
  EXPECT_GT(outliers, 0u);
  // The CSV holds |B| to 1e-6 µT: the statistics agree to that.
  EXPECT_NEAR(std::sqrt(sum_squares / used), imu["fit"]["residuals"]["rms_ut"].get<double>(), 1e-5);
  EXPECT_NEAR(max_abs, imu["fit"]["residuals"]["max_abs_ut"].get<double>(), 1e-5);
}

// Two IMUs in one file: each row gets its own IMU's calibration.
TEST(ApplyCliTest, EachImuGetsItsOwnCalibration) {
  const std::vector<std::string> a = Lines(Slurp(MakeSamples("imu_a.csv", 6)));
  const std::vector<std::string> b = Lines(Slurp(MakeSamples("imu_b.csv", 7)));
  const std::string both = TempPath("two_imus.csv");
  {
    std::ofstream file(both);
    file << "imu," << a[0] << "\n";
    for (std::size_t i = 1; i < a.size(); ++i)
      file << "left," << a[i] << "\nright," << b[i] << "\n";
  }
  const std::string json_path = TempPath("two.json");
  const std::string applied_path = TempPath("two_applied.csv");
  ASSERT_EQ(
      Ironfit(std::string("fit ") + kSensor + " --imu_column=imu --json=" + json_path + " " + both)
          .exit_status,
      0);
  ASSERT_EQ(Ironfit("apply --calibration=" + json_path + " --output=" + applied_path + " " + both)
                .exit_status,
            0);
  const nlohmann::json cal = nlohmann::json::parse(Slurp(json_path));
  std::map<std::string, double> radius;
  for (const nlohmann::json& imu : cal["imus"]) radius[imu["imu"]] = imu["fit"]["radius_ut"];
  std::map<std::string, double> sum_squares;
  std::map<std::string, int> count;
  for (const std::string& line : Lines(Slurp(applied_path))) {
    const std::vector<std::string> f = Fields(line);
    if (f[0] == "imu" || f[8] != "") continue;
    const double r = std::stod(f[7]) - radius[f[0]];
    sum_squares[f[0]] += r * r;
    ++count[f[0]];
  }
  for (const nlohmann::json& imu : cal["imus"]) {
    const std::string name = imu["imu"];
    EXPECT_NEAR(std::sqrt(sum_squares[name] / count[name]),
                imu["fit"]["residuals"]["rms_ut"].get<double>(), 1e-5)
        << name;
  }
}

// Every reason not to apply a file is an exit 2 with the reason, and no output file.
TEST(ApplyCliTest, RefusesWhatItCannotApply) {
  const std::string samples = MakeSamples("refuse.csv", 8);
  const std::string good = TempPath("good.json");
  ASSERT_EQ(Ironfit(std::string("fit ") + kSensor + " --json=" + good + " " + samples).exit_status,
            0);
  const nlohmann::json cal = nlohmann::json::parse(Slurp(good));
  struct Case {
    std::string name;
    std::string file_text;  // Empty: the good file.
    std::string flags;
    std::string message;
  };
  nlohmann::json other_version = cal;
  other_version["format"] = "ironfit.calibration/2";
  nlohmann::json asymmetric = cal;
  asymmetric["imus"][0]["fit"]["soft_iron"][0][1] = 0.5;
  nlohmann::json singular = cal;
  singular["imus"][0]["fit"]["soft_iron"] = {{1, 0, 0}, {0, 0, 0}, {0, 0, 1}};
  nlohmann::json no_number = cal;
  no_number["imus"][0]["fit"]["offset_ut"][1] = nullptr;
  const std::vector<Case> cases = {
      {"not json", "{\"format\": ", "", "not JSON"},
      {"other version", other_version.dump(), "", "format 'ironfit.calibration/2'"},
      {"asymmetric", asymmetric.dump(), "", "soft_iron is not symmetric"},
      {"singular", singular.dump(), "", "singular or not positive definite"},
      {"null", no_number.dump(), "", "offset_ut must be 3 finite numbers"},
      {"other sensor", "", "--sensor=lis2mdl", "not for the sensor the flags give"},
      {"other asa", "", "--sensor=ak8963 --asa=128,128,128", "not for the sensor the flags give"},
  };
  for (const Case& c : cases) {
    const std::string path = c.file_text.empty() ? good : TempPath("bad.json");
    if (!c.file_text.empty()) std::ofstream(path) << c.file_text;
    const std::string output = TempPath("never.csv");
    std::remove(output.c_str());
    const CliRun run = Ironfit("apply --calibration=" + path + " " + c.flags +
                               " --output=" + output + " " + samples);
    EXPECT_EQ(run.exit_status, 2) << c.name;
    EXPECT_NE(run.err.find(c.message), std::string::npos) << c.name << ": " << run.err;
    EXPECT_FALSE(std::filesystem::exists(output)) << c.name;
  }
  const std::string before = Slurp(samples);
  const CliRun onto_input =
      Ironfit("apply --calibration=" + good + " --output=" + samples + " " + samples);
  EXPECT_EQ(onto_input.exit_status, 2);
  EXPECT_NE(onto_input.err.find("inputs are never written"), std::string::npos) << onto_input.err;
  EXPECT_EQ(Slurp(samples), before);
}

// A calibration file whose name is not UTF-8 (the file system's names are bytes) is read, and
// the messages show that name with \xNN, never the raw bytes.
TEST(ApplyCliTest, MessagesShowANameThatIsNotUtf8Escaped) {
  const std::string samples = MakeSamples("latin1.csv", 9);
  const std::string calibration = TempPath("cal\xe9.json");
  ASSERT_EQ(Ironfit(std::string("fit ") + kSensor + " --json='" + calibration + "' " + samples)
                .exit_status,
            0);
  const CliRun run =
      Ironfit("apply '--calibration=" + calibration +
              "' --sensor=lis2mdl --output=" + TempPath("never.csv") + " " + samples);
  EXPECT_EQ(run.exit_status, 2);
  EXPECT_NE(run.err.find("cal\\xe9.json is a calibration for"), std::string::npos) << run.err;
  EXPECT_TRUE(IsUtf8(run.err)) << run.err;
}

// The firmware header's ironfit_calibrate, compiled as C99, gives the numbers `ironfit apply`
// writes, to float precision: on the bundled recording and on AK8963 counts with realistic
// ASA values (the chain's factors matter there).
TEST(ApplyCliTest, TheFirmwareHeaderGivesWhatApplyWrites) {
  if (std::system("cc --version >/dev/null 2>&1") != 0) GTEST_SKIP() << "no C compiler (cc)";
  const std::string recording =
      std::string(IRONFIT_SOURCE_DIR) + "/datasets/wwr-magcal/samples.csv";
  struct Case {
    std::string samples;
    std::string sensor;
  };
  const std::vector<Case> cases = {{recording, "--sensor=ak8963"},
                                   {MakeSamples("header.csv", 12), kSensor}};
  const std::string driver = TempPath("driver.c");
  std::ofstream(driver) << R"(#include <stdio.h>
/* cal.h comes in by -include. Rows "x,y,z" of counts after a header line; prints ironfit_calibrate's µT per row. */
int main(void) {
  char line[256];
  if (!fgets(line, sizeof line, stdin)) return 1;
  int x, y, z;
  while (fgets(line, sizeof line, stdin) && sscanf(line, "%d,%d,%d", &x, &y, &z) == 3) {
    const int16_t raw[3] = {(int16_t)x, (int16_t)y, (int16_t)z};
    float out[3];
    ironfit_calibrate(0, raw, out);
    printf("%.9g %.9g %.9g\n", (double)out[0], (double)out[1], (double)out[2]);
  }
  return 0;
}
)";
  for (const Case& c : cases) {
    const std::string json = TempPath("header_cal.json");
    const std::string header = TempPath("cal.h");
    const std::string applied = TempPath("header_applied.csv");
    ASSERT_EQ(
        Ironfit("fit " + c.sensor + " --json=" + json + " --header=" + header + " " + c.samples)
            .exit_status,
        0)
        << c.samples;
    ASSERT_EQ(Ironfit("apply --calibration=" + json + " --output=" + applied + " " + c.samples)
                  .exit_status,
              0);
    const std::string binary = TempPath("driver");
    const std::string printed = TempPath("driver_out.txt");
    ASSERT_EQ(std::system(("cc -std=c99 -Wall -Wextra -Werror -I" + testing::TempDir() +
                           " -include " + header + " -o " + binary + " " + driver)
                              .c_str()),
              0);
    ASSERT_EQ(std::system((binary + " <" + c.samples + " >" + printed).c_str()), 0);
    const nlohmann::json cal = nlohmann::json::parse(Slurp(json));
    const nlohmann::json& fit = cal["imus"][0]["fit"];
    const std::vector<std::string> from_apply = Lines(Slurp(applied));
    std::ifstream from_c(printed);
    double worst = 0.0;
    for (std::size_t i = 1; i < from_apply.size(); ++i) {
      const std::vector<std::string> f = Fields(from_apply[i]);
      double c_value[3];
      ASSERT_TRUE(from_c >> c_value[0] >> c_value[1] >> c_value[2]) << "row " << i;
      for (int axis = 0; axis < 3; ++axis) {
        // Float arithmetic: about 7 roundings of 2^-24 of the terms' size; apply prints 1e-6.
        double size = 0.0;
        for (int j = 0; j < 3; ++j) {
          const double ut_per_count = cal["sensor"]["sensitivity_ut_per_lsb"].get<double>() *
                                      cal["sensor"]["adjustment"][j].get<double>();
          const double m = std::abs(std::stod(f[j])) * ut_per_count +
                           std::abs(fit["offset_ut"][j].get<double>());
          size += std::abs(fit["soft_iron"][axis][j].get<double>()) * m;
        }
        const double bound = 8 * FLT_EPSILON * size + 1e-6;
        const double difference = std::abs(c_value[axis] - std::stod(f[3 + axis]));
        EXPECT_LE(difference, bound) << c.samples << " row " << i << " axis " << axis;
        worst = std::max(worst, difference / bound);
      }
    }
    RecordProperty("header_vs_apply_" + std::to_string(&c - cases.data()), std::to_string(worst));
  }
}

// The issue's case: one board's calibration applied to another board's recording. Every row
// is still written, flagged; the verdict line, before the summary, says why; the exit status
// is 4. Only apply's two gates are judged: a recording in use need not cover the sphere.
TEST(ApplyCliTest, ExitsFourOnARecordingOfAnotherBoard) {
  const CheckCase other = AnotherBoard("apply_board");
  const std::string applied = TempPath("board_applied.csv");
  const CliRun run = Ironfit("apply --calibration=" + other.calibration + " --output=" + applied +
                             " " + other.samples);
  EXPECT_EQ(run.exit_status, 4) << run.out << run.err;
  const std::vector<std::string> summary = Lines(run.out);
  ASSERT_EQ(summary.size(), 2u) << run.out;
  EXPECT_EQ(
      summary[0].rfind("verdict: fails: max_flagged_percent 100 % > 5 %, max_rms_percent ", 0), 0u)
      << summary[0];
  EXPECT_EQ(summary[0].find("coverage"), std::string::npos) << summary[0];
  EXPECT_EQ(summary[1].rfind("applied " + other.calibration + " to 22745 rows", 0), 0u)
      << summary[1];
  const std::vector<std::string> in = Lines(Slurp(other.samples));
  const std::vector<std::string> out = Lines(Slurp(applied));
  ASSERT_EQ(out.size(), in.size());
  for (std::size_t i = 1; i < out.size(); ++i) {
    ASSERT_EQ(Fields(out[i]).back(), "outlier") << "row " << i << ": " << out[i];
  }
}

// The calibration of the first half of a recording applied to the second half: the verdict
// holds, on stderr before the summary when the CSV goes to stdout, and the exit status is 0;
// the rms gate made to fail alone (a limit below the half's 1.3 %) makes it 4.
TEST(ApplyCliTest, HoldsOnTheHeldOutHalfAndFailsTheRmsGateAlone) {
  const CheckCase held_out = HeldOutHalf("apply_holds");
  const CliRun run =
      Ironfit("apply --calibration=" + held_out.calibration + " " + held_out.samples);
  EXPECT_EQ(run.exit_status, 0) << run.err;
  const std::vector<std::string> summary = Lines(run.err);
  ASSERT_EQ(summary.size(), 2u) << run.err;
  EXPECT_EQ(summary[0], "verdict: holds");
  EXPECT_EQ(summary[1].rfind("applied ", 0), 0u) << summary[1];
  EXPECT_EQ(FirstLine(run.out), "x,y,z,cal_x_ut,cal_y_ut,cal_z_ut,cal_norm_ut,cal_flag");
  EXPECT_EQ(Lines(run.out).size(), 6001u);

  const CliRun strict = Ironfit(
      "apply --max_rms_percent=0.5 --calibration=" + held_out.calibration + " " + held_out.samples);
  EXPECT_EQ(strict.exit_status, 4) << strict.err;
  EXPECT_EQ(FirstLine(strict.err).rfind("verdict: fails: max_rms_percent ", 0), 0u) << strict.err;
  EXPECT_EQ(FirstLine(strict.err).find(','), std::string::npos) << "one gate: " << strict.err;
  EXPECT_EQ(strict.out, run.out) << "the rows are written whatever the verdict";
}

// Several files (here a directory): one line each, every file tried, the worst exit status,
// one output set per file.
TEST(FitBatchCliTest, ADirectoryGivesOneLineAndOneOutputSetPerFile) {
  const std::string dir = TempPath("batch");
  const std::string out = TempPath("batch_out");
  std::filesystem::remove_all(dir);
  std::filesystem::remove_all(out);
  std::filesystem::create_directories(dir);
  std::filesystem::create_directories(out);
  std::filesystem::copy_file(MakeSamples("batch_a.csv", 9), dir + "/a.csv");
  std::ofstream(dir + "/b.csv") << "x,y,z\n1,2\n";  // Bad input: exit 2.
  std::filesystem::copy_file(MakeSamples("batch_c.csv", 10), dir + "/c.csv");
  const CliRun run = Ironfit(std::string("fit ") + kSensor + " --json=" + out + " --report=" + out +
                             "/{name}_report.html " + dir);
  EXPECT_EQ(run.exit_status, 2) << run.out << run.err;
  const std::vector<std::string> lines = Lines(run.out);
  ASSERT_EQ(lines.size(), 4u) << run.out;
  EXPECT_NE(lines[0].find("a.csv: ok - IMU 0: fit rms"), std::string::npos) << lines[0];
  EXPECT_NE(lines[1].find("b.csv: error (exit 2)"), std::string::npos) << lines[1];
  EXPECT_NE(lines[2].find("c.csv: ok"), std::string::npos) << lines[2];
  EXPECT_EQ(lines[3], "3 files, 1 failed");
  for (const char* name : {"a", "c"}) {
    EXPECT_TRUE(std::filesystem::exists(out + "/" + std::string(name) + ".json")) << name;
    EXPECT_TRUE(std::filesystem::exists(out + "/" + std::string(name) + "_report.html")) << name;
  }
  EXPECT_FALSE(std::filesystem::exists(out + "/b.json"));

  const CliRun ambiguous = Ironfit(std::string("fit ") + kSensor + " --json=one.json " + dir +
                                   "/a.csv " + dir + "/c.csv");
  EXPECT_EQ(ambiguous.exit_status, 2);
  EXPECT_NE(ambiguous.err.find("{name}"), std::string::npos) << ambiguous.err;
}

}  // namespace
}  // namespace ironfit
