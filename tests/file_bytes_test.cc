// A samples file that changes while it is read (io/file_bytes.h): refused with a message, never
// read half-old half-new and never a signal; pipes and standard input still read as streams.
#include "io/file_bytes.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "io/samples_reader.h"
#include "io/sigbus_guard.h"
#include "tests/cli_run.h"
#include "tests/testing.h"

namespace ironfit {
namespace {

// What the hook does to the file between ReadWholeFile's size and its read: a logger's write
// landing at that moment, made deterministic.
enum class Change { kNone, kTruncate, kAppend, kTouch };
Change change = Change::kNone;

void ChangeFile(const std::string& path) {
  switch (change) {
    case Change::kNone:
      break;
    case Change::kTruncate:
      ASSERT_EQ(truncate(path.c_str(), 10), 0);
      break;
    case Change::kAppend: {
      FILE* file = std::fopen(path.c_str(), "ab");
      ASSERT_NE(file, nullptr);
      std::fputs("7,8,9\n", file);
      std::fclose(file);
      break;
    }
    case Change::kTouch: {
      // The same size, another modification time: rewritten in place.
      const struct timespec times[2] = {{0, UTIME_OMIT}, {12345, 678}};
      ASSERT_EQ(utimensat(AT_FDCWD, path.c_str(), times, 0), 0);
      break;
    }
  }
}

class FileBytesTest : public ::testing::Test {
 protected:
  void SetUp() override { SetReadWholeFileHookForTesting(&ChangeFile); }
  void TearDown() override {
    SetReadWholeFileHookForTesting(nullptr);
    change = Change::kNone;
  }
  std::string ReadWith(Change what, Status* status) {
    const std::string path = TempPath("samples.csv");
    WriteFile(path, "x,y,z\n1,2,3\n4,5,6\n");
    change = what;
    std::string bytes;
    bool is_regular = false;
    *status = ReadWholeFile(path, &bytes, &is_regular);
    EXPECT_TRUE(is_regular);
    return bytes;
  }
};

TEST_F(FileBytesTest, AFileThatShrinksGrowsOrChangesWhileReadIsRefused) {
  Status status;
  EXPECT_EQ(ReadWith(Change::kNone, &status), "x,y,z\n1,2,3\n4,5,6\n");
  EXPECT_TRUE(status.ok()) << status.message();
  for (const auto& [what, word] : {std::pair<Change, std::string>{Change::kTruncate, "shrank"},
                                   {Change::kAppend, "grew"},
                                   {Change::kTouch, "changed"}}) {
    ReadWith(what, &status);
    EXPECT_EQ(status.code(), Status::Code::kBadInput) << word;
    EXPECT_NE(status.message().find("samples.csv: the file " + word +
                                    " while it was read (is a logger still writing it?)"),
              std::string::npos)
        << status.message();
  }
}

// Truncated to 10 bytes between the size and the mapping, a file of three pages: its second and
// third pages are past the end, and touching them is a SIGBUS that the guard (io/sigbus_guard.h)
// turns into zeros. Without the guard this test dies of the signal.
TEST_F(FileBytesTest, PagesPastATruncatedEndReadAsZerosAndTheFileIsRefused) {
  const std::string path = TempPath("pages.csv");
  const std::size_t size = 3 * static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
  WriteFile(path, std::string(size, '7'));
  change = Change::kTruncate;
  FileBytes bytes;
  bool is_regular = false;
  ASSERT_TRUE(ReadWholeFile(path, &bytes, &is_regular).ok());
  ASSERT_EQ(bytes.view().size(), size);
  std::size_t zeros = 0;
  for (const char byte : bytes.view()) zeros += byte == '\0';
  EXPECT_GE(zeros, size - 10);
  const Status status = bytes.CheckUnchanged();
  EXPECT_NE(status.message().find("pages.csv: the file shrank while it was read"),
            std::string::npos)
      << status.message();
}

// With every guard slot taken (64 files read at once), the file is read by a copy instead, and
// still checked.
TEST_F(FileBytesTest, WithNoGuardSlotLeftTheFileIsCopiedAndStillChecked) {
  std::vector<int> taken;
  static const char kSomewhere[1] = {0};
  for (int slot; (slot = RegisterGuardedMapping(kSomewhere, 1)) != kNoSlot;) taken.push_back(slot);
  Status status;
  EXPECT_EQ(ReadWith(Change::kNone, &status), "x,y,z\n1,2,3\n4,5,6\n");
  EXPECT_TRUE(status.ok()) << status.message();
  ReadWith(Change::kAppend, &status);
  EXPECT_NE(status.message().find("the file grew"), std::string::npos) << status.message();
  for (const int slot : taken) UnregisterGuardedMapping(slot);
  EXPECT_FALSE(taken.empty());
}

TEST_F(FileBytesTest, AFifoIsReadAsAStream) {
  const std::string fifo = TempPath("samples.fifo");
  std::remove(fifo.c_str());
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  // A writer that opens the FIFO only once the reader has: open blocks until both ends are.
  std::thread writer([&fifo] {
    FILE* file = std::fopen(fifo.c_str(), "wb");
    ASSERT_NE(file, nullptr);
    std::fputs("x,y,z\n1,2,3\n4,5,6\n", file);
    std::fclose(file);
  });
  SampleTable table;
  const Status status = ReadSamplesFile(fifo, {}, &table);
  writer.join();
  EXPECT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(table.values.size(), 2u);
  std::remove(fifo.c_str());
}

TEST(FileBytesCliTest, StandardInputStillReads) {
  const std::string path =
      std::string(IRONFIT_SOURCE_DIR) + "/datasets/ckexplorer-lsm9ds1/samples.csv";
  // The recording is in gauss: 100 µT per value.
  const int status = RunShell(std::string(IRONFIT_BINARY) + " fit --input_scale=100 - <" + path +
                              " >" + TempPath("stdin_out.txt") + " 2>&1");
  EXPECT_EQ(status, 0) << Slurp(TempPath("stdin_out.txt"));
}

// The SIGBUS of a mapped file: a large file truncated by another process while `ironfit fit`
// reads it. Where the truncation lands is up to the scheduler: before the read (a short file,
// read whole), during it (refused) or after (the samples read whole); in no case a signal.
TEST(FileBytesCliTest, AFileTruncatedDuringFitNeverKillsIt) {
  const std::string path = TempPath("large.csv");
  // Points spread over a sphere of 30 µT (a spiral at the golden angle): a file fit calibrates.
  std::string text = "x,y,z\n";
  text.reserve(40u << 20);
  const int rows = 800000;
  for (int i = 0; i < rows; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / rows, r = std::sqrt(1.0 - z * z);
    const double phi = 2.39996322972865332 * i;
    text += std::to_string(30 * r * std::cos(phi)) + "," + std::to_string(30 * r * std::sin(phi)) +
            "," + std::to_string(30 * z) + "\n";
  }
  for (int attempt = 0; attempt < 3; ++attempt) {
    WriteFile(path, text);
    // Truncated again and again, from 2 ms after the start, while fit runs.
    const std::string command = "(" + std::string(IRONFIT_BINARY) + " fit " + path +
                                " >/dev/null 2>" + TempPath("fit_err.txt") + "; echo $? >" +
                                TempPath("fit_status.txt") + ") & pid=$!; sleep 0.00" +
                                std::to_string(2 + attempt) + "; for i in 1 2 3 4 5 6 7 8; do " +
                                "truncate -s -4M " + path + "; done; wait $pid";
    RunShell(command);
    const int exit_status = std::stoi(Slurp(TempPath("fit_status.txt")));
    const std::string err = Slurp(TempPath("fit_err.txt"));
    // 128 + N is the shell's status of a process killed by signal N (SIGBUS: 135).
    EXPECT_TRUE(exit_status == 0 || exit_status == 1 || exit_status == 2)
        << "exit " << exit_status << ": " << err;
    if (exit_status == 2) {
      EXPECT_NE(err.find("large.csv"), std::string::npos) << err;
    }
  }
}

}  // namespace
}  // namespace ironfit
