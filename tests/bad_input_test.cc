// Hostile and awkward input (issue 5), as a table: every way a samples file, a calibration file,
// a truth file, a flag or an output path can be wrong, and the valid-but-awkward files that
// must still be read, each with the exit status and the words of the message it must get.
//
// Each case runs the ironfit binary in a directory of its own, under `timeout`, so that a hang
// fails the case instead of blocking the suite. Besides the status and the message, every run
// is checked for what no input may cause: death by a signal, an input file changed, a refused
// run (exit 2) that leaves a file behind or says more than one line, a temporary file left
// over, a line on stderr that is not ironfit's (a library's log line, an exception's what()),
// raw binary bytes (or bytes that are not UTF-8) on stdout or stderr. Valid but awkward files
// must give the very numbers of the plain file.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <sstream>
#include <string>

#include "common/utf8.h"
#include "tests/bad_input_cases.h"
#include "tests/cli_run.h"

namespace ironfit {
namespace {

namespace fs = std::filesystem;

// A hang fails after this long; a case takes well under a second.
constexpr int kTimeoutSeconds = 20;

// The first byte of text that a terminal or a log should not get raw: a control character
// other than newline and tab, or a byte that is not part of well-formed UTF-8 (the project's one
// rule, common/utf8.h). npos if none.
std::size_t FirstBinaryByte(const std::string& text) {
  const std::size_t invalid = FirstInvalidUtf8(text);
  const auto control = std::find_if(text.begin(), text.begin() + invalid, [](char ch) {
    const unsigned char c = static_cast<unsigned char>(ch);
    return (c < 0x20 && c != '\n' && c != '\t') || c == 0x7f;
  });
  if (control != text.begin() + invalid) return control - text.begin();
  return invalid == text.size() ? std::string::npos : invalid;
}

class BadInputTest : public testing::TestWithParam<BadInputCase> {};

TEST_P(BadInputTest, Exits) {
  const BadInputCase& c = GetParam();
  const std::string root = testing::TempDir() + "/bad_input";
  const std::string dir = root + "/" + c.name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string in = dir + "/" + c.input_name;
  const std::string aux = dir + "/aux.json";
  auto expand = [&](std::string text) {
    text = ReplaceAll(text, "{in}", in);
    text = ReplaceAll(text, "{aux}", aux);
    text = ReplaceAll(text, "{out}", dir + "/out");
    return ReplaceAll(text, "{dir}", dir);
  };
  std::string in_bytes, aux_bytes;
  std::set<std::string> inputs;
  if (c.input) {
    in_bytes = c.input();
    WriteFile(in, in_bytes);
    inputs.insert(c.input_name);
  }
  if (c.aux) {
    aux_bytes = c.aux();
    WriteFile(aux, aux_bytes);
    inputs.insert("aux.json");
  }

  // stdout and stderr beside the case's directory, which must hold only what the run made.
  const std::string out_path = root + "/" + c.name + ".stdout";
  const std::string err_path = root + "/" + c.name + ".stderr";
  const std::string stdin_source =
      c.stdin_from.empty() ? "" : "(" + c.stdin_from + ") 2>/dev/null | ";
  const std::string command = stdin_source + "timeout -k 5 " + std::to_string(kTimeoutSeconds) +
                              " " + IRONFIT_BINARY + (c.stdin_from.empty() ? " </dev/null" : "") +
                              " >" + out_path + " 2>" + err_path + " " + expand(c.args);
  const int status = std::system(command.c_str());
  CaseRun run;
  run.dir = dir;
  run.out = Slurp(out_path);
  run.err = Slurp(err_path);
  ASSERT_FALSE(WIFSIGNALED(status)) << command << "\nkilled by signal " << WTERMSIG(status);
  ASSERT_TRUE(WIFEXITED(status)) << command;
  run.exit_status = WEXITSTATUS(status);
  // timeout: 124 when it had to stop the run; 128 + N when the run died of signal N.
  ASSERT_NE(run.exit_status, 124) << command << "\nhung: stopped after " << kTimeoutSeconds << " s";
  ASSERT_LT(run.exit_status, 124) << command << "\ndied: " << run.err;

  EXPECT_EQ(run.exit_status, c.exit_status) << command << "\nstderr: " << run.err;
  const std::string& where = c.exit_status == 0 ? run.out : run.err;
  for (const std::string& fragment : c.fragments) {
    EXPECT_NE(where.find(expand(fragment)), std::string::npos)
        << "missing: " << expand(fragment) << "\nin " << (c.exit_status == 0 ? "stdout" : "stderr")
        << ":\n"
        << where;
  }
  EXPECT_EQ(FirstBinaryByte(run.err), std::string::npos) << "raw bytes in stderr: " << run.err;
  EXPECT_EQ(FirstBinaryByte(run.out), std::string::npos) << "raw bytes in stdout";
  EXPECT_LT(run.err.size(), 4096u) << "a message echoes too much of the input";
  // Only ironfit's lines on stderr: no library's log line (glog: "E20240101 12:00:00.000 ...").
  std::istringstream lines(run.err);
  for (std::string line; std::getline(lines, line);) {
    EXPECT_EQ(line.rfind("ironfit: ", 0), 0u) << "not ironfit's line on stderr: " << line;
  }
  if (c.exit_status == 2) {
    // One line, the program's: not a glog dump, an exception's what() or a usage page.
    EXPECT_EQ(run.err.rfind("ironfit: ", 0), 0u) << run.err;
    EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << run.err;
  }

  if (c.input) {
    EXPECT_EQ(Slurp(in), in_bytes) << "the samples file was changed";
  }
  if (c.aux) {
    EXPECT_EQ(Slurp(aux), aux_bytes) << "the second input was changed";
  }
  std::set<std::string> left;
  for (const auto& entry : fs::directory_iterator(dir)) {
    left.insert(entry.path().filename().string());
  }
  for (const std::string& name : left) {
    EXPECT_EQ(name.find(".tmp."), std::string::npos) << "a temporary file was left: " << name;
  }
  if (c.exit_status == 2) {
    EXPECT_EQ(left, inputs) << "a refused run wrote a file";
  }
  if (c.check) c.check(run);
}

INSTANTIATE_TEST_SUITE_P(BadInput, BadInputTest, testing::ValuesIn(BadInputCases()),
                         [](const testing::TestParamInfo<BadInputCase>& info) {
                           return info.param.name;
                         });

}  // namespace
}  // namespace ironfit
