// The bundled recordings `check` and `apply` are judged on (tests/check_cli_test.cc,
// tests/apply_cli_test.cc): a held-out half of one recording, and a recording of another board
// in the same units (raw counts), each with the calibration made for it.
#ifndef IRONFIT_TESTS_CHECK_RECORDINGS_H_
#define IRONFIT_TESTS_CHECK_RECORDINGS_H_

#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include "tests/cli_run.h"
#include "tests/testing.h"

namespace ironfit {

inline std::string BundledRecording(const std::string& folder) {
  return std::string(IRONFIT_SOURCE_DIR) + "/datasets/" + folder + "/samples.csv";
}

struct CheckCase {
  std::string calibration;  // `ironfit fit --json` of the recording it was made for.
  std::string samples;      // The rows to judge it on.
};

// The LSM9DS1 recording (gauss, clean, near-uniform coverage; datasets/README.md) cut in two
// by row order, each half with the header: the calibration of the first half (which passes
// fit's gates), judged on the second half, recorded after it and not seen by the fit.
inline CheckCase HeldOutHalf(const std::string& scratch) {
  std::istringstream in(Slurp(BundledRecording("ckexplorer-lsm9ds1")));
  std::string header;
  std::getline(in, header);
  std::vector<std::string> rows;
  for (std::string line; std::getline(in, line);) rows.push_back(line);
  EXPECT_EQ(rows.size(), 12000u) << "datasets/ckexplorer-lsm9ds1 changed";
  std::string first = header + "\n", second = header + "\n";
  for (std::size_t i = 0; i < rows.size(); ++i)
    (i < rows.size() / 2 ? first : second) += rows[i] + "\n";
  const CheckCase c{TempPath(scratch + "_first_half.json"), TempPath(scratch + "_second_half.csv")};
  const std::string first_path = TempPath(scratch + "_first_half.csv");
  WriteFile(first_path, first);
  WriteFile(c.samples, second);
  const CliRun fit =
      RunIronfit("fit --input_scale=100 --json=" + c.calibration + " " + first_path, scratch);
  EXPECT_EQ(fit.exit_status, 0) << "the first half passes fit's gates: " << fit.out << fit.err;
  return c;
}

// The AKM recording's calibration (datasets/wwr-magcal, --sensor=ak8963) and the QMC5883L
// recording of another board (datasets/tomisuarez-qmc5883l-filtered), both raw counts: read
// through the calibration's chain, every row is a plausible number and none is on its sphere.
inline CheckCase AnotherBoard(const std::string& scratch) {
  const CheckCase c{TempPath(scratch + "_akm.json"),
                    BundledRecording("tomisuarez-qmc5883l-filtered")};
  const CliRun fit = RunIronfit(
      "fit --sensor=ak8963 --json=" + c.calibration + " " + BundledRecording("wwr-magcal"),
      scratch);
  EXPECT_EQ(fit.exit_status, 0) << fit.out << fit.err;
  return c;
}

// The first line of a command's output.
inline std::string FirstLine(const std::string& text) { return text.substr(0, text.find('\n')); }

}  // namespace ironfit

#endif  // IRONFIT_TESTS_CHECK_RECORDINGS_H_
