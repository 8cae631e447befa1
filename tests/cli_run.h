// Running the ironfit binary from a test: its exit status, stdout and stderr. Shared by the
// end-to-end tests.
#ifndef IRONFIT_TESTS_CLI_RUN_H_
#define IRONFIT_TESTS_CLI_RUN_H_

#include <gtest/gtest.h>

#include <string>

#include "tests/testing.h"

namespace ironfit {

struct CliRun {
  int exit_status = -1;  // -1 when killed by a signal.
  std::string out;       // stdout
  std::string err;       // stderr
};

// `ironfit ARGUMENTS` with stdin from /dev/null; its stdout and stderr go to files named after
// the test and scratch (TempPath), so that tests running at once do not share them.
inline CliRun RunIronfit(const std::string& arguments, const std::string& scratch = "cli") {
  const std::string out = TempPath(scratch + "_stdout.txt");
  const std::string err = TempPath(scratch + "_stderr.txt");
  const std::string command =
      std::string(IRONFIT_BINARY) + " " + arguments + " >" + out + " 2>" + err + " </dev/null";
  CliRun run;
  run.exit_status = RunShell(command);
  run.out = Slurp(out);
  run.err = Slurp(err);
  return run;
}

}  // namespace ironfit

#endif  // IRONFIT_TESTS_CLI_RUN_H_
