// Running the ironfit binary from a test: its exit status, stdout and stderr; and reading a
// file whole. Shared by the end-to-end tests.
#ifndef IRONFIT_TESTS_CLI_RUN_H_
#define IRONFIT_TESTS_CLI_RUN_H_

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

namespace ironfit {

inline std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

struct CliRun {
  int exit_status = -1;  // -1 when killed by a signal.
  std::string out;       // stdout
  std::string err;       // stderr
};

// `ironfit ARGUMENTS` with stdin from /dev/null; scratch names its output files in the test's
// temporary directory, so that tests running at once do not share them.
inline CliRun RunIronfit(const std::string& arguments, const std::string& scratch = "cli") {
  const std::string out = testing::TempDir() + "/" + scratch + "_stdout.txt";
  const std::string err = testing::TempDir() + "/" + scratch + "_stderr.txt";
  const std::string command =
      std::string(IRONFIT_BINARY) + " " + arguments + " >" + out + " 2>" + err + " </dev/null";
  const int status = std::system(command.c_str());
  CliRun run;
  run.exit_status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  run.out = Slurp(out);
  run.err = Slurp(err);
  return run;
}

}  // namespace ironfit

#endif  // IRONFIT_TESTS_CLI_RUN_H_
