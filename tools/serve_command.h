// `ironfit serve`: the calibration service (service/serve.h) with its flags.
#ifndef IRONFIT_TOOLS_SERVE_COMMAND_H_
#define IRONFIT_TOOLS_SERVE_COMMAND_H_

#include <string>
#include <vector>

namespace ironfit {

int RunServeCommand(const std::vector<std::string>& arguments);

// The flags of `serve`, for `ironfit help`.
const char* ServeUsage();

}  // namespace ironfit

#endif  // IRONFIT_TOOLS_SERVE_COMMAND_H_
