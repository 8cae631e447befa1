#include "pipeline/output_paths.h"

#include <algorithm>
#include <filesystem>

#include "common/atomic_file.h"

namespace ironfit {
namespace {

// One output of one input: `flag` names it in messages, `extension` ends a path in a directory.
Status OutputPath(const std::string& flag, const std::string& value, const std::string& input,
                  const std::string& extension, bool batch, std::string* path) {
  *path = "";
  if (value.empty()) return Status::Ok();
  const std::filesystem::path input_path(input);
  const std::string name = input == "-" ? "stdin" : input_path.stem().string();
  std::error_code error;
  if (value != "-" && std::filesystem::is_directory(value, error)) {
    *path = (std::filesystem::path(value) / (name + extension)).string();
    return Status::Ok();
  }
  const std::size_t token = value.find("{name}");
  if (token != std::string::npos) {
    *path = value;
    path->replace(token, 6, name);
    return Status::Ok();
  }
  if (batch) {
    return Status::BadInput("--" + flag + "=" + value +
                            ": with several input files, give a directory or a path with "
                            "{name} (e.g. out/{name}" +
                            extension + ")");
  }
  *path = value;
  return Status::Ok();
}

// Every output's path for `input`, not yet checked against the inputs.
Status ResolveTemplates(const OutputTemplates& templates, const std::string& input, bool batch,
                        OutputPaths* paths) {
  Status status = OutputPath("json", templates.json, input, ".json", batch, &paths->json);
  if (status.ok()) {
    status = OutputPath("header", templates.header, input, ".h", batch, &paths->header);
  }
  if (status.ok()) {
    status = OutputPath("report", templates.report, input, ".html", batch, &paths->report);
  }
  if (status.ok()) {
    status = OutputPath("ardupilot", templates.ardupilot, input, ".parm", batch, &paths->ardupilot);
  }
  if (status.ok()) status = OutputPath("px4", templates.px4, input, ".params", batch, &paths->px4);
  // One input: the directory given, made if missing, whose plots a second run replaces (not
  // DIR/NAME once DIR exists). A batch: a directory per input, DIR/NAME, or the {name} path.
  const bool plots_dir_as_given = !batch && templates.plots.find("{name}") == std::string::npos;
  if (status.ok() && plots_dir_as_given) paths->plots_dir = templates.plots;
  if (status.ok() && !plots_dir_as_given) {
    status = OutputPath("plots", templates.plots, input, "", batch, &paths->plots_dir);
  }
  return status;
}

}  // namespace

Status ExpandInputs(const std::vector<std::string>& arguments, std::vector<std::string>* files) {
  for (const std::string& argument : arguments) {
    std::error_code error;
    if (argument == "-" || !std::filesystem::is_directory(argument, error)) {
      files->push_back(argument);
      continue;
    }
    std::vector<std::string> found;
    for (const auto& entry : std::filesystem::directory_iterator(argument, error)) {
      if (entry.is_regular_file() && entry.path().extension() == ".csv") {
        found.push_back(entry.path().string());
      }
    }
    if (error) return Status::BadInput(argument + ": cannot list: " + error.message());
    if (found.empty()) return Status::BadInput(argument + ": no .csv files in this directory");
    std::sort(found.begin(), found.end());
    files->insert(files->end(), found.begin(), found.end());
  }
  return Status::Ok();
}

bool IsBatch(const std::vector<std::string>& arguments, const std::vector<std::string>& files) {
  std::error_code error;
  return files.size() > 1 || arguments.size() > 1 ||
         (arguments[0] != "-" && std::filesystem::is_directory(arguments[0], error));
}

Status CheckOutputTemplates(const OutputTemplates& templates, const std::string& first_input,
                            bool batch) {
  if (batch && templates.json == "-") {
    return Status::BadInput(
        "--json=- writes one file to stdout; with several "
        "input files give a directory or a path with {name}");
  }
  OutputPaths paths;
  return ResolveTemplates(templates, first_input, batch, &paths);
}

Status ResolveOutputPaths(const OutputTemplates& templates, const std::string& input,
                          const std::string& truth, bool batch, OutputPaths* paths) {
  const Status status = ResolveTemplates(templates, input, batch, paths);
  if (!status.ok()) return status;
  // Input files are never written: an output that names an input (by any path) is refused.
  for (const std::string* output :
       {&paths->json, &paths->header, &paths->report, &paths->ardupilot, &paths->px4}) {
    if (SameFile(*output, input) || (!truth.empty() && SameFile(*output, truth))) {
      return Status::BadInput(*output + " is an input file; inputs are never written");
    }
  }
  return Status::Ok();
}

}  // namespace ironfit
