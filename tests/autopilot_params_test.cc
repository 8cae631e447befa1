// The autopilot parameter files (report/autopilot_params.h), read back as each autopilot reads
// them and applied with each autopilot's own formula, written here from its source and not
// from ironfit's code:
//  ArduPilot, libraries/AP_Compass/AP_Compass_Backend.cpp, AP_Compass_Backend::correct_field:
//    mag += offsets; if (have_scale_factor) mag *= scale_factor; mag = mat * mag, with
//    mat = [[DIA.x, ODI.x, ODI.y], [ODI.x, DIA.y, ODI.z], [ODI.y, ODI.z, DIA.z]], and
//    Compass::have_scale_factor true for 1/1.5 <= SCALE <= 1.5; the field in milligauss. The file
//    read as MAVProxy's mavparm.load reads it (a '#' line is a comment, ',' or blanks separate).
//  PX4, src/lib/sensor_calibration/Magnetometer.hpp, calibration::Magnetometer::Correct:
//    _scale * (data - _offset) (the rotation and power compensation are the vehicle's), with
//    _scale(0,1) = (1,0) = XODIAG, (0,2) = (2,0) = YODIAG, (1,2) = (2,1) = ZODIAG
//    (Magnetometer::set_offdiagonal); the field in gauss. The file read as QGroundControl's
//    .params: '#' lines skipped, five tab-separated fields.
// The corrected field must have the fit's residuals on the samples the fit used: the files
// hold at least six significant digits, so the residuals differ from the fit's by far less than
// 1 % of their rms (the noise), while a wrong sign, unit, order or matrix element moves every
// residual by about the offset or the soft iron's deviation from a sphere, many times the noise.
#include "report/autopilot_params.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "pipeline/calibration_run.h"
#include "pipeline/fit_parameters.h"
#include "pipeline/run_outputs.h"
#include "solver/synthetic.h"
#include "tests/cli_run.h"
#include "tests/test_sphere.h"
#include "tests/testing.h"

namespace ironfit {
namespace {

// Fractions of the fit's rms residual by which the autopilot's residuals may differ (above).
constexpr double kRmsTolerance = 0.01;

std::string Dataset(const std::string& path) {
  return std::string(IRONFIT_SOURCE_DIR) + "/datasets/" + path;
}

// NAME -> value, as MAVProxy's mavparm.load reads a .parm file.
std::map<std::string, double> ReadParm(const std::string& text) {
  std::map<std::string, double> params;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    for (char& c : line) c = c == ',' ? ' ' : c;
    std::istringstream fields(line);
    std::string name, value, extra;
    fields >> name >> value;
    EXPECT_FALSE(fields >> extra) << "more than NAME VALUE: " << line;
    params[name] = std::stod(value);
  }
  return params;
}

struct QgcValue {
  double value = 0.0;
  int type = 0;  // MAV_PARAM_TYPE
};

// NAME -> value and type, as QGroundControl reads a .params file.
std::map<std::string, QgcValue> ReadQgcParams(const std::string& text) {
  std::map<std::string, QgcValue> params;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> fields;
    std::istringstream row(line);
    for (std::string field; std::getline(row, field, '\t');) fields.push_back(field);
    EXPECT_EQ(fields.size(), 5u) << line;
    if (fields.size() != 5) continue;
    EXPECT_EQ(fields[0], "1") << "vehicle id: " << line;
    EXPECT_EQ(fields[1], "1") << "component id: " << line;
    params[fields[2]] = {std::stod(fields[3]), std::stoi(fields[4])};
  }
  return params;
}

double Get(const std::map<std::string, double>& params, const std::string& name) {
  const auto found = params.find(name);
  EXPECT_NE(found, params.end()) << name << " is missing";
  return found == params.end() ? NAN : found->second;
}

double Get(const std::map<std::string, QgcValue>& params, const std::string& name, int type = 9) {
  const auto found = params.find(name);
  EXPECT_NE(found, params.end()) << name << " is missing";
  if (found == params.end()) return NAN;
  EXPECT_EQ(found->second.type, type) << name;
  return found->second.value;
}

// ArduPilot's parameter names (AP_Compass.cpp's table): COMPASS_OFS_X, COMPASS_OFS2_X, ...
std::string ApName(const std::string& group, int compass, const std::string& axis) {
  return "COMPASS_" + group + (compass > 1 ? std::to_string(compass) : "") +
         (axis.empty() ? "" : "_" + axis);
}

// AP_Compass_Backend::correct_field on a field in milligauss.
Eigen::Vector3d ArdupilotCorrect(const std::map<std::string, double>& p, int compass,
                                 Eigen::Vector3d mag) {
  const Eigen::Vector3d offsets(Get(p, ApName("OFS", compass, "X")),
                                Get(p, ApName("OFS", compass, "Y")),
                                Get(p, ApName("OFS", compass, "Z")));
  const Eigen::Vector3d dia(Get(p, ApName("DIA", compass, "X")),
                            Get(p, ApName("DIA", compass, "Y")),
                            Get(p, ApName("DIA", compass, "Z")));
  const Eigen::Vector3d odi(Get(p, ApName("ODI", compass, "X")),
                            Get(p, ApName("ODI", compass, "Y")),
                            Get(p, ApName("ODI", compass, "Z")));
  const double scale = Get(p, ApName("SCALE", compass, ""));
  mag += offsets;
  if (scale >= 1.0 / 1.5 && scale <= 1.5) mag *= scale;
  Eigen::Matrix3d mat;
  mat << dia.x(), odi.x(), odi.y(), odi.x(), dia.y(), odi.z(), odi.y(), odi.z(), dia.z();
  return mat * mag;
}

// calibration::Magnetometer::Correct without rotation and power, on a field in gauss.
Eigen::Vector3d Px4Correct(const std::map<std::string, QgcValue>& p, int n,
                           const Eigen::Vector3d& data) {
  const std::string prefix = "CAL_MAG" + std::to_string(n) + "_";
  const Eigen::Vector3d offset(Get(p, prefix + "XOFF"), Get(p, prefix + "YOFF"),
                               Get(p, prefix + "ZOFF"));
  Eigen::Matrix3d scale = Eigen::Matrix3d::Zero();
  scale(0, 0) = Get(p, prefix + "XSCALE");
  scale(1, 1) = Get(p, prefix + "YSCALE");
  scale(2, 2) = Get(p, prefix + "ZSCALE");
  scale(0, 1) = scale(1, 0) = Get(p, prefix + "XODIAG");
  scale(0, 2) = scale(2, 0) = Get(p, prefix + "YODIAG");
  scale(1, 2) = scale(2, 1) = Get(p, prefix + "ZODIAG");
  return scale * (data - offset);
}

// |corrected| − radius over the samples the fit used, against the fit's own statistics.
void ExpectFitResiduals(const ImuCalibration& imu, const std::vector<Eigen::Vector3d>& corrected_ut,
                        const std::string& what) {
  ASSERT_TRUE(imu.fit_ok) << what;
  const std::vector<uint8_t>& outlier = imu.fit.outlier;
  ASSERT_TRUE(outlier.empty() || outlier.size() == corrected_ut.size()) << what;
  double sum = 0.0, sum_squares = 0.0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < corrected_ut.size(); ++i) {
    if (!outlier.empty() && outlier[i]) continue;
    const double residual = corrected_ut[i].norm() - imu.fit.calibration.radius_ut;
    sum += residual;
    sum_squares += residual * residual;
    ++count;
  }
  ASSERT_GT(count, 0u) << what;
  const ResidualStats& fit = imu.fit_residuals;
  EXPECT_EQ(count, fit.count) << what;
  const double tolerance = kRmsTolerance * fit.rms_ut;
  EXPECT_NEAR(std::sqrt(sum_squares / count), fit.rms_ut, tolerance) << what;
  EXPECT_NEAR(sum / count, fit.mean_ut, tolerance) << what;
}

// ArduPilot's corrected field (mG, 10 per µT) of each sample, in µT.
std::vector<Eigen::Vector3d> ArdupilotFieldUt(const std::string& parm, int compass,
                                              const std::vector<Eigen::Vector3d>& samples_ut) {
  const std::map<std::string, double> params = ReadParm(parm);
  std::vector<Eigen::Vector3d> corrected;
  for (const Eigen::Vector3d& m : samples_ut) {
    corrected.push_back(ArdupilotCorrect(params, compass, 10.0 * m) / 10.0);
  }
  return corrected;
}

// PX4's corrected field (gauss, 0.01 per µT) of each sample, in µT.
std::vector<Eigen::Vector3d> Px4FieldUt(const std::string& text, int n,
                                        const std::vector<Eigen::Vector3d>& samples_ut) {
  const std::map<std::string, QgcValue> params = ReadQgcParams(text);
  std::vector<Eigen::Vector3d> corrected;
  for (const Eigen::Vector3d& m : samples_ut) {
    corrected.push_back(Px4Correct(params, n, 0.01 * m) / 0.01);
  }
  return corrected;
}

FitSettings Settings(const FitParameters& parameters) {
  FitSettings settings;
  EXPECT_TRUE(MakeFitSettings(parameters, QualityGates(), &settings).ok());
  return settings;
}

CalibrationRun RunOnFile(const std::string& path, const FitParameters& parameters) {
  CalibrationRun run;
  const Status status = ReadAndCalibrateFile(path, Settings(parameters), nullptr, &run);
  EXPECT_TRUE(status.ok()) << status.message();
  return run;
}

CalibrationRun RunOnSamples(const std::vector<Eigen::Vector3d>& samples_ut, double field_ut = 0.0) {
  SampleTable table;
  table.source = "synthetic";
  table.columns = {"x", "y", "z"};
  table.first_line = 2;
  table.values = samples_ut;
  FitParameters parameters;
  if (field_ut > 0.0) {
    parameters.field_ut = field_ut;
    parameters.field_ut_given = true;
  }
  CalibrationRun run;
  const Status status = CalibrateTable(std::move(table), Settings(parameters), &run);
  EXPECT_TRUE(status.ok()) << status.message();
  return run;
}

RunOutputs Outputs(const CalibrationRun& run, int compass_index = 0) {
  OutputRequest request;
  request.ardupilot = true;
  request.px4 = true;
  request.compass_index = compass_index;
  request.source = run.source;
  request.date = "2026-01-01 00:00:00 UTC";
  RunOutputs outputs;
  const Status status = FormatRunOutputs(run, request, &outputs);
  EXPECT_TRUE(status.ok()) << status.message();
  return outputs;
}

void ExpectBothFilesHoldTheFit(const CalibrationRun& run, const std::string& what) {
  ASSERT_EQ(run.results.size(), 1u) << what;
  const RunOutputs outputs = Outputs(run);
  const std::vector<Eigen::Vector3d>& samples = run.imus[0].field_ut;
  ExpectFitResiduals(run.results[0], ArdupilotFieldUt(outputs.ardupilot_params, 1, samples),
                     what + ", ArduPilot");
  ExpectFitResiduals(run.results[0], Px4FieldUt(outputs.px4_params, 0, samples), what + ", PX4");
}

TEST(AutopilotParamsTest, BundledAkmRecordingKeepsTheFitsResiduals) {
  FitParameters parameters;
  parameters.sensor = "ak8963";
  ExpectBothFilesHoldTheFit(RunOnFile(Dataset("wwr-magcal/samples.csv"), parameters), "wwr-magcal");
}

TEST(AutopilotParamsTest, BundledLsm9ds1RecordingKeepsTheFitsResiduals) {
  FitParameters parameters;
  parameters.input_scale = 100.0;  // gauss
  ExpectBothFilesHoldTheFit(RunOnFile(Dataset("ckexplorer-lsm9ds1/samples.csv"), parameters),
                            "ckexplorer-lsm9ds1");
}

// With the local field given, the corrected field is the truth's, in each autopilot's unit, and
// the offsets are the truth's with each autopilot's sign: within 4 standard errors.
TEST(AutopilotParamsTest, SyntheticTruthInEachAutopilotsUnitsAndSigns) {
  const SyntheticSamples synthetic =
      MakeSyntheticSamples(StandardSynthetic(4000, Eigen::Vector3d(20.0, -35.0, 50.0), 11));
  const CalibrationRun run = RunOnSamples(synthetic.field_ut, synthetic.truth.radius_ut);
  ExpectBothFilesHoldTheFit(run, "synthetic");
  const ImuCalibration& imu = run.results[0];
  const RunOutputs outputs = Outputs(run);
  const std::map<std::string, double> ardupilot = ReadParm(outputs.ardupilot_params);
  const std::map<std::string, QgcValue> px4 = ReadQgcParams(outputs.px4_params);
  const char* const axes[3] = {"X", "Y", "Z"};
  for (int i = 0; i < 3; ++i) {
    const double truth_ut = synthetic.truth.offset_ut[i];
    const double error_ut = 4.0 * imu.fit.offset_stddev_ut[i];
    EXPECT_NEAR(Get(ardupilot, ApName("OFS", 1, axes[i])), -10.0 * truth_ut, 10.0 * error_ut);
    EXPECT_NEAR(Get(px4, std::string("CAL_MAG0_") + axes[i] + "OFF"), 0.01 * truth_ut,
                0.01 * error_ut);
  }
  // The mean corrected magnitude: the field, within 4 standard errors of a mean of N residuals.
  const double error_ut =
      4.0 * imu.fit_residuals.rms_ut / std::sqrt(static_cast<double>(imu.fit_residuals.count));
  double ardupilot_mg = 0.0, px4_gauss = 0.0;
  for (const Eigen::Vector3d& m : synthetic.field_ut) {
    ardupilot_mg += ArdupilotCorrect(ardupilot, 1, 10.0 * m).norm() / synthetic.field_ut.size();
    px4_gauss += Px4Correct(px4, 0, 0.01 * m).norm() / synthetic.field_ut.size();
  }
  EXPECT_NEAR(ardupilot_mg, 10.0 * synthetic.truth.radius_ut, 10.0 * error_ut);
  EXPECT_NEAR(px4_gauss, 0.01 * synthetic.truth.radius_ut, 0.01 * error_ut);
}

// Two IMUs: compass 1 and 2 (CAL_MAG0 and 1) in file order, or the one --compass_index names.
TEST(AutopilotParamsTest, EachImuIsItsCompassInFileOrder) {
  SyntheticOptions options = StandardSynthetic(3000, Eigen::Vector3d(0.0, 10.0, 0.0), 5);
  const CalibrationRun first = RunOnSamples(MakeSyntheticSamples(options).field_ut);
  options.offset_ut = Eigen::Vector3d(-15.0, 30.0, 5.0);
  options.seed = 6;
  CalibrationRun both = RunOnSamples(MakeSyntheticSamples(options).field_ut);
  const CalibrationRun second = both;
  both.results.insert(both.results.begin(), first.results[0]);
  both.imus.insert(both.imus.begin(), first.imus[0]);
  const RunOutputs outputs = Outputs(both);
  for (int k = 0; k < 2; ++k) {
    ExpectFitResiduals(both.results[k],
                       ArdupilotFieldUt(outputs.ardupilot_params, k + 1, both.imus[k].field_ut),
                       "ArduPilot compass " + std::to_string(k + 1));
    ExpectFitResiduals(both.results[k], Px4FieldUt(outputs.px4_params, k, both.imus[k].field_ut),
                       "PX4 CAL_MAG" + std::to_string(k));
  }
  const RunOutputs picked = Outputs(both, 2);
  EXPECT_EQ(ReadParm(picked.ardupilot_params).count("COMPASS_OFS_X"), 0u);
  ExpectFitResiduals(second.results[0],
                     ArdupilotFieldUt(picked.ardupilot_params, 2, second.imus[0].field_ut),
                     "--compass_index=2, ArduPilot");
  ExpectFitResiduals(second.results[0], Px4FieldUt(picked.px4_params, 1, second.imus[0].field_ut),
                     "--compass_index=2, PX4");
}

// 200 µT of hard iron is 2000 mG, beyond ArduPilot's default COMPASS_OFFS_MAX of 1800 mG
// (CompassCalibrator::fit_acceptable); PX4 only warns of a large offset.
TEST(AutopilotParamsTest, OffsetBeyondArdupilotsLimitIsRefused) {
  SyntheticOptions options = StandardSynthetic(3000, Eigen::Vector3d(0.0, 0.0, 0.0), 7);
  options.offset_ut = Eigen::Vector3d(0.0, 200.0, 0.0);
  const CalibrationRun run = RunOnSamples(MakeSyntheticSamples(options).field_ut);
  ASSERT_TRUE(run.results[0].fit_ok);
  for (int compass : {1, 2}) {
    AutopilotParamsOptions params;
    params.compass_index = compass;
    std::string text = "stale";
    const Status status = FormatArdupilotParams(run.results, params, &text);
    EXPECT_EQ(status.code(), Status::Code::kBadInput);
    char expected[96];
    std::snprintf(expected, sizeof(expected), "%s would be %.6g",
                  ApName("OFS", compass, "Y").c_str(),
                  -10.0 * run.results[0].fit.calibration.offset_ut.y());
    EXPECT_NE(status.message().find(expected), std::string::npos) << status.message();
    EXPECT_NE(status.message().find("1800"), std::string::npos) << status.message();
    EXPECT_EQ(text, "");
  }
  std::string px4;
  EXPECT_TRUE(FormatPx4Params(run.results, {}, &px4).ok());
  ExpectFitResiduals(run.results[0], Px4FieldUt(px4, 0, run.imus[0].field_ut), "PX4");
}

// A local field of 30 µT given for a 48 µT sensor makes SCALE 0.625, which correct_field would
// ignore (below COMPASS_MIN_SCALE_FACTOR = 1/1.5).
TEST(AutopilotParamsTest, ScaleArdupilotWouldIgnoreIsRefused) {
  const CalibrationRun run = RunOnSamples(
      MakeSyntheticSamples(StandardSynthetic(3000, Eigen::Vector3d(0.0, 0.0, 0.0), 8)).field_ut,
      30.0);
  ASSERT_TRUE(run.results[0].fit_ok);
  std::string text;
  const Status status = FormatArdupilotParams(run.results, {}, &text);
  EXPECT_EQ(status.code(), Status::Code::kBadInput);
  EXPECT_NE(status.message().find("COMPASS_SCALE would be 0.6"), std::string::npos)
      << status.message();
}

// PX4 keeps the device id as the bits of an int32 (Magnetometer::ParametersSave).
TEST(AutopilotParamsTest, Px4DeviceIdIsWrittenAsInt32) {
  const CalibrationRun run = RunOnSamples(
      MakeSyntheticSamples(StandardSynthetic(2000, Eigen::Vector3d(0.0, 0.0, 0.0), 9)).field_ut);
  AutopilotParamsOptions options;
  for (const auto& [device_id, written] :
       std::vector<std::pair<int64_t, double>>{{396825, 396825.0}, {3000000000, -1294967296.0}}) {
    options.device_ids = {device_id};
    std::string text;
    ASSERT_TRUE(FormatPx4Params(run.results, options, &text).ok());
    EXPECT_EQ(Get(ReadQgcParams(text), "CAL_MAG0_ID", 6), written);
  }
  options.device_ids = {-1};
  std::string text;
  ASSERT_TRUE(FormatPx4Params(run.results, options, &text).ok());
  EXPECT_EQ(ReadQgcParams(text).count("CAL_MAG0_ID"), 0u);
}

// The ULog's device ids reach the run, one per IMU; its 22 samples are too few to fit, so no
// autopilot file is made, with the IMU's reason.
TEST(AutopilotParamsTest, UlogDeviceIdsAndNoFileWithoutAFit) {
  const CalibrationRun run =
      RunOnFile(Dataset("px4-ulog/sample_logging_tagged_and_default_params.ulg"), FitParameters());
  ASSERT_EQ(run.device_ids.size(), run.results.size());
  for (std::size_t k = 0; k < run.results.size(); ++k) {
    EXPECT_NE(run.results[k].imu.find("(device_id " + std::to_string(run.device_ids[k]) + ")"),
              std::string::npos)
        << run.results[k].imu;
  }
  ASSERT_FALSE(run.results[0].fit_ok);
  OutputRequest request;
  request.px4 = true;
  RunOutputs outputs;
  const Status status = FormatRunOutputs(run, request, &outputs);
  EXPECT_FALSE(status.ok());
  EXPECT_NE(status.message().find("--px4: IMU " + run.results[0].imu + " has no fit"),
            std::string::npos)
      << status.message();
  EXPECT_EQ(outputs.px4_params, "");
}

TEST(AutopilotParamsCliTest, FitWritesBothFilesIntoADirectory) {
  const std::string dir = TempPath("autopilot_cli_dir");
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const CliRun fit = RunIronfit("fit --sensor=ak8963 --ardupilot=" + dir + " --px4=" + dir + " " +
                                    Dataset("wwr-magcal/samples.csv"),
                                "autopilot_cli_dir");
  ASSERT_EQ(fit.exit_status, 0) << fit.err;
  const std::map<std::string, double> parm = ReadParm(Slurp(dir + "/samples.parm"));
  EXPECT_EQ(parm.size(), 10u);
  EXPECT_EQ(parm.count("COMPASS_SCALE"), 1u);
  const std::map<std::string, QgcValue> params = ReadQgcParams(Slurp(dir + "/samples.params"));
  EXPECT_EQ(params.size(), 9u);  // No device id in a CSV.
  EXPECT_EQ(params.count("CAL_MAG0_ZODIAG"), 1u);
  std::filesystem::remove_all(dir);
}

TEST(AutopilotParamsCliTest, RefusedCalibrationWritesNothingAndExits2) {
  const std::string samples = TempPath("autopilot_far_offset.csv");
  const std::string parm = TempPath("autopilot_far_offset.parm");
  const std::string json = TempPath("autopilot_far_offset.json");
  std::filesystem::remove(parm);
  std::filesystem::remove(json);
  ASSERT_EQ(RunIronfit("synth --offset_ut=250,0,0 --seed=4 --output=" + samples, "autopilot_synth")
                .exit_status,
            0);
  const CliRun fit = RunIronfit("fit --ardupilot=" + parm + " --json=" + json + " " + samples,
                                "autopilot_far_offset");
  EXPECT_EQ(fit.exit_status, 2);
  EXPECT_NE(fit.err.find("COMPASS_OFS_X would be -2"), std::string::npos) << fit.err;
  EXPECT_NE(fit.err.find("1800"), std::string::npos) << fit.err;
  EXPECT_FALSE(std::filesystem::exists(parm));
  EXPECT_FALSE(std::filesystem::exists(json)) << "one run's outputs are written together or not";
}

// The outputs' common rules hold for the new two: never over an input, a path per input in a
// batch.
TEST(AutopilotParamsCliTest, OutputPathsFollowTheOtherOutputsRules) {
  const std::string samples = TempPath("autopilot_input.csv");
  ASSERT_EQ(RunIronfit("synth --seed=2 --output=" + samples, "autopilot_input_synth").exit_status,
            0);
  const std::string before = Slurp(samples);
  const CliRun over_input =
      RunIronfit("fit --px4=" + samples + " " + samples, "autopilot_over_input");
  EXPECT_EQ(over_input.exit_status, 2);
  EXPECT_NE(over_input.err.find("is an input file"), std::string::npos) << over_input.err;
  EXPECT_EQ(Slurp(samples), before);
  const CliRun batch =
      RunIronfit("fit --ardupilot=one.parm " + samples + " " + Dataset("wwr-magcal/samples.csv"),
                 "autopilot_batch");
  EXPECT_EQ(batch.exit_status, 2);
  EXPECT_NE(batch.err.find("--ardupilot=one.parm: with several input files"), std::string::npos)
      << batch.err;
}

TEST(AutopilotParamsCliTest, CompassIndexIsCheckedBeforeReading) {
  const CliRun too_high =
      RunIronfit("fit --ardupilot=x.parm --compass_index=4 /nonexistent.csv", "autopilot_idx");
  EXPECT_EQ(too_high.exit_status, 2);
  EXPECT_NE(too_high.err.find("--compass_index=4: ArduPilot keeps compasses 1 to 3"),
            std::string::npos)
      << too_high.err;
  const CliRun alone = RunIronfit("fit --compass_index=1 /nonexistent.csv", "autopilot_alone");
  EXPECT_EQ(alone.exit_status, 2);
  EXPECT_NE(alone.err.find("--compass_index is for --ardupilot or --px4"), std::string::npos)
      << alone.err;
}

}  // namespace
}  // namespace ironfit
