// What a file declares of its unit, what was skipped while reading it, and the hints for what
// the user most likely meant (pipeline/declared_units.h, pipeline/input_hints.h), through
// CalibrateTable as `fit` and the service run it, and through the command line.
#include "pipeline/input_hints.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "io/calibration_json.h"
#include "pipeline/calibration_run.h"
#include "report/html_report.h"
#include "report/report_model.h"
#include "report/text_report.h"
#include "solver/synthetic.h"
#include "tests/cli_run.h"
#include "tests/test_sphere.h"

namespace ironfit {
namespace {

// A cloud of StandardSynthetic (48 µT, 0.3 µT noise) written as `ut_per_value` µT per value.
SampleTable TableOf(const std::vector<Eigen::Vector3d>& field_ut, double ut_per_value) {
  SampleTable table;
  table.source = "samples";
  table.columns = {"x", "y", "z"};
  table.first_line = 2;
  for (const Eigen::Vector3d& m : field_ut) table.values.push_back(m / ut_per_value);
  return table;
}

std::vector<Eigen::Vector3d> Cloud(uint64_t seed, const Eigen::Vector3d& offset_ut) {
  SyntheticOptions options = StandardSynthetic(1500, Eigen::Vector3d(10, 20, 30), seed);
  options.offset_ut = offset_ut;
  return MakeSyntheticSamples(options).field_ut;
}

FitSettings Settings(const FitParameters& parameters = {}) {
  FitSettings settings;
  EXPECT_TRUE(MakeFitSettings(parameters, QualityGates(), &settings).ok());
  return settings;
}

std::string AllWarnings(const CalibrationRun& run) {
  std::string text;
  for (const ImuCalibration& result : run.results) {
    for (const std::string& warning : result.warnings) text += warning + "\n";
  }
  return text;
}

bool Has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

SampleTable MotionCalTable() {
  SampleTable table = TableOf(Cloud(7, Eigen::Vector3d(25, -40, 12)), 0.1);
  table.format = "motioncal";
  table.declared_ut_per_value = 0.1;
  return table;
}

TEST(DeclaredUnitsTest, ADeclaredUnitIsReadInItWhenNoSensorFlagIsGiven) {
  CalibrationRun run;
  ASSERT_TRUE(CalibrateTable(MotionCalTable(), Settings(), &run).ok());
  EXPECT_DOUBLE_EQ(run.chain.sensitivity_ut_per_lsb(), 0.1);
  ASSERT_EQ(run.results.size(), 1u);
  const ImuCalibration& result = run.results[0];
  ASSERT_TRUE(result.fit_ok) << result.status.message();
  // The radius comes back in µT: the truth's own scale, 48 µT times the geometric mean of the
  // distortion's axes (1.1, 1.0, 0.92), within 5 of the fit's standard errors (plus the bias of
  // noise on a radius, σ²/(2R) ≈ 0.003 µT).
  EXPECT_NEAR(result.fit.calibration.radius_ut, 48.0 * std::cbrt(1.1 * 1.0 * 0.92),
              5 * result.fit.radius_stddev_ut + 0.01);
  EXPECT_FALSE(Has(AllWarnings(run), "outside Earth")) << AllWarnings(run);
  EXPECT_EQ(run.input.format, "motioncal");
  EXPECT_EQ(run.input.declared_ut_per_value, 0.1);
}

TEST(DeclaredUnitsTest, ACountsSensorOnADeclaredUnitIsRefusedByName) {
  FitParameters parameters;
  parameters.sensor = "ak8963";
  CalibrationRun run;
  const Status status = CalibrateTable(MotionCalTable(), Settings(parameters), &run);
  EXPECT_EQ(status.code(), Status::Code::kBadInput);
  EXPECT_TRUE(Has(status.message(),
                  "samples is a MotionCal stream, whose magnetometer values are in 0.1 µT: "
                  "--sensor=ak8963 does not apply"))
      << status.message();
}

TEST(DeclaredUnitsTest, AnInputScaleThatAgreesIsAcceptedAndOneThatDoesNotIsRefused) {
  FitParameters agrees;
  agrees.input_scale = 0.1;
  CalibrationRun run;
  EXPECT_TRUE(CalibrateTable(MotionCalTable(), Settings(agrees), &run).ok());
  EXPECT_DOUBLE_EQ(run.chain.sensitivity_ut_per_lsb(), 0.1);

  FitParameters contradicts;
  contradicts.input_scale = 100;
  const Status status = CalibrateTable(MotionCalTable(), Settings(contradicts), &run);
  EXPECT_EQ(status.code(), Status::Code::kBadInput);
  EXPECT_TRUE(Has(status.message(), "--input_scale=100 does not apply")) << status.message();
}

TEST(DeclaredUnitsTest, SensorFlagsRecordWhatDiffersFromTheDefaults) {
  EXPECT_TRUE(Settings().sensor_flags.empty());
  FitParameters parameters;
  parameters.sensor = "ak8963";
  parameters.ak8963_bits = 14;
  EXPECT_EQ(Settings(parameters).sensor_flags,
            (std::vector<std::string>{"--sensor=ak8963", "--ak8963_bits=14"}));
}

// Each unit's scale puts a 48 µT field written in that unit back at 48 µT, first.
TEST(InputHintsTest, TheUnitThatExplainsTheRadiusComesFirst) {
  const struct {
    double ut_per_value;
    const char* flag;
  } cases[] = {{100, "--input_scale=100"},
               {0.1, "--input_scale=0.1"},
               {0.001, "--input_scale=0.001"},
               {1e6, "--input_scale=1e6"},
               {0.15, "--sensor=ak8963"}};
  for (const auto& c : cases) {
    const std::vector<UnitCandidate> candidates = UnitCandidates(48.0 / c.ut_per_value);
    ASSERT_FALSE(candidates.empty()) << c.flag;
    EXPECT_EQ(candidates[0].flag, c.flag);
    EXPECT_NEAR(candidates[0].field_ut, 48.0, 1e-9);
    for (const UnitCandidate& candidate : candidates) {
      EXPECT_GE(candidate.field_ut, kEarthMinUt);
      EXPECT_LE(candidate.field_ut, kEarthMaxUt);
    }
  }
  // 320 counts of 0.15 µT: the AK8963 (48 µT) before 0.1 µT (32 µT), every candidate no
  // farther from 48 µT than the next.
  const std::vector<UnitCandidate> counts = UnitCandidates(320);
  const auto index_of = [&](const std::string& flag) {
    for (std::size_t i = 0; i < counts.size(); ++i) {
      if (counts[i].flag == flag) return i;
    }
    return counts.size();
  };
  EXPECT_LT(index_of("--sensor=ak8963"), index_of("--input_scale=0.1"));
  EXPECT_LT(index_of("--input_scale=0.1"), counts.size());
  for (std::size_t i = 1; i < counts.size(); ++i) {
    EXPECT_LE(std::abs(std::log(counts[i - 1].field_ut / 48)),
              std::abs(std::log(counts[i].field_ut / 48)));
  }
  EXPECT_TRUE(UnitCandidates(1.0).empty());  // 1 µT, 100 µT, 1e6 µT: no unit gives Earth's.
}

TEST(InputHintsTest, ValuesInGaussGetTheFlagWithAndWithoutFieldUt) {
  for (const bool field_given : {false, true}) {
    FitParameters parameters;
    if (field_given) {
      parameters.field_ut = 48.0;
      parameters.field_ut_given = true;
    }
    CalibrationRun run;
    ASSERT_TRUE(CalibrateTable(TableOf(Cloud(3, Eigen::Vector3d(25, -40, 12)), 100.0),
                               Settings(parameters), &run)
                    .ok());
    const std::string warnings = AllWarnings(run);
    EXPECT_TRUE(Has(warnings,
                    "outside Earth's 20–70 µT: the values are likely in gauss "
                    "(--input_scale=100: "))
        << "field_ut given: " << field_given << "\n"
        << warnings;
  }
  // The same cloud in µT: no hint.
  CalibrationRun run;
  ASSERT_TRUE(
      CalibrateTable(TableOf(Cloud(3, Eigen::Vector3d(25, -40, 12)), 1.0), Settings(), &run).ok());
  EXPECT_EQ(AllWarnings(run).find("outside Earth"), std::string::npos) << AllWarnings(run);
}

// A small cap (a device turned a little about one pose) cannot be fitted, and its half-ranges
// are a fraction of the radius: the unit is judged from |m| then, so that 48 µT read in µT gets
// no unit hint and the same cap in gauss still gets --input_scale=100.
TEST(InputHintsTest, ACapWithoutAFitIsJudgedByItsSizeNotItsHalfRanges) {
  SyntheticOptions options = StandardSynthetic(200, Eigen::Vector3d(10, 20, 30), 5);
  options.coverage = Coverage::kCap;
  options.cap_deg = 8.0;
  options.offset_ut = Eigen::Vector3d(3, -2, 1);
  const std::vector<Eigen::Vector3d> cap_ut = MakeSyntheticSamples(options).field_ut;
  CalibrationRun in_ut;
  ASSERT_TRUE(CalibrateTable(TableOf(cap_ut, 1.0), Settings(), &in_ut).ok());
  ASSERT_FALSE(in_ut.results[0].fit_ok);
  EXPECT_LT(in_ut.results[0].minmax.scale_ut.mean(), 20.0);  // What the old rule judged.
  EXPECT_FALSE(Has(AllWarnings(in_ut), "outside Earth")) << AllWarnings(in_ut);
  CalibrationRun in_gauss;
  ASSERT_TRUE(CalibrateTable(TableOf(cap_ut, 100.0), Settings(), &in_gauss).ok());
  EXPECT_TRUE(Has(AllWarnings(in_gauss), "likely in gauss (--input_scale=100"))
      << AllWarnings(in_gauss);
}

// Two compasses interleaved row by row, as an ArduPilot MAG log has them (instance column I),
// offsets 60 µT apart, in mG; `second` false: every row from the one compass.
std::string ArduPilotCsv(bool second) {
  const std::vector<Eigen::Vector3d> a = Cloud(11, Eigen::Vector3d(25, -40, 12));
  const std::vector<Eigen::Vector3d> b =
      second ? Cloud(12, Eigen::Vector3d(-20, 0, 40)) : Cloud(12, Eigen::Vector3d(25, -40, 12));
  std::string csv = "TimeUS,I,MagX,MagY,MagZ\n";
  for (std::size_t i = 0; i < a.size(); ++i) {
    for (int k = 0; k < 2; ++k) {
      const Eigen::Vector3d mg = (k == 0 ? a[i] : b[i]) * 10.0;
      csv += std::to_string(1000 * (2 * i + k)) + "," + std::to_string(k) + "," +
             std::to_string(mg.x()) + "," + std::to_string(mg.y()) + "," + std::to_string(mg.z()) +
             "\n";
    }
  }
  return csv;
}

TEST(InputHintsTest, AnInterleavedArduPilotLogNamesImuColumn) {
  const std::string path = TempPath("ardupilot_mag.csv");
  const std::string json = TempPath("ardupilot_mag.json");
  WriteFile(path, ArduPilotCsv(true));
  const CliRun run =
      RunIronfit("fit --columns=MagX,MagY,MagZ --json=" + json + " " + path, "ardupilot");
  EXPECT_TRUE(Has(run.out, "--imu_column=")) << run.out << run.err;
  EXPECT_TRUE(Has(run.out, "alternate rows sit on two spheres") ||
              Has(run.out, "column I has 2 distinct values"))
      << run.out;
  const nlohmann::json file = nlohmann::json::parse(Slurp(json));
  EXPECT_TRUE(Has(file["imus"][0]["warnings"].dump(), "--imu_column=")) << file["imus"][0].dump();
  EXPECT_TRUE(Has(file["imus"][0]["warnings"].dump(), "--input_scale=0.1"))
      << file["imus"][0]["warnings"].dump();
  // Fitted apart, each compass is its own sphere: the hint goes.
  const CliRun apart = RunIronfit(
      "fit --columns=MagX,MagY,MagZ --input_scale=0.1 --imu_column=I " + path, "ardupilot_apart");
  EXPECT_EQ(apart.exit_status, 0) << apart.out << apart.err;
  EXPECT_FALSE(Has(apart.out, "--imu_column=")) << apart.out;
}

TEST(InputHintsTest, OneCompassOnEveryRowGetsNoImuColumnHint) {
  const std::string path = TempPath("one_compass.csv");
  WriteFile(path, ArduPilotCsv(false));
  SampleTable table;
  std::istringstream in(ArduPilotCsv(false));
  FitParameters parameters;
  parameters.columns = "MagX,MagY,MagZ";
  parameters.input_scale = 0.1;
  const FitSettings settings = Settings(parameters);
  ASSERT_TRUE(ReadSamplesCsv(in, "one_compass.csv", settings.csv, &table).ok());
  table.suspected_imu_column.clear();  // The reader may suspect I: here only the spheres count.
  CalibrationRun run;
  ASSERT_TRUE(CalibrateTable(std::move(table), settings, &run).ok());
  EXPECT_FALSE(Has(AllWarnings(run), "--imu_column")) << AllWarnings(run);
  EXPECT_FALSE(InterleavedSpheres(run.imus[0]).has_value());
}

TEST(InputHintsTest, ASuspectedSensorIdColumnIsNamedUnlessImuColumnIsGiven) {
  for (const bool given : {false, true}) {
    SampleTable table = TableOf(Cloud(5, Eigen::Vector3d(25, -40, 12)), 1.0);
    table.suspected_imu_column = "I";
    table.suspected_imu_values = 2;
    FitParameters parameters;
    if (given) parameters.imu_column = "I";
    FitSettings settings = Settings(parameters);
    settings.csv.imu_column = given ? "I" : "";
    CalibrationRun run;
    ASSERT_TRUE(CalibrateTable(std::move(table), settings, &run).ok());
    EXPECT_EQ(Has(AllWarnings(run),
                  "column I has 2 distinct values: is it a sensor id? give "
                  "--imu_column=I to fit each sensor on its own"),
              !given)
        << AllWarnings(run);
  }
}

TEST(InputNotesTest, SkippedRowsAndOtherLinesReachTheReportsAndTheCalibrationFile) {
  SampleTable table = TableOf(Cloud(9, Eigen::Vector3d(25, -40, 12)), 1.0);
  table.skipped_row_count = 7;
  for (int64_t line : {3, 8, 13, 21, 34}) {
    table.skipped_rows.push_back({line, "column y: 'five' is not a number"});
  }
  table.other_lines = 4;
  CalibrationRun run;
  ASSERT_TRUE(CalibrateTable(std::move(table), Settings(), &run).ok());
  const std::string text = FormatTextReport(run.source, run.chain, run.results, run.input);
  const std::vector<std::string> notes = InputNotes(run.input);
  ASSERT_EQ(notes.size(), 2u);
  EXPECT_EQ(notes[0],
            "skipped 7 rows that could not be read (--bad_rows=skip): line 3: column y: 'five' is "
            "not a number; line 8: column y: 'five' is not a number; line 13: column y: 'five' is "
            "not a number; line 21: column y: 'five' is not a number; line 34: column y: 'five' "
            "is not a number; and 2 more");
  EXPECT_TRUE(Has(text, "input: skipped 7 rows that could not be read")) << text;
  EXPECT_TRUE(Has(text, "input: skipped 4 lines that are not samples")) << text;
  // The verdict stays on the third line.
  EXPECT_EQ(text.find("verdict:"), text.find('\n', text.find('\n') + 1) + 1) << text;
  const std::string html = FormatHtmlReport(run.source, run.chain, run.results, {}, "", run.input);
  EXPECT_TRUE(Has(html, "Skipped 7 rows that could not be read")) << html.substr(0, 2000);
  const nlohmann::ordered_json file = CalibrationToJson(run.chain, run.results, run.input);
  EXPECT_EQ(file["input"]["format"], "csv");
  EXPECT_EQ(file["input"]["skipped_rows"]["count"], 7);
  ASSERT_EQ(file["input"]["skipped_rows"]["listed"].size(), 5u);
  EXPECT_EQ(file["input"]["skipped_rows"]["listed"][4]["line"], 34);
  EXPECT_EQ(file["input"]["skipped_rows"]["listed"][4]["reason"],
            "column y: 'five' is not a number");
  EXPECT_EQ(file["input"]["other_lines"], 4);
  EXPECT_TRUE(file["input"]["declared_ut_per_value"].is_null());
  // And per IMU, under samples.skipped_rows (docs/calibration-format.md): the same listed rows.
  for (const auto& imu : file["imus"]) {
    EXPECT_EQ(imu["samples"]["skipped_rows"], file["input"]["skipped_rows"]["listed"]) << imu;
  }
  ASSERT_FALSE(file["imus"].empty());
}

TEST(InputNotesTest, ACleanCsvSaysNothingOfHowItWasRead) {
  CalibrationRun run;
  ASSERT_TRUE(
      CalibrateTable(TableOf(Cloud(9, Eigen::Vector3d(25, -40, 12)), 1.0), Settings(), &run).ok());
  EXPECT_FALSE(Has(FormatTextReport(run.source, run.chain, run.results, run.input), "input:"));
}

// A MotionCal stream of a 48 µT cloud, in its 0.1 µT units.
std::string MotionCalText() {
  std::string text = "Cal1:0,0,0,0,0,0,0,0,0,0\n";
  for (const Eigen::Vector3d& m : Cloud(13, Eigen::Vector3d(25, -40, 12))) {
    const Eigen::Vector3d v = (m / 0.1).array().round();
    text += "Raw:0,0,8192,0,0,0," + std::to_string(static_cast<int>(v.x())) + "," +
            std::to_string(static_cast<int>(v.y())) + "," +
            std::to_string(static_cast<int>(v.z())) + "\n";
  }
  return text;
}

TEST(DeclaredUnitsCliTest, AContradictingSensorOnAMotionCalStreamExits2) {
  const std::string path = TempPath("stream.txt");
  WriteFile(path, MotionCalText());
  const CliRun refused = RunIronfit("fit --sensor=ak8963 " + path, "motioncal_refused");
  EXPECT_EQ(refused.exit_status, 2) << refused.out << refused.err;
  EXPECT_TRUE(Has(refused.err,
                  "is a MotionCal stream, whose magnetometer values are in 0.1 µT: "
                  "--sensor=ak8963 does not apply"))
      << refused.err;
  const CliRun read = RunIronfit("fit " + path, "motioncal_read");
  EXPECT_EQ(read.exit_status, 0) << read.out << read.err;
  EXPECT_TRUE(Has(read.out, "input: read as a MotionCal stream, its values in 0.1 µT")) << read.out;
}

TEST(DeclaredUnitsCliTest, ApplyRefusesAMotionCalStreamByName) {
  const std::string csv = TempPath("cloud.csv");
  const std::string json = TempPath("cloud.json");
  std::string text = "x,y,z\n";
  for (const Eigen::Vector3d& m : Cloud(13, Eigen::Vector3d(25, -40, 12))) {
    text +=
        std::to_string(m.x()) + "," + std::to_string(m.y()) + "," + std::to_string(m.z()) + "\n";
  }
  WriteFile(csv, text);
  ASSERT_EQ(RunIronfit("fit --json=" + json + " " + csv, "apply_fit").exit_status, 0);
  const std::string stream = TempPath("stream.txt");
  const std::string output = TempPath("applied.csv");
  WriteFile(stream, MotionCalText());
  const CliRun run = RunIronfit(
      "apply --calibration=" + json + " --output=" + output + " " + stream, "apply_motioncal");
  EXPECT_EQ(run.exit_status, 2) << run.err;
  EXPECT_TRUE(Has(run.err,
                  "is a MotionCal stream (Raw: lines): apply writes its input's rows "
                  "back as CSV"))
      << run.err;
  EXPECT_FALSE(std::ifstream(output).good());
}

}  // namespace
}  // namespace ironfit
