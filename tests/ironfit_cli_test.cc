// End-to-end: the ironfit binary on bundled recordings and on files made here.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "io/samples_csv.h"
#include "pipeline/imu_samples.h"
#include "sensors/sensor_registry.h"
#include "solver/minmax.h"
#include "tests/cli_run.h"

namespace ironfit {
namespace {

const std::string kSource = IRONFIT_SOURCE_DIR;
const std::string kWwr = kSource + "/datasets/wwr-magcal/samples.csv";

CliRun Ironfit(const std::string& arguments) { return RunIronfit(arguments, "cli"); }

TEST(IronfitCliTest, FitsABundledRecordingAndWritesTheCalibrationFile) {
  const std::string json_path = TempPath("wwr.json");
  std::remove(json_path.c_str());
  const CliRun run = Ironfit("fit --sensor=ak8963 --json=" + json_path + " " + kWwr);
  ASSERT_EQ(run.exit_status, 0) << run.err;
  EXPECT_NE(run.out.find("IMU 0: 1139 samples read, "), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("min/max"), std::string::npos);

  const nlohmann::json file = nlohmann::json::parse(Slurp(json_path));
  EXPECT_EQ(file["format"], "ironfit.calibration/1");
  EXPECT_EQ(file["sensor"]["model"], "ak8963");
  const nlohmann::json& imu = file["imus"][0];
  EXPECT_EQ(imu["samples"]["read"], 1139);

  // The same numbers the library computes from the same file.
  SampleTable table;
  ASSERT_TRUE(ReadSamplesCsvFile(kWwr, {}, &table).ok());
  MinMaxCalibration minmax;
  std::vector<Eigen::Vector3d> field_ut;
  for (const Eigen::Vector3d& raw : table.values) field_ut.push_back(raw * 0.15);
  ASSERT_TRUE(ComputeMinMax(field_ut, &minmax).ok());
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(imu["minmax"]["offset_ut"][i].get<double>(), minmax.offset_ut[i], 1e-9);
    EXPECT_NEAR(imu["minmax"]["scale_ut"][i].get<double>(), minmax.scale_ut[i], 1e-9);
  }
  // Min/max removes some of the distortion that the offset alone leaves.
  EXPECT_LT(imu["minmax"]["residuals"]["rms_ut"].get<double>(),
            imu["raw"]["residuals"]["rms_ut"].get<double>());
  EXPECT_GT(imu["minmax"]["radius_ut"].get<double>(), 22.0);  // Earth's field in µT.
  EXPECT_LT(imu["minmax"]["radius_ut"].get<double>(), 67.0);

  // The full fit: used + outliers account for every unsaturated row, the matrix is symmetric,
  // and the fit is much closer to a sphere than min/max.
  const nlohmann::json& fit = imu["fit"];
  EXPECT_EQ(fit["model"], "full");
  EXPECT_EQ(imu["samples"]["used"].get<int>() + imu["samples"]["outliers"].get<int>(), 1139);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) EXPECT_EQ(fit["soft_iron"][r][c], fit["soft_iron"][c][r]);
  }
  EXPECT_LT(fit["residuals"]["rms_ut"].get<double>(),
            0.6 * imu["minmax"]["residuals"]["rms_ut"].get<double>());
  EXPECT_TRUE(fit["converged"].get<bool>());
  for (int i = 0; i < 3; ++i) EXPECT_GT(fit["offset_stddev_ut"][i].get<double>(), 0.0);
  EXPECT_GT(imu["coverage"]["fraction"].get<double>(), 0.5);
}

TEST(IronfitCliTest, JsonToStdoutMovesTheReportToStderr) {
  const CliRun run = Ironfit("fit --input_scale=100 --json=- " + kSource +
                             "/datasets/ckexplorer-lsm9ds1/samples.csv");
  ASSERT_EQ(run.exit_status, 0) << run.err;
  const nlohmann::json file = nlohmann::json::parse(run.out);
  EXPECT_EQ(file["imus"][0]["samples"]["used"], 12000);
  EXPECT_NE(run.err.find("IMU 0: 12000 samples read"), std::string::npos);
}

TEST(IronfitCliTest, EachImuIsFittedOnItsOwnAndOneFailureSetsTheStatus) {
  // Two IMUs of wwr data, one shifted by a known offset, and a third with two samples.
  SampleTable table;
  ASSERT_TRUE(ReadSamplesCsvFile(kWwr, {}, &table).ok());
  std::string csv = "sensor,x,y,z\n";
  for (const Eigen::Vector3d& v : table.values) {
    csv += "a," + std::to_string(v.x()) + "," + std::to_string(v.y()) + "," +
           std::to_string(v.z()) + "\n";
    csv += "b," + std::to_string(v.x() + 1000) + "," + std::to_string(v.y()) + "," +
           std::to_string(v.z() - 500) + "\n";
  }
  csv += "c,1,2,3\nc,4,5,6\n";
  const std::string path = TempPath("three_imus.csv");
  WriteFile(path, csv);
  const std::string json_path = TempPath("three_imus.json");
  const CliRun run =
      Ironfit("fit --sensor=ak8963 --imu_column=sensor --json=" + json_path + " " + path);
  EXPECT_EQ(run.exit_status, 3) << run.err;
  EXPECT_NE(run.err.find("IMU c: only 2 usable samples"), std::string::npos) << run.err;
  const nlohmann::json file = nlohmann::json::parse(Slurp(json_path));
  ASSERT_EQ(file["imus"].size(), 3u);
  const nlohmann::json& a = file["imus"][0]["minmax"]["offset_ut"];
  const nlohmann::json& b = file["imus"][1]["minmax"]["offset_ut"];
  EXPECT_NEAR(b[0].get<double>() - a[0].get<double>(), 1000 * 0.15, 1e-9);
  EXPECT_NEAR(b[2].get<double>() - a[2].get<double>(), -500 * 0.15, 1e-9);
  EXPECT_EQ(file["imus"][2]["samples"]["read"], 2);
  EXPECT_TRUE(file["imus"][2].contains("error"));
}

TEST(IronfitCliTest, MalformedRowStopsTheRunWithFileAndLine) {
  const std::string path = TempPath("bad.csv");
  WriteFile(path, "x,y,z\n1,2,3\n4,five,6\n");
  const std::string json_path = TempPath("bad.json");
  std::remove(json_path.c_str());
  const CliRun run = Ironfit("fit --json=" + json_path + " " + path);
  EXPECT_EQ(run.exit_status, 2);
  EXPECT_NE(run.err.find(path + ":3: column 'y' (field 2): 'five' is not a number"),
            std::string::npos)
      << run.err;
  EXPECT_TRUE(run.out.empty());
  EXPECT_FALSE(std::ifstream(json_path).good()) << "nothing may be written on bad input";
}

TEST(IronfitCliTest, CountsOutsideTheSensorRangeAreBadInput) {
  const std::string path = TempPath("big.csv");
  WriteFile(path, "x,y,z\n1,2,3\n1,2,40000\n");
  const CliRun run = Ironfit("fit --sensor=lis2mdl " + path);
  EXPECT_EQ(run.exit_status, 2);
  EXPECT_NE(run.err.find(":3: column 'z' (field 3): '40000' is outside -32768..32767"),
            std::string::npos)
      << run.err;
}

TEST(IronfitCliTest, AFieldBeyondAnyMagnetometerIsBadInput) {
  const std::string path = TempPath("huge.csv");
  WriteFile(path, "x,y,z\n1,2,3\n4,5,6\n1e160,1e160,1e160\n");
  const CliRun run = Ironfit("fit " + path);
  EXPECT_EQ(run.exit_status, 2) << run.err;
  EXPECT_NE(run.err.find("beyond any magnetometer"), std::string::npos) << run.err;
}

TEST(IronfitCliTest, ReadsStandardInput) {
  const std::string out = TempPath("stdin_out.txt");
  const std::string command =
      "cat " + kWwr + " | " + IRONFIT_BINARY + " fit --sensor=ak8963 - >" + out + " 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0);
  EXPECT_NE(Slurp(out).find("ironfit " IRONFIT_VERSION "  stdin"), std::string::npos);
}

TEST(IronfitCliTest, UsageErrorsExit2WithOneLine) {
  for (const std::string& arguments :
       {std::string("fit --no_such_flag " + kWwr), std::string("fit --field_ut=abc " + kWwr),
        std::string("fit --field_ut=-5 " + kWwr), std::string("fit --sensor=hmc " + kWwr),
        std::string("fit --sensor=ak8963 --asa=1,2 " + kWwr),
        std::string("fit --sensor=ak8963 --asa=300,128,128 " + kWwr), std::string("fit"),
        std::string("frobnicate"), std::string(""), std::string("fit /nonexistent.csv")}) {
    const CliRun run = Ironfit(arguments);
    EXPECT_EQ(run.exit_status, 2) << arguments << "\n" << run.err;
    EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << arguments << "\n" << run.err;
    EXPECT_EQ(run.err.rfind("ironfit: ", 0), 0u) << run.err;
  }
}

TEST(IronfitCliTest, SynthThenFitAgainstTheTruth) {
  const std::string csv = TempPath("synth.csv");
  const std::string truth = TempPath("synth_truth.json");
  const std::string json = TempPath("synth_fit.json");
  const CliRun synth = Ironfit(
      "synth --samples=5000 --axis_scales=1.2,1,0.9 --rotation_deg=20,-30,45 "
      "--outlier_fraction=0.03 --sensor=ak8963 --asa=176,178,165 --saturated_fraction=0.02 "
      "--seed=7 --output=" +
      csv + " --truth_output=" + truth);
  ASSERT_EQ(synth.exit_status, 0) << synth.err;
  const nlohmann::json truth_file = nlohmann::json::parse(Slurp(truth));
  EXPECT_EQ(truth_file["radius_ut"], 48.0);
  EXPECT_EQ(truth_file["sensor"], "ak8963");
  EXPECT_EQ(truth_file["outlier_lines"].size(), truth_file["outliers"].get<std::size_t>());

  const CliRun fit =
      Ironfit("fit --sensor=ak8963 --asa=176,178,165 --field_ut=48 --truth=" + truth +
              " --json=" + json + " " + csv);
  ASSERT_EQ(fit.exit_status, 0) << fit.err;
  EXPECT_NE(fit.out.find("against the truth"), std::string::npos) << fit.out;
  const nlohmann::json imu = nlohmann::json::parse(Slurp(json))["imus"][0];
  EXPECT_EQ(imu["samples"]["saturated"], truth_file["saturated"]);
  const double outliers = imu["samples"]["outliers"].get<double>();
  EXPECT_NEAR(outliers, truth_file["outliers"].get<double>(),
              0.2 * truth_file["outliers"].get<double>());
  EXPECT_LE(imu["truth"]["fit"]["direction_error_deg"]["max"].get<double>(), 0.05);
  EXPECT_GT(imu["truth"]["minmax"]["direction_error_deg"]["max"].get<double>(), 1.0);
  EXPECT_GT(imu["comparison"]["minmax_vs_fit_direction_deg"]["max"].get<double>(), 1.0);
  EXPECT_EQ(imu["fit"]["radius_ut"], 48.0);
}

TEST(IronfitCliTest, SamplesNearOnePlaneExit3WithTheReason) {
  const std::string csv = TempPath("plane.csv");
  ASSERT_EQ(Ironfit("synth --coverage=plane --output=" + csv).exit_status, 0);
  const std::string json = TempPath("plane.json");
  const CliRun fit = Ironfit("fit --json=" + json + " " + csv);
  EXPECT_EQ(fit.exit_status, 3);
  EXPECT_NE(fit.err.find("near one plane"), std::string::npos) << fit.err;
  EXPECT_NE(fit.err.find("turn it about another axis"), std::string::npos) << fit.err;
  const nlohmann::json imu = nlohmann::json::parse(Slurp(json))["imus"][0];
  EXPECT_FALSE(imu.contains("fit")) << "no confident number";
  EXPECT_TRUE(imu.contains("error"));
}

TEST(IronfitCliTest, AutoModelAndItsReasons) {
  const std::string csv = TempPath("sphere.csv");
  ASSERT_EQ(Ironfit("synth --axis_scales=1.1,1.1,1.1 --output=" + csv).exit_status, 0);
  const std::string json = TempPath("auto.json");
  const CliRun fit = Ironfit("fit --model=auto --json=" + json + " " + csv);
  ASSERT_EQ(fit.exit_status, 0) << fit.err;
  const nlohmann::json imu = nlohmann::json::parse(Slurp(json))["imus"][0];
  EXPECT_EQ(imu["fit"]["model"], "sphere");
  EXPECT_EQ(imu["fit"]["model_selection"]["candidates"].size(), 3u);
  EXPECT_NE(fit.out.find("auto: sphere against full"), std::string::npos) << fit.out;
}

TEST(IronfitCliTest, BadFitAndSynthFlagsExit2) {
  for (const std::string& arguments :
       {std::string("fit --model=ellipse " + kWwr), std::string("fit --loss=l1 " + kWwr),
        std::string("fit --truth=/nonexistent.json " + kWwr), std::string("synth"),
        std::string("synth --output=/tmp/x.csv --coverage=torus"),
        std::string("synth --output=/tmp/x.csv --axis_scales=1,0,1"),
        std::string("synth --output=/tmp/x.csv --saturated_fraction=0.1"),
        std::string("synth --output=/nonexistent/dir/x.csv")}) {
    const CliRun run = Ironfit(arguments);
    EXPECT_EQ(run.exit_status, 2) << arguments << "\n" << run.err;
    EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << arguments << "\n" << run.err;
  }
}

// --truth is the truth file fit reads; synth writes one with --truth_output. Each refuses the
// other's flag with a message naming the right one, and writes nothing.
TEST(IronfitCliTest, SynthRefusesTruthAndNamesTruthOutput) {
  const std::string csv = TempPath("refused_synth.csv");
  const std::string truth = TempPath("refused_truth.json");
  std::remove(csv.c_str());
  std::remove(truth.c_str());
  const CliRun synth = Ironfit("synth --output=" + csv + " --truth=" + truth);
  EXPECT_EQ(synth.exit_status, 2) << synth.err;
  EXPECT_NE(synth.err.find("--truth_output=PATH"), std::string::npos) << synth.err;
  EXPECT_EQ(std::count(synth.err.begin(), synth.err.end(), '\n'), 1) << synth.err;
  EXPECT_FALSE(std::ifstream(csv).good()) << "a refused run writes nothing";
  EXPECT_FALSE(std::ifstream(truth).good()) << "a refused run writes nothing";

  const CliRun fit = Ironfit("fit --truth_output=" + truth + " " + kWwr);
  EXPECT_EQ(fit.exit_status, 2) << fit.err;
  EXPECT_NE(fit.err.find("--truth=PATH"), std::string::npos) << fit.err;
  EXPECT_FALSE(std::ifstream(truth).good());
}

// --threads=N (0: one per core) is a flag of every command; a negative count is a usage error.
TEST(IronfitCliTest, ThreadsFlagIsCheckedAndTheFitDoesNotDependOnIt) {
  const CliRun negative = Ironfit("fit --threads=-1 " + kWwr);
  EXPECT_EQ(negative.exit_status, 2);
  EXPECT_NE(negative.err.find("--threads must be 0 or more"), std::string::npos) << negative.err;
  const std::string one = TempPath("threads1.json");
  const std::string two = TempPath("threads2.json");
  ASSERT_EQ(Ironfit("fit --sensor=ak8963 --threads=1 --json=" + one + " " + kWwr).exit_status, 0);
  ASSERT_EQ(Ironfit("fit --sensor=ak8963 --threads=2 --json=" + two + " " + kWwr).exit_status, 0);
  const nlohmann::json a = nlohmann::json::parse(Slurp(one))["imus"][0];
  const nlohmann::json b = nlohmann::json::parse(Slurp(two))["imus"][0];
  EXPECT_EQ(a["samples"], b["samples"]);
  EXPECT_EQ(a["minmax"], b["minmax"]) << "min/max takes no sums: the same bits on any threads";
  // On two threads the fit's sums are added in another order, so the solver may stop at a
  // slightly different point; the difference must be far inside the offset's own 1σ (1 % of it).
  for (int axis = 0; axis < 3; ++axis) {
    const double stddev_ut = a["fit"]["offset_stddev_ut"][axis].get<double>();
    EXPECT_NEAR(a["fit"]["offset_ut"][axis].get<double>(),
                b["fit"]["offset_ut"][axis].get<double>(), 0.01 * stddev_ut)
        << "axis " << axis;
  }
}

// `ironfit help` is made from the command table: every command with its usage line and its
// flags, and none of the words the house style keeps out of user-facing text.
TEST(IronfitCliTest, HelpListsEveryCommandAndItsFlags) {
  const CliRun help = Ironfit("help");
  ASSERT_EQ(help.exit_status, 0);
  for (const char* command : {"fit", "apply", "synth", "sensors", "serve"}) {
    EXPECT_NE(help.out.find(std::string("  ironfit ") + command + " "), std::string::npos)
        << command;
    EXPECT_NE(help.out.find(std::string("\n") + command + " flags:\n"), std::string::npos)
        << command;
  }
  EXPECT_NE(help.out.find("--truth_output=TRUTH.json"), std::string::npos) << help.out;
  EXPECT_NE(help.out.find("--threads=N"), std::string::npos) << help.out;
  EXPECT_EQ(help.out.find("interface.md"), std::string::npos) << help.out;
  std::string lower = help.out;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  // synth's --seed is a random generator's starting value; no other text says the word.
  for (std::size_t flag = lower.find("--seed"); flag != std::string::npos;
       flag = lower.find("--seed")) {
    lower.erase(flag, 6);
  }
  EXPECT_EQ(lower.find("seed"), std::string::npos) << help.out;
}

TEST(IronfitCliTest, SensorsListsEveryChipWithItsRanges) {
  const CliRun run = Ironfit("sensors");
  ASSERT_EQ(run.exit_status, 0) << run.err;
  EXPECT_EQ(run.err, "");
  for (const SensorSpec& spec : SensorTable()) {
    // Each chip opens a line of its own, its name padded into the first column.
    EXPECT_NE(run.out.find(std::string("\n") + spec.name + " "), std::string::npos) << spec.name;
    for (const SensorAlias& alias : spec.aliases) {
      EXPECT_NE(run.out.find(alias.name), std::string::npos) << alias.name;
    }
  }
  // HMC5883L table 9: ±4.7 gauss at 390 LSB/gauss, 100/390 µT/LSB.
  EXPECT_NE(run.out.find("±4.7 G"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("0.25641"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("-4096 on the axis"), std::string::npos) << run.out;
  EXPECT_EQ(Ironfit("sensors extra").exit_status, 2);
}

// A chip with ranges, fitted and applied: the calibration file records chip and range, and
// apply reads them back.
TEST(IronfitCliTest, ARangedChipRoundTripsThroughTheCalibrationFile) {
  const std::string samples = TempPath("hmc.csv");
  const std::string json = TempPath("hmc.json");
  const std::string applied = TempPath("hmc_applied.csv");
  const CliRun synth = Ironfit("synth --sensor=hmc5883l --sensor_range=4.7 --output=" + samples);
  ASSERT_EQ(synth.exit_status, 0) << synth.err;
  const CliRun fit =
      Ironfit("fit --sensor=hmc5883l --sensor_range=4.7 --json=" + json + " " + samples);
  ASSERT_EQ(fit.exit_status, 0) << fit.err << fit.out;
  EXPECT_NE(fit.out.find("hmc5883l, ±4.7 G"), std::string::npos) << fit.out;
  const nlohmann::json file = nlohmann::json::parse(Slurp(json));
  EXPECT_EQ(file["sensor"]["model"], "hmc5883l");
  EXPECT_EQ(file["sensor"]["range_gauss"], 4.7);
  EXPECT_DOUBLE_EQ(file["sensor"]["sensitivity_ut_per_lsb"].get<double>(), 100.0 / 390);
  const CliRun apply =
      Ironfit("apply --calibration=" + json + " --output=" + applied + " " + samples);
  EXPECT_EQ(apply.exit_status, 0) << apply.err;
  // Read at the wrong range the counts are another field: 390/230 = 1.7 × 48 µT = 81 µT, beyond
  // the field gate's 70 µT, so the run fails the gate (exit 4) rather than passing unnoticed.
  const CliRun other = Ironfit("fit --sensor=hmc5883l --sensor_range=8.1 " + samples);
  EXPECT_EQ(other.exit_status, 4) << other.err << other.out;
}

TEST(IronfitCliTest, SensorNamesAliasesAndRefusals) {
  const std::string samples = TempPath("mpu.csv");
  ASSERT_EQ(Ironfit("synth --sensor=ak8963 --output=" + samples).exit_status, 0);
  const CliRun alias = Ironfit("fit --sensor=mpu9250 " + samples);
  EXPECT_EQ(alias.exit_status, 0) << alias.err;
  EXPECT_NE(alias.out.find("ak8963 (the MPU-9250's magnetometer), 16-bit"), std::string::npos)
      << alias.out;
  const CliRun typo = Ironfit("fit --sensor=qmc5883 " + samples);
  EXPECT_EQ(typo.exit_status, 2);
  EXPECT_NE(typo.err.find("did you mean qmc5883l?"), std::string::npos) << typo.err;
  const CliRun range = Ironfit("fit --sensor=ak8963 --sensor_range=49.12 " + samples);
  EXPECT_EQ(range.exit_status, 2);
  EXPECT_NE(range.err.find("--sensor_range applies only to a chip with selectable ranges"),
            std::string::npos)
      << range.err;
  const CliRun unknown_range = Ironfit("fit --sensor=lis3mdl --sensor_range=10 " + samples);
  EXPECT_EQ(unknown_range.exit_status, 2);
  EXPECT_NE(unknown_range.err.find("its ranges are 4, 8, 12, 16 gauss"), std::string::npos)
      << unknown_range.err;
  const CliRun scale = Ironfit("fit --sensor=ak8963 --input_scale=100 " + samples);
  EXPECT_EQ(scale.exit_status, 2);
  EXPECT_NE(scale.err.find("--input_scale is for --sensor=generic"), std::string::npos)
      << scale.err;
  const CliRun bits = Ironfit("fit --sensor=lis2mdl --ak8963_bits=14 " + samples);
  EXPECT_EQ(bits.exit_status, 2);
  EXPECT_NE(bits.err.find("--ak8963_bits applies only to --sensor=ak8963"), std::string::npos)
      << bits.err;
}

TEST(IronfitCliTest, HelpAndVersion) {
  const CliRun help = Ironfit("help");
  EXPECT_EQ(help.exit_status, 0);
  EXPECT_NE(help.out.find("--sensor"), std::string::npos);
  EXPECT_EQ(Ironfit("--help").exit_status, 0);
  const CliRun version = Ironfit("--version");
  EXPECT_EQ(version.exit_status, 0);
  EXPECT_EQ(version.out, "ironfit " IRONFIT_VERSION "\n");
}

}  // namespace
}  // namespace ironfit
