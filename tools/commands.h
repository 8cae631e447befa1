// The commands of `ironfit`, as one table: each parses its flags, calls pipeline/ (or
// service/), and prints. `ironfit help` is made from the table (ironfit_main.cc).
#ifndef IRONFIT_TOOLS_COMMANDS_H_
#define IRONFIT_TOOLS_COMMANDS_H_

#include <string>
#include <vector>

namespace ironfit {

// Runs a command on its positional arguments; returns the process exit status (docs/cli.md).
using CommandRun = int (*)(const std::vector<std::string>& arguments);

struct Command {
  const char* name;         // "fit".
  const char* usage;        // The command line after "ironfit ", on one line.
  const char* description;  // What it does, in a few words; "" for none.
  const char* flags_usage;  // Its flags, a line each, for `ironfit help`.
  CommandRun run;
};

// fit, apply, synth, sensors, serve, in the order `ironfit help` lists them.
const std::vector<Command>& CommandTable();

int RunFitCommand(const std::vector<std::string>& arguments);      // fit_command.cc
int RunApplyCommand(const std::vector<std::string>& arguments);    // apply_command.cc
int RunCheckCommand(const std::vector<std::string>& arguments);    // check_command.cc
int RunSynthCommand(const std::vector<std::string>& arguments);    // synth_command.cc
int RunServeCommand(const std::vector<std::string>& arguments);    // serve_command.cc
int RunLiveCommand(const std::vector<std::string>& arguments);     // live_command.cc
int RunSensorsCommand(const std::vector<std::string>& arguments);  // sensors_command.cc

}  // namespace ironfit

#endif  // IRONFIT_TOOLS_COMMANDS_H_
