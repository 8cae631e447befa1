// The table of hostile and awkward input (issue 5): every way a samples file, a calibration
// file, a truth file, a flag or an output path can be wrong, and the valid-but-awkward files
// that must still be read, each with the exit status and the words of the message it must get.
// bad_input_test.cc runs every row on the command line; service_test.cc sends the rows that a
// request can express (samples and fit flags) to `ironfit serve`.
#ifndef IRONFIT_TESTS_BAD_INPUT_CASES_H_
#define IRONFIT_TESTS_BAD_INPUT_CASES_H_

#include <functional>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

namespace ironfit {

// What one run of the binary gave.
struct CaseRun {
  int exit_status = -1;  // The process's exit status; -1 when it did not exit normally.
  std::string out;       // stdout
  std::string err;       // stderr
  std::string dir;       // The case's directory: its inputs and outputs.
};

std::string ReplaceAll(std::string text, const std::string& from, const std::string& to);

// ---------------------------------------------------------------------------------------------
// The table's rows.

// The bytes of an input file, made when the case runs: the table itself stays cheap to list.
using Bytes = std::function<std::string()>;

Bytes Text(std::string bytes);

struct BadInputCase {
  std::string name;  // The test's name.
  // The command line after the binary. {in}, {aux}, {out} and {dir} stand for the samples
  // file, the second input (a calibration or truth file), an output path and the case's
  // directory; nothing is passed on stdin unless the arguments redirect it.
  std::string args;
  Bytes input;  // The bytes of {in}; null: no samples file.
  std::string input_name = "samples.csv";
  Bytes aux;  // The bytes of {aux}; null: none.
  int exit_status = 0;
  // Each must appear in stderr (the message), or for exit 0 in stdout (the report); with the
  // same placeholders as args.
  std::vector<std::string> fragments;
  std::function<void(const CaseRun&)> check;  // More checks of the outcome; null: none.
  // A shell command whose output is the run's stdin (an endless stream); empty: /dev/null or
  // what the arguments redirect.
  std::string stdin_from;

  // Copies of this case with one member changed, for the table's chained builders.
  BadInputCase Aux(Bytes bytes) const { return With(&BadInputCase::aux, std::move(bytes)); }
  BadInputCase InputName(std::string name) const {
    return With(&BadInputCase::input_name, std::move(name));
  }
  BadInputCase Expect(int status, std::vector<std::string> messages) const {
    BadInputCase c = With(&BadInputCase::exit_status, status);
    c.fragments = std::move(messages);
    return c;
  }
  BadInputCase StdinFrom(std::string command) const {
    return With(&BadInputCase::stdin_from, std::move(command));
  }
  BadInputCase Check(std::function<void(const CaseRun&)> more) const {
    return With(&BadInputCase::check, std::move(more));
  }

 private:
  template <typename Member, typename Value>
  BadInputCase With(Member BadInputCase::*member, Value value) const {
    BadInputCase c = *this;
    c.*member = std::move(value);
    return c;
  }
};

BadInputCase Case(std::string name, std::string args, Bytes input = nullptr);

// gtest prints a failing case's parameter: its name says which row it is.
void PrintTo(const BadInputCase& c, std::ostream* out);

// The table.
std::vector<BadInputCase> BadInputCases();

}  // namespace ironfit

#endif  // IRONFIT_TESTS_BAD_INPUT_CASES_H_
