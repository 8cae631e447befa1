// ironfit: calibrates magnetometers from raw samples recorded while the device is turned
// through many orientations. This file only dispatches to the commands; see interface.md.
#include <gflags/gflags.h>
#include <glog/logging.h>
#include <malloc.h>

#include <iostream>
#include <string>

#include "common/atomic_file.h"
#include "tools/apply_command.h"
#include "tools/command_line.h"
#include "tools/fit_command.h"
#include "tools/serve_command.h"
#include "tools/synth_command.h"

namespace {

void PrintUsage(std::ostream& out) {
  out << "ironfit " IRONFIT_VERSION
         " - magnetometer hard- and soft-iron calibration\n\n"
         "usage:\n"
         "  ironfit fit [flags] SAMPLES.csv   calibrate, print a report, write the outputs\n"
         "  ironfit apply --calibration=CAL.json [--output=OUT.csv] SAMPLES.csv\n"
         "                                    add calibrated µT, |B| and a flag to every row\n"
         "  ironfit synth [flags] --output=SAMPLES.csv [--truth=TRUTH.json]\n"
         "  ironfit serve [--bind=127.0.0.1] [--port=8080] [--db=ironfit.db]\n"
         "                                    the calibration service (HTTP, SQLite)\n"
         "  ironfit help | ironfit --version\n\n"
         "fit flags:\n"
      << ironfit::FitUsage() << "\napply flags:\n"
      << ironfit::ApplyUsage() << "\nsynth flags:\n"
      << ironfit::SynthUsage() << "\nserve flags:\n"
      << ironfit::ServeUsage()
      << "\nexit status: 0 calibrated; 2 bad input or usage; 3 the data cannot determine the\n"
         "calibration (the message says why and what to do); 4 a calibration fails a\n"
         "quality gate.\n"
         "Diagnostics: --minloglevel=0 shows glog's INFO lines on stderr.\n";
}

}  // namespace

int main(int argc, char** argv) {
  // The run allocates and frees arrays of tens of MB (text, samples, residuals). glibc would map
  // each from the kernel afresh and pay a page fault per 4 KB every time; served from the heap
  // and kept there, freed arrays are reused without faults (10 % of a 1M-sample run here).
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);

  // An interrupted run removes the output it was writing (io/atomic_file.h).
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
  if (command_line.version) {
    std::cout << "ironfit " IRONFIT_VERSION "\n";
    return 0;
  }
  if (command_line.help || command_line.command == "help") {
    PrintUsage(std::cout);
    return 0;
  }
  if (command_line.command == "fit") return ironfit::RunFitCommand(command_line.positional);
  if (command_line.command == "apply") return ironfit::RunApplyCommand(command_line.positional);
  if (command_line.command == "synth") return ironfit::RunSynthCommand(command_line.positional);
  if (command_line.command == "serve") return ironfit::RunServeCommand(command_line.positional);
  if (command_line.command.empty()) {
    std::cerr << "ironfit: no command given (see 'ironfit help')\n";
  } else {
    std::cerr << "ironfit: unknown command '" << command_line.command << "' (see 'ironfit help')\n";
  }
  return 2;
}
