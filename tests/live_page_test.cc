// The live page end to end: a real `ironfit live` run reads the simulated board
// (tests/live_device.h) on a pseudo-terminal and serves its page, which headless Chromium
// (tests/devtools_browser.h) draws as the sphere fills; the DOM shows the run's numbers and
// /snapshot agrees with them. IRONFIT_LIVE_PAGE_PNG=PATH writes the page's picture to PATH:
// docs/live-page.png is made so, by this test only (tests/live_http_test.cc draws a hand-made
// snapshot and writes no picture to docs/).
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "tests/devtools_browser.h"
#include "tests/live_device.h"
#include "tests/testing.h"

// Last: see service/calibration_service.h.
#include <httplib.h>

namespace ironfit {
namespace {

using std::chrono::milliseconds;
using std::chrono::steady_clock;

// A shell command run in the background: the test reads its files while it runs, then waits
// for its exit status (bounded). A run left behind by a failed assertion is ended by SIGTERM,
// which `timeout` passes on to its command.
class BackgroundRun {
 public:
  explicit BackgroundRun(const std::string& command) {
    std::vector<std::string> args = {"/bin/sh", "-c", "exec " + command};
    std::vector<char*> argv;
    for (std::string& arg : args) argv.push_back(arg.data());
    argv.push_back(nullptr);
    if (posix_spawn(&pid_, "/bin/sh", nullptr, nullptr, argv.data(), environ) != 0) pid_ = -1;
  }
  ~BackgroundRun() {
    if (pid_ > 0 && kill(pid_, SIGTERM) == 0) waitpid(pid_, nullptr, 0);
  }
  bool started() const { return pid_ > 0 || ended_; }
  // Whether the command still runs (when it ended, its status is kept for Wait).
  bool Running() {
    int status = 0;
    if (pid_ <= 0 || waitpid(pid_, &status, WNOHANG) != pid_) return pid_ > 0;
    pid_ = -1;
    ended_ = true;
    exit_status_ = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return false;
  }
  // The exit status once the command ended within TIME; -1 when it did not end or a signal
  // ended it.
  int Wait(milliseconds time) {
    const auto deadline = steady_clock::now() + time;
    while (Running() && steady_clock::now() < deadline) {
      std::this_thread::sleep_for(milliseconds(50));
    }
    return ended_ ? exit_status_ : -1;
  }

 private:
  pid_t pid_ = -1;
  bool ended_ = false;
  int exit_status_ = -1;
};

// The port of "ironfit live: the live page is on http://127.0.0.1:PORT/" once RUN wrote it to
// the file ERR, waiting up to TIME; 0 when it did not (at once when RUN ended without it).
int WaitForPagePort(BackgroundRun* run, const std::string& err, milliseconds time) {
  const std::regex announced(R"(the live page is on http://127\.0\.0\.1:(\d+)/)");
  const auto deadline = steady_clock::now() + time;
  while (steady_clock::now() < deadline) {
    const std::string text = Slurp(err);
    std::smatch match;
    if (std::regex_search(text, match, announced)) return std::stoi(match[1]);
    if (!run->Running()) return 0;
    std::this_thread::sleep_for(milliseconds(100));
  }
  return 0;
}

// The number in the element with id ID ("<... id="ID">123<"), or -1.
long NumberWithId(const std::string& dom, const std::string& id) {
  std::smatch match;
  if (!std::regex_search(dom, match, std::regex("id=\"" + id + "\">(\\d+)<"))) return -1;
  return std::stol(match[1]);
}

// The data-points of every canvas, in the order of the page.
std::vector<long> CanvasPoints(const std::string& dom) {
  std::vector<long> points;
  const std::regex canvas(R"re(<canvas[^>]*data-points="(\d+)")re");
  for (auto it = std::sregex_iterator(dom.begin(), dom.end(), canvas); it != std::sregex_iterator();
       ++it) {
    points.push_back(std::stol((*it)[1]));
  }
  return points;
}

// The session's latest snapshot from GET /snapshot, or null when it does not answer (the run
// ended).
nlohmann::json GetSnapshot(int port) {
  httplib::Client client("127.0.0.1", port);
  client.set_connection_timeout(2, 0);
  client.set_read_timeout(2, 0);
  const auto response = client.Get("/snapshot");
  if (!response || response->status != 200) return nullptr;
  return nlohmann::json::parse(response->body, nullptr, /*allow_exceptions=*/false);
}

long SnapshotKept(const nlohmann::json& snapshot) {
  if (!snapshot.is_object() || !snapshot.contains("lines")) return -1;
  return snapshot["lines"].value("kept", -1L);
}

// The page's state word, read in one task of the page's script with, when it is "settling" or
// "done", the event stream closed: from then on the page keeps the snapshot it showed that
// state with, so that the DOM and the picture taken after are of that one snapshot.
constexpr const char* kStateThenFreeze =
    "(() => { const state = (document.getElementById('state') || {}).textContent || '';"
    " if (state === 'settling' || state === 'done') events.close(); return state; })()";

TEST(LivePageTest, ALiveRunDrawsTheBoardsSphereAsItFills) {
  const std::string browser = ChromiumOnPath();
  if (browser.empty()) IRONFIT_SKIP_OR_FAIL_IN_CI("no chromium on PATH (Debian: chromium)");
  LiveDeviceOptions options;
  std::string error;
  std::unique_ptr<LiveDevice> device = LiveDevice::Start(options, LiveDevice::Link::kPty, &error);
  ASSERT_NE(device, nullptr) << error;
  const std::string json = TempPath("live.json");
  const std::string out = TempPath("live_stdout.txt");
  const std::string err = TempPath("live_stderr.txt");
  // Bounded as tests/live_cli_test.cc bounds it: the board covers the sphere in about 30 s.
  BackgroundRun live("timeout -s INT 120 " + std::string(IRONFIT_BINARY) +
                     " live --port=" + device->address() + " --http=127.0.0.1:0 --json=" + json +
                     " >" + out + " 2>" + err + " </dev/null");
  ASSERT_TRUE(live.started());
  const int port = WaitForPagePort(&live, err, milliseconds(10000));
  ASSERT_GT(port, 0) << "exit status " << live.Wait(milliseconds(0)) << ": " << Slurp(err);

  const std::string profile = TempPath("chromium_profile");
  std::string state, dom, png;
  nlohmann::json before, after;  // /snapshot just before and after the page froze.
  {
    DevToolsBrowser chrome(browser, profile);
    ASSERT_TRUE(chrome.started()) << browser;
    const std::string session =
        chrome.OpenPage("http://127.0.0.1:" + std::to_string(port) + "/", 1200, 900);
    ASSERT_FALSE(session.empty()) << "the browser opened no page";
    // The tour takes about 30 s and the gates then hold for 2 s (--settle_s) before "done".
    const auto deadline = steady_clock::now() + milliseconds(40000);
    while (steady_clock::now() < deadline) {
      before = GetSnapshot(port);
      state = chrome.Evaluate(session, kStateThenFreeze);
      if (state == "settling" || state == "done" || state == "disconnected") break;
      std::this_thread::sleep_for(milliseconds(100));
    }
    after = GetSnapshot(port);
    dom = chrome.Evaluate(session, "document.documentElement.outerHTML");
    png = chrome.CaptureFullPage(session, 1200);
  }
  std::error_code ignored;  // A file left in the test's temporary directory harms nothing.
  std::filesystem::remove_all(profile, ignored);
  ASSERT_TRUE(state == "settling" || state == "done") << state << "\n" << Slurp(out);
  RecordProperty("page_state", state);

  // The counts, the gates and the three projections, as the page's script drew them.
  const long kept = NumberWithId(dom, "kept");
  EXPECT_GT(kept, 0) << dom.substr(0, 3000);
  EXPECT_NE(dom.find("<th>min_coverage</th>"), std::string::npos);
  const std::vector<long> points = CanvasPoints(dom);
  ASSERT_EQ(points.size(), 3u);
  for (const long drawn : points) EXPECT_GT(drawn, 0);

  // The session's own count: kept grows by at most one a sample line, 100 lines a second, and
  // a snapshot goes out every 0.2 s; the page may be one snapshot behind `before`, with one
  // more on its way, and is never ahead of `after` (null when the run had already ended).
  const long per_snapshot = static_cast<long>(options.rate_hz * 0.2);
  const long kept_before = SnapshotKept(before);
  ASSERT_GT(kept_before, 0) << before.dump();
  EXPECT_GE(kept, kept_before - 2 * per_snapshot);
  if (!after.is_null()) {
    EXPECT_LE(kept, SnapshotKept(after));
  }
  RecordProperty("kept_page", static_cast<int>(kept));
  RecordProperty("kept_snapshot_before", static_cast<int>(kept_before));

  EXPECT_EQ(png.substr(0, 8), "\x89PNG\r\n\x1a\n");
  if (const char* copy = std::getenv("IRONFIT_LIVE_PAGE_PNG")) WriteFile(copy, png);

  // The run ends by itself once the gates have held, with the outputs written.
  const int exit_status = live.Wait(milliseconds(60000));
  EXPECT_EQ(exit_status, 0) << Slurp(out) << Slurp(err);
  EXPECT_FALSE(nlohmann::json::parse(Slurp(json), nullptr, false).is_discarded()) << json;
}

}  // namespace
}  // namespace ironfit
