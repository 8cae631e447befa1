// `ironfit synth`: a synthetic distorted sphere with known truth (solver/synthetic.h), written
// as a samples CSV and a truth file.
#ifndef IRONFIT_TOOLS_SYNTH_COMMAND_H_
#define IRONFIT_TOOLS_SYNTH_COMMAND_H_

#include <string>
#include <vector>

namespace ironfit {

int RunSynthCommand(const std::vector<std::string>& arguments);
const char* SynthUsage();

}  // namespace ironfit

#endif  // IRONFIT_TOOLS_SYNTH_COMMAND_H_
