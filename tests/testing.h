// The helpers every test file may need, defined once: files read and written whole, a
// temporary path per test, a shell command's exit status, and whether a tool is installed (a
// test that needs a missing tool is skipped on a developer's machine and fails in CI).
#ifndef IRONFIT_TESTS_TESTING_H_
#define IRONFIT_TESTS_TESTING_H_

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>

namespace ironfit {

// |a − b| in units of the spacing of doubles at b: how a function written to vectorise is held
// to the library's.
inline double UlpsApart(double a, double b) {
  const double ulp =
      std::nextafter(std::abs(b), std::numeric_limits<double>::infinity()) - std::abs(b);
  return std::abs(a - b) / ulp;
}

// The file's bytes, all of them ("" when it cannot be read: the caller's comparison fails).
inline std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// Writes the bytes as they are (binary: no newline translation); a file that cannot be written
// fails the test rather than leaving it to test a missing input.
inline void WriteFile(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
  out.close();
  EXPECT_FALSE(out.fail()) << "cannot write " << path;
}

// A path in the test's temporary directory named after the running test, so that tests run at
// once by ctest never share a file. Outside a test, just the name.
inline std::string TempPath(const std::string& name) {
  std::string test;
  if (const testing::TestInfo* info = testing::UnitTest::GetInstance()->current_test_info()) {
    test = std::string(info->test_suite_name()) + "." + info->name() + "_";
    for (char& c : test) {
      if (c == '/') c = '_';  // Parameterized tests are named Prefix/Suite.Test/Parameter.
    }
  }
  return testing::TempDir() + "/" + test + name;
}

// The exit status of `sh -c COMMAND`, or -1 when it was killed by a signal.
inline int RunShell(const std::string& command) {
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// Whether NAME is a command on PATH.
inline bool HaveCommand(const std::string& name) {
  return RunShell("command -v '" + name + "' > /dev/null 2>&1") == 0;
}

// Whether this build runs under AddressSanitizer (tests/sanitize.sh): a few bounded loads are
// scaled down there, where each request costs several times as much and the point is the
// memory checks on every path, not the count.
#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool kUnderAddressSanitizer = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
inline constexpr bool kUnderAddressSanitizer = true;
#else
inline constexpr bool kUnderAddressSanitizer = false;
#endif
#else
inline constexpr bool kUnderAddressSanitizer = false;
#endif

// Whether the tests run in continuous integration: the variable CI set (CI services and .ci/run
// set CI=true), not empty and not "false" or "0".
inline bool InContinuousIntegration() {
  const char* ci = std::getenv("CI");
  return ci != nullptr && *ci != '\0' && std::strcmp(ci, "false") != 0 && std::strcmp(ci, "0") != 0;
}

}  // namespace ironfit

// A test that cannot run here, for want of a tool (REASON says which): skipped on a developer's
// machine, but failed in CI, which installs every such tool (.ci/run), so that a missing one is
// seen rather than silently skipped on every run. A macro because it returns from the test.
#define IRONFIT_SKIP_OR_FAIL_IN_CI(reason)                                         \
  do {                                                                             \
    if (::ironfit::InContinuousIntegration()) {                                    \
      FAIL() << (reason) << " (CI is set: CI must install it, not skip the test)"; \
    }                                                                              \
    GTEST_SKIP() << (reason);                                                      \
  } while (0)

#endif  // IRONFIT_TESTS_TESTING_H_
