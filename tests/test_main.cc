// The test binary's main: each run gets a temporary directory of its own (TEST_TMPDIR, which
// testing::TempDir() returns), removed at the end. ctest runs every test as its own process,
// and tests write fixed names there (cli_run.h's captured output, the service's database), so
// a private directory per process is what lets `ctest -j` run them side by side.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <system_error>

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  // Under the directory the caller chose (TEST_TMPDIR, else TMPDIR, else /tmp: gtest's order).
  std::string pattern = testing::TempDir() + "ironfit-test.XXXXXX";
  if (mkdtemp(pattern.data()) == nullptr) {
    std::perror(("cannot make a temporary directory " + pattern).c_str());
    return 1;
  }
  setenv("TEST_TMPDIR", pattern.c_str(), /*overwrite=*/1);
  const int status = RUN_ALL_TESTS();
  std::error_code ignored;  // A directory left behind is no reason to fail the run.
  std::filesystem::remove_all(pattern, ignored);
  return status;
}
