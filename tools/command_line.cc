#include "tools/command_line.h"

#include <gflags/gflags.h>

#include <iostream>

#include "common/outcome.h"

namespace ironfit {

int ReportFailure(const Status& status) {
  std::cerr << "ironfit: " << status.message() << "\n";
  return ExitStatus(OutcomeOf(status));
}

bool FlagGiven(const char* name) { return !gflags::GetCommandLineFlagInfoOrDie(name).is_default; }

Status ParseCommandLine(int argc, char** argv, CommandLine* command_line) {
  *command_line = CommandLine();
  bool only_positional = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (only_positional || arg == "-" || arg.empty() || arg[0] != '-') {
      if (command_line->command.empty()) {
        command_line->command = arg;
      } else {
        command_line->positional.push_back(arg);
      }
      continue;
    }
    if (arg == "--") {
      only_positional = true;
      continue;
    }
    const std::string body = arg.substr(arg[1] == '-' ? 2 : 1);
    const std::size_t equals = body.find('=');
    std::string name = body.substr(0, equals);
    const bool has_value = equals != std::string::npos;
    std::string value = has_value ? body.substr(equals + 1) : "";
    if (name == "help" || name == "h") {
      command_line->help = true;
      continue;
    }
    if (name == "version") {
      command_line->version = true;
      continue;
    }
    gflags::CommandLineFlagInfo info;
    if (!gflags::GetCommandLineFlagInfo(name.c_str(), &info)) {
      // --noflag sets a boolean flag to false, as gflags allows.
      if (!has_value && name.rfind("no", 0) == 0 &&
          gflags::GetCommandLineFlagInfo(name.substr(2).c_str(), &info) && info.type == "bool") {
        name = name.substr(2);
        value = "false";
      } else {
        return Status::BadInput("unknown flag --" + name + " (see 'ironfit help')");
      }
    } else if (!has_value) {
      if (info.type == "bool") {
        value = "true";
      } else if (i + 1 < argc) {
        value = argv[++i];
      } else {
        return Status::BadInput("--" + name + " needs a value");
      }
    }
    if (gflags::SetCommandLineOption(name.c_str(), value.c_str()).empty()) {
      return Status::BadInput("--" + name + ": '" + value + "' is not a valid " + info.type);
    }
  }
  return Status::Ok();
}

}  // namespace ironfit
