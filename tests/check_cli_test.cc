// End-to-end: `ironfit check` holds (exit 0) on a held-out half of a bundled recording and fails
// (exit 4) on a recording of another board, its verdict line names each failed gate with its
// value and limit, and what it cannot judge is bad input (exit 2). The verdict line's format
// (report/verdict.h) on its own.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "report/verdict.h"
#include "tests/check_recordings.h"
#include "tests/cli_run.h"

namespace ironfit {
namespace {

CliRun Ironfit(const std::string& arguments) { return RunIronfit(arguments, "check"); }

// One failed gate of a verdict line, as "NAME VALUE[ UNIT] SIDE LIMIT[ UNIT]".
struct FailedGate {
  std::string gate;
  double value = NAN;
  std::string side;  // ">" or "<"
  double limit = NAN;
};

// The failed gates of "verdict: fails: A, B"; none for any other line.
std::vector<FailedGate> FailedGates(const std::string& line) {
  const std::string prefix = "verdict: fails: ";
  std::vector<FailedGate> gates;
  if (line.rfind(prefix, 0) != 0) return gates;
  std::istringstream parts(line.substr(prefix.size()));
  for (std::string part; std::getline(parts, part, ',');) {
    std::istringstream words(part);
    FailedGate gate;
    std::string value, word, limit;
    words >> gate.gate >> value >> word;
    if (word != ">" && word != "<") words >> word;  // A unit after the value.
    gate.side = word;
    words >> limit;
    gate.value = std::stod(value);
    gate.limit = std::stod(limit);
    gates.push_back(gate);
  }
  return gates;
}

// The line of the table that starts with `label` ("" when there is none).
std::string RowOf(const std::string& text, const std::string& label) {
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(label, 0) == 0) return line;
  }
  return "";
}

// What the calibration file says and what the test computes from it on the samples: µT from
// the LSM9DS1's gauss (--input_scale=100), |S(m − b)| − R per row.
struct Independent {
  double rms_percent = 0.0;
  double measured_field_ut = 0.0;  // (R + mean residual) at det S = 1.
  double offset_ut = 0.0;
};
Independent ComputeIndependently(const std::string& calibration, const std::string& samples) {
  const nlohmann::json fit = nlohmann::json::parse(Slurp(calibration))["imus"][0]["fit"];
  Eigen::Matrix3d s;
  Eigen::Vector3d b;
  for (int i = 0; i < 3; ++i) {
    b[i] = fit["offset_ut"][i].get<double>();
    for (int j = 0; j < 3; ++j) s(i, j) = fit["soft_iron"][i][j].get<double>();
  }
  const double radius_ut = fit["radius_ut"].get<double>();
  std::istringstream in(Slurp(samples));
  std::string line;
  std::getline(in, line);  // The header.
  double sum = 0.0, sum_squares = 0.0;
  int n = 0;
  for (char comma; std::getline(in, line); ++n) {
    std::istringstream row(line);
    Eigen::Vector3d gauss;
    row >> gauss.x() >> comma >> gauss.y() >> comma >> gauss.z();
    const double r = (s * (100.0 * gauss - b)).norm() - radius_ut;
    sum += r;
    sum_squares += r * r;
  }
  Independent result;
  result.rms_percent = 100.0 * std::sqrt(sum_squares / n) / radius_ut;
  result.measured_field_ut = (radius_ut + sum / n) / std::cbrt(s.determinant());
  result.offset_ut = b.norm();
  return result;
}

TEST(CheckCliTest, HoldsOnTheHeldOutHalfOfTheRightRecording) {
  const CheckCase held_out = HeldOutHalf("holds");
  const CliRun run =
      Ironfit("check --calibration=" + held_out.calibration + " " + held_out.samples);
  EXPECT_EQ(run.exit_status, 0) << run.out << run.err;
  EXPECT_EQ(FirstLine(run.out), "verdict: holds") << run.out;
  // Every gate's row is there and holds.
  for (const char* row : {"flagged as outliers", "rms |B| − radius, rows kept", "coverage",
                          "field measured", "|offset|", "direction spread"}) {
    EXPECT_NE(run.out.find(row), std::string::npos) << row << "\n" << run.out;
  }
  EXPECT_EQ(run.out.find("fails"), std::string::npos) << run.out;
}

TEST(CheckCliTest, FailsOnARecordingOfAnotherBoard) {
  const CheckCase other = AnotherBoard("board");
  const CliRun run = Ironfit("check --calibration=" + other.calibration + " " + other.samples);
  EXPECT_EQ(run.exit_status, 4) << run.out << run.err;
  const std::vector<FailedGate> failed = FailedGates(FirstLine(run.out));
  ASSERT_FALSE(failed.empty()) << run.out;
  // Not one row of the other board is on the AKM board's sphere, and the rms (over every row,
  // as none is kept) is far beyond the gate.
  EXPECT_EQ(failed[0].gate, "max_flagged_percent");
  EXPECT_GT(failed[0].value, 99.0);
  ASSERT_GE(failed.size(), 2u);
  EXPECT_EQ(failed[1].gate, "max_rms_percent");
  EXPECT_GT(failed[1].value, 10 * failed[1].limit);
}

// Each gate made to fail alone on the held-out half by a limit past what the half measures:
// the verdict line names that gate only, with the value the test computes from the calibration
// file (to the 4 digits it prints) and the limit as given. No outlier rows on this half, so
// the kept rows are every row.
TEST(CheckCliTest, EachFailedGateIsNamedWithItsValueAndLimit) {
  const CheckCase held_out = HeldOutHalf("gates");
  const Independent expected = ComputeIndependently(held_out.calibration, held_out.samples);
  struct Case {
    std::string flag;
    std::string gate;
    std::string side;
    double limit;
    double value;  // NAN: not computed here (the coverage's cells are the solver's).
  };
  const std::vector<Case> cases = {
      {"--max_rms_percent=0.5", "max_rms_percent", ">", 0.5, expected.rms_percent},
      {"--min_coverage=0.95", "min_coverage", "<", 0.95, NAN},
      {"--field_range_ut=40,70", "min_field_ut", "<", 40, expected.measured_field_ut},
      {"--field_range_ut=20,25", "max_field_ut", ">", 25, expected.measured_field_ut},
      {"--max_offset_ut=10", "max_offset_ut", ">", 10, expected.offset_ut},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.flag);
    const CliRun run = Ironfit("check " + c.flag + " --calibration=" + held_out.calibration + " " +
                               held_out.samples);
    EXPECT_EQ(run.exit_status, 4) << run.out << run.err;
    ASSERT_NE(RowOf(run.out, "flagged as outliers").find(" 0 (0.00 %)"), std::string::npos)
        << run.out;
    const std::vector<FailedGate> failed = FailedGates(FirstLine(run.out));
    ASSERT_EQ(failed.size(), 1u) << run.out;
    EXPECT_EQ(failed[0].gate, c.gate);
    EXPECT_EQ(failed[0].side, c.side);
    EXPECT_EQ(failed[0].limit, c.limit);
    EXPECT_TRUE(c.side == ">" ? failed[0].value > c.limit : failed[0].value < c.limit);
    if (!std::isnan(c.value)) {
      EXPECT_NEAR(failed[0].value, c.value, 5e-4 * c.value);
    }
  }
}

// fit's direction gate, judged on the calibration file's own 1σ direction uncertainty (the fit's
// covariance, which the recording checked does not have): a limit below the file's value fails
// with that value; a file without the member is not judged on it.
TEST(CheckCliTest, TheDirectionGateJudgesTheCalibrationFilesOwnUncertainty) {
  const CheckCase held_out = HeldOutHalf("direction");
  nlohmann::json calibration = nlohmann::json::parse(Slurp(held_out.calibration));
  const double max_deg =
      calibration["imus"][0]["fit"]["direction_uncertainty_deg"]["max"].get<double>();
  ASSERT_GT(max_deg, 0.0);
  const std::string limit = std::to_string(max_deg / 2);
  const CliRun run = Ironfit("check --max_direction_error_deg=" + limit +
                             " --calibration=" + held_out.calibration + " " + held_out.samples);
  EXPECT_EQ(run.exit_status, 4) << run.out << run.err;
  const std::vector<FailedGate> failed = FailedGates(FirstLine(run.out));
  ASSERT_EQ(failed.size(), 1u) << run.out;
  EXPECT_EQ(failed[0].gate, "max_direction_error_deg");
  EXPECT_NEAR(failed[0].value, max_deg, 5e-4 * max_deg);

  calibration["imus"][0]["fit"].erase("direction_uncertainty_deg");
  const std::string without = TempPath("direction_without.json");
  WriteFile(without, calibration.dump());
  const CliRun older = Ironfit("check --max_direction_error_deg=" + limit +
                               " --calibration=" + without + " " + held_out.samples);
  EXPECT_EQ(older.exit_status, 0) << older.out << older.err;
  EXPECT_EQ(FirstLine(older.out), "verdict: holds") << older.out;
}

// The flagged share on its own: a calibration of clean synthetic samples judged on samples of
// the same sensor with 20 % spikes of 10–50 µT. The fit's rule flags the spikes well beyond
// its noise (0.3 µT): more than the 5 % limit, and no more than the spikes (20 % of 6000 rows,
// binomial: 3 standard deviations are 1.6 %).
TEST(CheckCliTest, MostRowsFlaggedIsAFailedGate) {
  const std::string sensor = " --samples=6000 --offset_ut=12,-30,8 --axis_scales=1.1,1,0.92";
  const std::string clean = TempPath("clean.csv"), spiky = TempPath("spiky.csv");
  const std::string calibration = TempPath("clean.json");
  ASSERT_EQ(Ironfit("synth" + sensor + " --seed=3 --output=" + clean).exit_status, 0);
  ASSERT_EQ(
      Ironfit("synth" + sensor + " --seed=4 --outlier_fraction=0.2 --output=" + spiky).exit_status,
      0);
  ASSERT_EQ(Ironfit("fit --json=" + calibration + " " + clean).exit_status, 0);
  const CliRun run = Ironfit("check --calibration=" + calibration + " " + spiky);
  EXPECT_EQ(run.exit_status, 4) << run.out << run.err;
  const std::vector<FailedGate> failed = FailedGates(FirstLine(run.out));
  ASSERT_EQ(failed.size(), 1u) << run.out;
  EXPECT_EQ(failed[0].gate, "max_flagged_percent");
  EXPECT_EQ(failed[0].limit, 5.0);
  EXPECT_GT(failed[0].value, 5.0);
  EXPECT_LE(failed[0].value, 21.6);
  // Clean samples of another seed hold.
  const std::string other_clean = TempPath("other_clean.csv");
  ASSERT_EQ(Ironfit("synth" + sensor + " --seed=5 --output=" + other_clean).exit_status, 0);
  const CliRun again = Ironfit("check --calibration=" + calibration + " " + other_clean);
  EXPECT_EQ(FirstLine(again.out), "verdict: holds") << again.out;
}

// What check cannot judge: exit 2, the reason, nothing on stdout.
TEST(CheckCliTest, RefusesWhatItCannotJudge) {
  const CheckCase held_out = HeldOutHalf("refuse");
  const std::string ulog =
      std::string(IRONFIT_SOURCE_DIR) + "/datasets/px4-ulog/sample_px4_events.ulg";
  struct Case {
    std::string arguments;
    std::string message;
  };
  const std::vector<Case> cases = {
      {"check " + held_out.samples, "check needs --calibration=CAL.json"},
      {"check --calibration=" + held_out.calibration, "check needs a samples file"},
      {"check --calibration=" + held_out.calibration + " --sensor=lis2mdl " + held_out.samples,
       "not for the sensor the flags give"},
      {"check --calibration=" + held_out.samples + " " + held_out.samples, "not JSON"},
      {"check --calibration=" + held_out.calibration + " " + TempPath("absent.csv"),
       "absent.csv: cannot open"},
      {"check --calibration=" + held_out.calibration + " " + ulog,
       "is a PX4 ULog: check reads CSV only"},
      {"check --max_flagged_percent=101 --calibration=" + held_out.calibration + " " +
           held_out.samples,
       "--max_flagged_percent is a percentage"},
  };
  for (const Case& c : cases) {
    const CliRun run = Ironfit(c.arguments);
    EXPECT_EQ(run.exit_status, 2) << c.arguments;
    EXPECT_NE(run.err.find(c.message), std::string::npos) << c.arguments << ": " << run.err;
    EXPECT_EQ(run.out, "") << c.arguments;
  }
}

TEST(VerdictLineTest, NamesEachFailedGateWithItsValueAndLimit) {
  Verdict pass;
  pass.gates = {{"max_rms_percent", 1.2, 3.0, true}};
  EXPECT_EQ(FormatVerdictLine({{"0", pass}}), "verdict: holds");
  Verdict fail;
  fail.pass = false;
  fail.gates = {{"max_rms_percent", 41.23456, 3.0, false},
                {"min_coverage", 0.43, 0.5, false},
                {"max_field_ut", 88.0, 70.0, false},
                {"max_flagged_percent", 1.0, 5.0, true}};
  EXPECT_EQ(FormatVerdictLine({{"0", fail}}),
            "verdict: fails: max_rms_percent 41.23 % > 3 %, min_coverage 0.43 < 0.5, "
            "max_field_ut 88 µT > 70 µT");
  // Several IMUs: each failing one by name, the passing one left out.
  EXPECT_EQ(FormatVerdictLine({{"left", pass}, {"right", fail}}),
            "verdict: fails: IMU right: max_rms_percent 41.23 % > 3 %, min_coverage 0.43 < 0.5, "
            "max_field_ut 88 µT > 70 µT");
  const GateResult not_a_number{"max_direction_error_deg", NAN, 0.5, false};
  EXPECT_EQ(FormatFailedGate(not_a_number), "max_direction_error_deg not a number > 0.5°");
}

}  // namespace
}  // namespace ironfit
