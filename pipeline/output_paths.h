// Where `ironfit fit` reads and writes: the input files its arguments name, and the path of each
// requested output for each input (docs/cli.md: several files, {name}, directories).
#ifndef IRONFIT_PIPELINE_OUTPUT_PATHS_H_
#define IRONFIT_PIPELINE_OUTPUT_PATHS_H_

#include <string>
#include <vector>

#include "common/status.h"

namespace ironfit {

// The outputs as the user names them (the flags --json, --header, --report, --plots,
// --ardupilot, --px4): a path, a directory, or a path with {name}; empty: not written. json "-"
// is stdout.
struct OutputTemplates {
  std::string json;
  std::string header;
  std::string report;
  std::string plots;
  std::string ardupilot;  // .parm
  std::string px4;        // .params
};

// Where the outputs of one input go; empty: not written.
struct OutputPaths {
  std::string json;  // "-": stdout.
  std::string header;
  std::string report;
  std::string plots_dir;
  std::string ardupilot;
  std::string px4;
};

// The input files: the arguments, with a directory standing for the .csv files in it (sorted).
Status ExpandInputs(const std::vector<std::string>& arguments, std::vector<std::string>* files);

// Several inputs, or a directory of them: each output then needs a path per input.
bool IsBatch(const std::vector<std::string>& arguments, const std::vector<std::string>& files);

// Before any file is read: the templates can serve every input (a batch cannot write one
// --json=- or one fixed path for all).
Status CheckOutputTemplates(const OutputTemplates& templates, const std::string& first_input,
                            bool batch);

// The outputs of `input`: a template naming an existing directory gets NAME.extension inside
// it, "{name}" is replaced by the input's file name without extension ("stdin" for "-").
// `truth` (may be empty) is a further input that no output may name: inputs are never written.
Status ResolveOutputPaths(const OutputTemplates& templates, const std::string& input,
                          const std::string& truth, bool batch, OutputPaths* paths);

}  // namespace ironfit

#endif  // IRONFIT_PIPELINE_OUTPUT_PATHS_H_
