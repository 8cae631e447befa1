// Command-line parsing for `ironfit COMMAND [flags] FILES`.
//
// Flags are gflags flags, but parsed here rather than by gflags::ParseCommandLineFlags: that
// function exits with status 1 on an unknown flag or a bad value, and docs/cli.md promises
// exit status 2 with a one-line reason for every usage error. gflags still holds the flag
// registry, the types and the value parsing (SetCommandLineOption).
#ifndef IRONFIT_TOOLS_COMMAND_LINE_H_
#define IRONFIT_TOOLS_COMMAND_LINE_H_

#include <string>
#include <vector>

#include "common/status.h"

namespace ironfit {

struct CommandLine {
  std::string command;                  // First positional argument ("fit", "help", ...).
  std::vector<std::string> positional;  // The rest, in order.
  bool help = false;                    // --help or -h.
  bool version = false;                 // --version.
};

Status ParseCommandLine(int argc, char** argv, CommandLine* command_line);

// Whether the user gave the flag `name` (rather than its default).
bool FlagGiven(const char* name);

// Prints "ironfit: <message>" on stderr and returns the exit status the failure calls for.
int ReportFailure(const Status& status);

}  // namespace ironfit

#endif  // IRONFIT_TOOLS_COMMAND_LINE_H_
