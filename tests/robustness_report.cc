// The robustness table of docs/method.md (issue 12, item 2): each bundled recording and a
// synthetic sphere with 0.5 %, 2 % and 5 % of its rows replaced by each kind of gross value
// (tests/gross_values.h), fitted again and compared with its clean fit. Not a test:
// tests/robust_start_test.cc asserts a subset; this prints them all.
//
//   build/tests/robustness_report [PATH:NAME:COUNTS_PER_VALUE:UT_PER_COUNT ...]
//
// Each argument adds a recording (e.g. one that may not be bundled, for a measurement), with
// an extra row of 30 sentinel rows.
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "tests/gross_values.h"

namespace {

using ironfit::Recording;

// "PATH:NAME:COUNTS_PER_VALUE:UT_PER_COUNT", split from the right so that PATH may hold ':'.
bool ParseExtra(const std::string& text, Recording* recording) {
  std::vector<std::string> parts;
  std::string rest = text;
  for (int i = 0; i < 3; ++i) {
    const std::size_t colon = rest.rfind(':');
    if (colon == std::string::npos) return false;
    parts.insert(parts.begin(), rest.substr(colon + 1));
    rest = rest.substr(0, colon);
  }
  return ironfit::LoadRecording(rest, parts[0], std::atof(parts[1].c_str()),
                                std::atof(parts[2].c_str()), recording);
}

void PrintRow(const Recording& recording, const ironfit::ImuCalibration& clean,
              ironfit::GrossKind kind, double fraction, const char* share, int* failures) {
  const ironfit::RobustnessResult r = MeasureRobustness(recording, clean, kind, fraction, 12);
  std::printf("%-30s %-15s %6s %9.2f %8zu %9zu %6zu %6zu  %s %s\n", recording.name.c_str(),
              ironfit::GrossKindName(kind), share, r.max_z, r.injected, r.separable, r.truth,
              r.found, r.pass ? "pass" : "FAIL", r.fit_ok ? "" : r.message.c_str());
  *failures += !r.pass;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace ironfit;
  const std::string datasets = std::string(IRONFIT_SOURCE_DIR) + "/datasets/";
  std::vector<Recording> recordings(5);
  recordings[0] = SyntheticRecording(1);
  // Counts per file value and µT per count: datasets/README.md and each SOURCE.txt.
  bool loaded =
      LoadRecording(datasets + "wwr-magcal/samples.csv", "wwr-magcal", 1.0, 0.15, &recordings[1]) &&
      LoadRecording(datasets + "ckexplorer-lsm9ds1/samples.csv", "ckexplorer-lsm9ds1",
                    1.0 / 0.00014, 0.014, &recordings[2]) &&
      LoadRecording(datasets + "tomisuarez-qmc5883l/samples.csv", "tomisuarez-qmc5883l", 1.0,
                    1.0 / 30, &recordings[3]) &&
      LoadRecording(datasets + "tomisuarez-qmc5883l-filtered/samples.csv",
                    "tomisuarez-qmc5883l-filtered", 1.0, 1.0 / 30, &recordings[4]);
  const std::size_t bundled = recordings.size();
  for (int i = 1; i < argc && loaded; ++i) {
    recordings.emplace_back();
    loaded = ParseExtra(argv[i], &recordings.back());
  }
  if (!loaded) return 2;
  std::printf("%-30s %-15s %6s %9s %8s %9s %6s %6s\n", "recording", "kind", "rows", "max|Δ|/σ",
              "injected", "separable", "truth", "found");
  int failures = 0;
  for (std::size_t r = 0; r < recordings.size(); ++r) {
    const Recording& recording = recordings[r];
    const ImuCalibration clean = CalibrateClean(recording.FieldUt());
    if (!clean.fit_ok) {
      std::printf("%s: no clean fit: %s\n", recording.name.c_str(), clean.status.message().c_str());
      return 1;
    }
    std::printf("%s: clean fit rms %.3f %%, %zu outliers\n", recording.name.c_str(),
                clean.fit_residuals.rms_percent, clean.fit.outliers);
    for (GrossKind kind : kGrossKinds) {
      for (const auto& [fraction, share] :
           {std::pair(0.005, "0.5 %"), std::pair(0.02, "2 %"), std::pair(0.05, "5 %")}) {
        PrintRow(recording, clean, kind, fraction, share, &failures);
      }
    }
    if (r >= bundled) {
      PrintRow(recording, clean, GrossKind::kSentinel, 30.0 / recording.values.size(), "30",
               &failures);
    }
  }
  std::printf("%d of the rows fail\n", failures);
  return failures == 0 ? 0 : 1;
}
