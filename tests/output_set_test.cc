// One run's outputs belong together (issue 13, item 8): `ironfit fit`'s JSON, header, report,
// plots and autopilot files are all written to temporaries and renamed only once every one is
// complete (common/atomic_file.h OutputSet, pipeline/run_outputs.cc WriteRunOutputs). A run
// that fails between writing its temporaries and renaming them leaves the old set byte for
// byte and no temporary; a second --plots=DIR run replaces the first's plots in DIR itself.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "common/atomic_file.h"
#include "pipeline/calibration_run.h"
#include "pipeline/fit_parameters.h"
#include "pipeline/output_paths.h"
#include "pipeline/run_outputs.h"
#include "solver/synthetic.h"
#include "tests/cli_run.h"
#include "tests/testing.h"

namespace ironfit {
namespace {

namespace fs = std::filesystem;

std::string FreshDirectory(const std::string& name) {
  const std::string dir = TempPath(name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// Synthetic µT samples as CSV, one IMU per options entry (an "imu" column when several).
std::string SamplesCsv(const std::vector<SyntheticOptions>& imus) {
  std::string csv = imus.size() > 1 ? "x,y,z,imu\n" : "x,y,z\n";
  for (std::size_t k = 0; k < imus.size(); ++k) {
    for (const Eigen::Vector3d& s : MakeSyntheticSamples(imus[k]).field_ut) {
      csv += std::to_string(s.x()) + "," + std::to_string(s.y()) + "," + std::to_string(s.z());
      csv += imus.size() > 1 ? "," + std::to_string(k) + "\n" : "\n";
    }
  }
  return csv;
}

SyntheticOptions Recording(uint64_t seed, const Eigen::Vector3d& offset_ut) {
  SyntheticOptions options;
  options.seed = seed;
  options.offset_ut = offset_ut;
  return options;
}

// `csv` written to `dir` and calibrated as `ironfit fit` does (generic µT input).
CalibrationRun Calibrated(const std::string& dir, const std::string& name, const std::string& csv) {
  const std::string file = dir + "/" + name + ".csv";
  WriteFile(file, csv);
  FitSettings settings;
  EXPECT_TRUE(MakeFitSettings(FitParameters(), QualityGates(), &settings).ok());
  CalibrationRun run;
  const Status status = ReadAndCalibrateFile(file, settings, RunProgress(), &run);
  EXPECT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(run.outcome, Outcome::kCalibrated) << name;
  return run;
}

// Every file under `dir` (recursively) with its bytes, inputs left out.
std::map<std::string, std::string> Contents(const std::string& dir) {
  std::map<std::string, std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (entry.is_regular_file() && entry.path().extension() != ".csv") {
      files[fs::relative(entry.path(), dir).string()] = Slurp(entry.path().string());
    }
  }
  return files;
}

std::vector<std::string> Temporaries(const std::string& dir) {
  std::vector<std::string> found;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (entry.path().filename().string().find(".tmp.") != std::string::npos) {
      found.push_back(entry.path().string());
    }
  }
  return found;
}

// Every output of a run, in `dir/out`.
OutputPaths EveryOutput(const std::string& dir) {
  const std::string out = dir + "/out";
  fs::create_directories(out);
  OutputPaths paths;
  paths.json = out + "/cal.json";
  paths.header = out + "/cal.h";
  paths.report = out + "/report.html";
  paths.plots_dir = out + "/plots";
  paths.ardupilot = out + "/cal.parm";
  paths.px4 = out + "/cal.params";
  return paths;
}

// Restores the hook however the test ends.
struct CommitHookGuard {
  explicit CommitHookGuard(std::function<Status()> hook) {
    SetOutputCommitHookForTesting(std::move(hook));
  }
  ~CommitHookGuard() { SetOutputCommitHookForTesting(nullptr); }
};

TEST(OutputSetTest, AFailureBetweenTemporariesAndRenamesKeepsTheOldSet) {
  const std::string dir = FreshDirectory("set");
  const OutputPaths paths = EveryOutput(dir);
  const CalibrationRun old_run =
      Calibrated(dir, "old", SamplesCsv({Recording(1, Eigen::Vector3d(25, -40, 12))}));
  ASSERT_TRUE(WriteRunOutputs(old_run, paths, "2026-12-15 10:00:00 UTC").ok());
  const std::map<std::string, std::string> old_set = Contents(dir);
  // json, header, report, parm, params and the five plots of one IMU.
  ASSERT_EQ(old_set.size(), 10u);

  const CalibrationRun new_run =
      Calibrated(dir, "new", SamplesCsv({Recording(2, Eigen::Vector3d(-30, 10, 45))}));
  int hook_calls = 0;
  {
    const CommitHookGuard guard([&hook_calls] {
      ++hook_calls;
      // Every temporary is written by now: the injected failure comes after all of them.
      return Status::BadInput("injected failure before the renames");
    });
    const Status failed = WriteRunOutputs(new_run, paths, "2026-12-15 11:00:00 UTC");
    EXPECT_EQ(failed.message(), "injected failure before the renames");
  }
  EXPECT_EQ(hook_calls, 1);
  EXPECT_EQ(Contents(dir), old_set) << "an output was replaced before the set was committed";
  EXPECT_TRUE(Temporaries(dir).empty()) << Temporaries(dir)[0];

  // A real failure while staging (the PX4 file's directory is missing), after the others were
  // written to temporaries: the same.
  OutputPaths missing_dir = paths;
  missing_dir.px4 = dir + "/no_such_dir/cal.params";
  EXPECT_FALSE(WriteRunOutputs(new_run, missing_dir, "2026-12-15 11:00:00 UTC").ok());
  EXPECT_EQ(Contents(dir), old_set);
  EXPECT_TRUE(Temporaries(dir).empty());

  // Without a failure the new run replaces every file of the set, so the checks above could
  // see a replaced one.
  ASSERT_TRUE(WriteRunOutputs(new_run, paths, "2026-12-15 11:00:00 UTC").ok());
  const std::map<std::string, std::string> new_set = Contents(dir);
  ASSERT_EQ(new_set.size(), old_set.size());
  for (const auto& [name, bytes] : old_set) {
    ASSERT_TRUE(new_set.count(name)) << name;
    EXPECT_NE(new_set.at(name), bytes) << name << " was not replaced";
  }
  EXPECT_TRUE(Temporaries(dir).empty());
}

TEST(OutputSetTest, CommitRenamesInStagingOrderAndRemovesWhatItWasAsked) {
  const std::string dir = FreshDirectory("order");
  WriteFile(dir + "/stale.svg", "old");
  WriteFile(dir + "/b.txt", "old b");
  OutputSet set;
  ASSERT_TRUE(set.Stage(dir + "/a.txt", "new a").ok());
  set.RemoveAtCommit(dir + "/stale.svg");
  ASSERT_TRUE(set.Stage(dir + "/b.txt", "new b").ok());
  // Staged, nothing is replaced yet: only temporaries beside the targets.
  EXPECT_FALSE(fs::exists(dir + "/a.txt"));
  EXPECT_EQ(Slurp(dir + "/b.txt"), "old b");
  EXPECT_EQ(Temporaries(dir).size(), 2u);
  ASSERT_TRUE(set.Commit().ok());
  EXPECT_EQ(Slurp(dir + "/a.txt"), "new a");
  EXPECT_EQ(Slurp(dir + "/b.txt"), "new b");
  EXPECT_FALSE(fs::exists(dir + "/stale.svg"));
  EXPECT_TRUE(Temporaries(dir).empty());

  // A set dropped without Commit leaves the targets and no temporary.
  {
    OutputSet dropped;
    ASSERT_TRUE(dropped.Stage(dir + "/a.txt", "dropped").ok());
  }
  EXPECT_EQ(Slurp(dir + "/a.txt"), "new a");
  EXPECT_TRUE(Temporaries(dir).empty());
  // A directory is refused when staged, and a set with a refused file replaces none of the
  // others at Commit.
  OutputSet refused;
  ASSERT_TRUE(refused.Stage(dir + "/a.txt", "after a refusal").ok());
  const Status status = refused.Stage(dir, "x");
  EXPECT_NE(status.message().find(dir + ": cannot write"), std::string::npos) << status.message();
  EXPECT_EQ(refused.Commit().message(), status.message());
  EXPECT_EQ(Slurp(dir + "/a.txt"), "new a");
  EXPECT_TRUE(Temporaries(dir).empty());
}

TEST(OutputSetTest, ASecondPlotsRunReplacesTheFirstRunsPlotsInDir) {
  const std::string dir = FreshDirectory("plots");
  const std::string plots = dir + "/plots";
  WriteFile(dir + "/two.csv", SamplesCsv({Recording(1, Eigen::Vector3d(25, -40, 12)),
                                          Recording(2, Eigen::Vector3d(-30, 10, 45))}));
  WriteFile(dir + "/one.csv", SamplesCsv({Recording(3, Eigen::Vector3d(5, 5, -20))}));
  const CliRun first =
      RunIronfit("fit --imu_column=imu --plots=" + plots + " " + dir + "/two.csv", "plots_first");
  ASSERT_EQ(first.exit_status, 0) << first.err;
  ASSERT_TRUE(fs::exists(plots + "/imu1_fit.svg"));
  const std::string first_fit = Slurp(plots + "/imu0_fit.svg");
  WriteFile(plots + "/notes.txt", "the user's own file");

  const CliRun second = RunIronfit("fit --plots=" + plots + " " + dir + "/one.csv", "plots_second");
  ASSERT_EQ(second.exit_status, 0) << second.err;
  // The same run into a fresh directory: what DIR must now hold.
  const CliRun fresh =
      RunIronfit("fit --plots=" + dir + "/fresh " + dir + "/one.csv", "plots_fresh");
  ASSERT_EQ(fresh.exit_status, 0) << fresh.err;
  std::map<std::string, std::string> expected = Contents(dir + "/fresh");
  ASSERT_EQ(expected.size(), 5u);
  expected["notes.txt"] = "the user's own file";
  EXPECT_EQ(Contents(plots), expected) << "not one IMU's plots of the second run and notes.txt";
  EXPECT_NE(Slurp(plots + "/imu0_fit.svg"), first_fit);
  EXPECT_FALSE(fs::exists(plots + "/one")) << "the second run wrote into DIR/NAME";
}

}  // namespace
}  // namespace ironfit
