// Nothing lost, nothing half-written: an `ironfit apply` killed while it writes a large output
// leaves the old file as it was (or the complete new one), and no temporary file once it could
// clean up; a file-size limit (what a full disk looks like to write()) is an exit 2 with the
// old file intact. io/atomic_file.h says how.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

#include "tests/cli_run.h"

namespace ironfit {
namespace {

// A fresh directory per test, so that leftover temporary files are ours to count.
std::string Directory(const std::string& name) {
  const std::string dir = testing::TempDir() + "/atomic_" + name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

int Shell(const std::string& command) {
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

pid_t Spawn(const std::vector<std::string>& arguments) {
  std::vector<char*> argv;
  for (const std::string& a : arguments) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = -1;
  const int error = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return error == 0 ? pid : -1;
}

std::vector<std::string> TempFiles(const std::string& dir) {
  std::vector<std::string> found;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().filename().string().find(".tmp.") != std::string::npos) {
      found.push_back(entry.path().string());
    }
  }
  return found;
}

struct BigApply {
  std::string dir, samples, calibration, output, reference;
  std::vector<std::string> command;
  double seconds = 0.0;  // One uninterrupted run.
};

// 250,000 AK8963 rows: `apply` writes about 15 MB, which takes long enough to be caught.
BigApply MakeBigApply(const std::string& name) {
  BigApply b;
  b.dir = Directory(name);
  b.samples = b.dir + "/samples.csv";
  b.calibration = b.dir + "/cal.json";
  b.output = b.dir + "/calibrated.csv";
  const std::string binary = IRONFIT_BINARY;
  EXPECT_EQ(Shell(binary + " synth --sensor=ak8963 --samples=250000 --output=" + b.samples +
                  " >/dev/null"),
            0);
  EXPECT_EQ(Shell(binary + " fit --sensor=ak8963 --json=" + b.calibration + " " + b.samples +
                  " >/dev/null"),
            0);
  b.command = {binary, "apply", "--calibration=" + b.calibration, "--output=" + b.output,
               b.samples};
  const auto start = std::chrono::steady_clock::now();
  const pid_t pid = Spawn(b.command);
  int status = 0;
  waitpid(pid, &status, 0);
  b.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  b.reference = Slurp(b.output);
  EXPECT_GT(b.reference.size(), 5000000u);
  return b;
}

TEST(AtomicOutputTest, AKilledRunLeavesTheOldFileOrTheNewOneWhole) {
  const BigApply b = MakeBigApply("kill");
  const std::string old_content = "the calibrated samples of yesterday\n";
  int interrupted = 0, finished = 0;
  for (const int signal_number : {SIGTERM, SIGINT, SIGKILL}) {
    for (int step = 1; step <= 6; ++step) {
      std::ofstream(b.output, std::ios::trunc) << old_content;
      const pid_t pid = Spawn(b.command);
      ASSERT_GT(pid, 0);
      std::this_thread::sleep_for(std::chrono::duration<double>(b.seconds * step / 7.0));
      kill(pid, signal_number);
      int status = 0;
      waitpid(pid, &status, 0);
      const bool killed = WIFSIGNALED(status) && WTERMSIG(status) == signal_number;
      const bool done = WIFEXITED(status) && WEXITSTATUS(status) == 0;
      ASSERT_TRUE(killed || done) << "signal " << signal_number << " step " << step;
      const std::string content = Slurp(b.output);
      if (killed && content == old_content) ++interrupted;
      if (content == b.reference) ++finished;
      EXPECT_TRUE(content == old_content || content == b.reference)
          << "signal " << signal_number << " step " << step << ": " << content.size()
          << " bytes, neither the old file nor the complete new one";
      const std::vector<std::string> temps = TempFiles(b.dir);
      if (signal_number == SIGKILL) {
        for (const std::string& temp : temps) std::filesystem::remove(temp);  // Cannot clean up.
      } else {
        EXPECT_TRUE(temps.empty()) << "signal " << signal_number << " left " << temps[0];
      }
    }
  }
  EXPECT_GT(interrupted, 0) << "no run was caught while writing: the test proves nothing";
  RecordProperty("interrupted_runs", interrupted);
  RecordProperty("finished_runs", finished);
}

// A file-size limit makes write() fail as a full disk does: exit 2 naming the output, the old
// file intact, no temporary file.
TEST(AtomicOutputTest, AFullDiskIsAnErrorAndTheOldFileStays) {
  const BigApply b = MakeBigApply("full");
  const std::string old_content = "the good file\n";
  std::ofstream(b.output, std::ios::trunc) << old_content;
  std::string command = "ulimit -f 2048; exec";
  for (const std::string& a : b.command) command += " '" + a + "'";
  const std::string err = b.dir + "/stderr.txt";
  EXPECT_EQ(Shell("sh -c \"" + command + "\" 2>" + err), 2);
  EXPECT_NE(Slurp(err).find(b.output + ": cannot write: File too large"), std::string::npos)
      << Slurp(err);
  EXPECT_EQ(Slurp(b.output), old_content);
  EXPECT_TRUE(TempFiles(b.dir).empty());
}

}  // namespace
}  // namespace ironfit
