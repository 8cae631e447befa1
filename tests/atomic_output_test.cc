// Nothing lost, nothing half-written: an `ironfit apply` killed while it writes a large output
// leaves the old file as it was (or the complete new one), and no temporary file once it could
// clean up; a file-size limit (what a full disk looks like to write()) is an exit 2 with the
// old file intact. common/atomic_file.h says how.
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

#include "tests/testing.h"

namespace ironfit {
namespace {

// A fresh directory per test, so that leftover temporary files are ours to count.
std::string Directory(const std::string& name) {
  const std::string dir = TempPath("atomic_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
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
  EXPECT_EQ(RunShell(binary + " synth --sensor=ak8963 --samples=250000 --output=" + b.samples +
                     " >/dev/null"),
            0);
  EXPECT_EQ(RunShell(binary + " fit --sensor=ak8963 --json=" + b.calibration + " " + b.samples +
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

// One run of the big apply ended by a signal: after a delay, or as soon as its temporary file
// appears (the write has begun). A kill on a timer alone mostly lands before the output is
// written (the apply computes for most of its run), so it would prove nothing about the write.
struct KilledRun {
  bool killed = false;           // Ended by the signal.
  bool done = false;             // Finished with exit status 0 before the signal.
  bool writing_at_kill = false;  // A temporary file was there just before the signal.
  std::string content;           // The output afterwards.
  std::vector<std::string> temps_left;
};

KilledRun RunAndKill(const BigApply& b, int signal_number, double delay_seconds,
                     bool at_first_temporary_file) {
  KilledRun run;
  const pid_t pid = Spawn(b.command);
  EXPECT_GT(pid, 0);
  if (pid <= 0) return run;
  int status = 0;
  bool reaped = false;
  if (at_first_temporary_file) {
    // Polled, not waited for: the write of 15 MB and its fsync last far longer than one look.
    const auto give_up =
        std::chrono::steady_clock::now() + std::chrono::duration<double>(10 * b.seconds + 10);
    while (TempFiles(b.dir).empty() && std::chrono::steady_clock::now() < give_up) {
      if (waitpid(pid, &status, WNOHANG) == pid) {
        reaped = true;
        break;
      }
    }
  } else {
    std::this_thread::sleep_for(std::chrono::duration<double>(delay_seconds));
  }
  if (!reaped) {
    run.writing_at_kill = !TempFiles(b.dir).empty();
    kill(pid, signal_number);
    waitpid(pid, &status, 0);
  }
  run.killed = WIFSIGNALED(status) && WTERMSIG(status) == signal_number;
  run.done = WIFEXITED(status) && WEXITSTATUS(status) == 0;
  run.content = Slurp(b.output);
  run.temps_left = TempFiles(b.dir);
  return run;
}

TEST(AtomicOutputTest, AKilledRunLeavesTheOldFileOrTheNewOneWhole) {
  const BigApply b = MakeBigApply("kill");
  const std::string old_content = "the calibrated samples of yesterday\n";
  // Kills that provably landed during the write, with the old file kept: SIGKILL ones that left
  // their temporary file behind, and SIGTERM/SIGINT ones made while a temporary file was there
  // (which the clean-up must then have removed).
  int caught_writing_killed = 0, caught_writing_cleaned = 0, finished = 0;
  for (const int signal_number : {SIGTERM, SIGINT, SIGKILL}) {
    // Six kills spread over the run, then three at the first sight of the temporary file.
    for (int step = 1; step <= 9; ++step) {
      std::ofstream(b.output, std::ios::trunc) << old_content;
      const KilledRun run = RunAndKill(b, signal_number, b.seconds * step / 7.0, step > 6);
      const std::string which =
          "signal " + std::to_string(signal_number) + " step " + std::to_string(step);
      ASSERT_TRUE(run.killed || run.done) << which;
      if (run.content == b.reference) ++finished;
      EXPECT_TRUE(run.content == old_content || run.content == b.reference)
          << which << ": " << run.content.size()
          << " bytes, neither the old file nor the complete new one";
      const bool old_kept = run.killed && run.content == old_content;
      if (signal_number == SIGKILL) {
        if (old_kept && !run.temps_left.empty()) ++caught_writing_killed;  // No clean-up.
      } else {
        if (old_kept && run.writing_at_kill) ++caught_writing_cleaned;
        EXPECT_TRUE(run.temps_left.empty()) << which << " left " << run.temps_left[0];
      }
      // Removed, so that the next run's look for its own temporary file is not fooled.
      for (const std::string& temp : run.temps_left) std::filesystem::remove(temp);
    }
  }
  EXPECT_GT(caught_writing_killed, 0)
      << "no SIGKILL landed while the output was written: the test proves nothing about it";
  EXPECT_GT(caught_writing_cleaned, 0)
      << "no SIGTERM or SIGINT landed while the output was written: the clean-up is untested";
  RecordProperty("sigkill_runs_caught_writing", caught_writing_killed);
  RecordProperty("sigterm_sigint_runs_caught_writing", caught_writing_cleaned);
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
  EXPECT_EQ(RunShell("sh -c \"" + command + "\" 2>" + err), 2);
  EXPECT_NE(Slurp(err).find(b.output + ": cannot write: File too large"), std::string::npos)
      << Slurp(err);
  EXPECT_EQ(Slurp(b.output), old_content);
  EXPECT_TRUE(TempFiles(b.dir).empty());
}

}  // namespace
}  // namespace ironfit
