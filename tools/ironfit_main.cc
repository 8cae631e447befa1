// ironfit: calibrates magnetometers from raw samples recorded while the device is turned
// through many orientations. This file only dispatches to the commands of the table
// (tools/commands.h); docs/cli.md describes them.
#include <gflags/gflags.h>
#include <glog/logging.h>
#include <malloc.h>

#include <cstring>
#include <iostream>
#include <string>

#include "common/atomic_file.h"
#include "common/outcome.h"
#include "tools/command_line.h"
#include "tools/commands.h"
#include "tools/sensor_flags.h"

namespace ironfit {
namespace {

// The column where a command's description starts in the usage lines.
constexpr std::size_t kDescriptionColumn = 36;

void PrintUsage(std::ostream& out) {
  out << "ironfit " IRONFIT_VERSION " - magnetometer hard- and soft-iron calibration\n\nusage:\n";
  for (const Command& command : CommandTable()) {
    std::string line = std::string("  ironfit ") + command.usage;
    if (*command.description != '\0') {
      line += line.size() + 2 < kDescriptionColumn
                  ? std::string(kDescriptionColumn - line.size(), ' ')
                  : "\n" + std::string(kDescriptionColumn, ' ');
      line += command.description;
    }
    out << line << "\n";
  }
  out << "  ironfit help | ironfit --version\n";
  for (const Command& command : CommandTable()) {
    out << "\n" << command.name << " flags:\n" << command.flags_usage;
  }
  out << "\nexit status: 0 calibrated; 2 bad input or usage; 3 the data cannot determine the\n"
         "calibration (the message says why and what to do); 4 a calibration fails a\n"
         "quality gate.\n"
         "Diagnostics: --minloglevel=0 shows glog's INFO lines on stderr.\n";
}

int Run(const CommandLine& command_line) {
  if (command_line.version) {
    std::cout << "ironfit " IRONFIT_VERSION "\n";
    return ExitStatus(Outcome::kCalibrated);
  }
  if (command_line.help || command_line.command == "help") {
    PrintUsage(std::cout);
    return ExitStatus(Outcome::kCalibrated);
  }
  for (const Command& command : CommandTable()) {
    if (command_line.command != command.name) continue;
    const Status status = ApplyThreadsFlag();
    if (!status.ok()) return ReportFailure(status);
    return command.run(command_line.positional);
  }
  return ReportFailure(Status::BadInput(command_line.command.empty()
                                            ? "no command given (see 'ironfit help')"
                                            : "unknown command '" + command_line.command +
                                                  "' (see 'ironfit help')"));
}

}  // namespace
}  // namespace ironfit

int main(int argc, char** argv) {
  // The run allocates and frees arrays of tens of MB (text, samples, residuals). glibc would map
  // each from the kernel afresh and pay a page fault per 4 KB every time; served from the heap
  // and kept there, freed arrays are reused without faults (10 % of a 1M-sample run here).
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);

  // An interrupted run removes the output it was writing (common/atomic_file.h).
  ironfit::InstallOutputCleanup();

  // Diagnostics go to stderr; the report owns stdout. INFO lines only when asked for.
  FLAGS_logtostderr = true;
  // Ceres logs its internal findings (e.g. a near rank-deficient covariance, which ironfit
  // reports in its own words) as errors; they are for developers, so by default nothing below
  // FATAL reaches the user's stderr. --minloglevel=0 shows everything.
  // Set as the default, not as a value, so that a command can tell whether the user gave one.
  gflags::SetCommandLineOptionWithMode("minloglevel", std::to_string(google::GLOG_FATAL).c_str(),
                                       gflags::SET_FLAGS_DEFAULT);
  google::InitGoogleLogging(argv[0]);

  ironfit::CommandLine command_line;
  const ironfit::Status status = ironfit::ParseCommandLine(argc, argv, &command_line);
  if (!status.ok()) return ironfit::ReportFailure(status);
  return ironfit::Run(command_line);
}
