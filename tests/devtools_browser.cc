// The browser lookup, base64 and the DevTools pipe of tests/devtools_browser.h.
#include "tests/devtools_browser.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <thread>
#include <vector>

#include "tests/testing.h"

namespace ironfit {

using std::chrono::milliseconds;
using std::chrono::steady_clock;

std::string ChromiumOnPath() {
  for (const char* name : {"chromium", "chromium-browser", "google-chrome"}) {
    if (HaveCommand(name)) return name;
  }
  return "";
}

// Base64 by hand: the screenshot is the only base64 the project reads, and no library of the
// build offers a decoder (httplib only encodes).
std::string FromBase64(const std::string& text) {
  std::string bytes;
  unsigned bits = 0;
  int count = 0;
  for (char c : text) {
    const char* alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    const char* at = c == '\0' ? nullptr : std::strchr(alphabet, c);
    if (at == nullptr) continue;  // '=' padding and line breaks.
    bits = (bits << 6) | static_cast<unsigned>(at - alphabet);
    count += 6;
    if (count >= 8) {
      count -= 8;
      bytes.push_back(static_cast<char>((bits >> count) & 0xFF));
    }
  }
  return bytes;
}

DevToolsBrowser::DevToolsBrowser(const std::string& browser, const std::string& profile) {
  signal(SIGPIPE, SIG_IGN);  // A browser that died makes a write fail, not end the tests.
  int to_browser[2], from_browser[2];
  if (pipe2(to_browser, O_CLOEXEC) != 0) return;
  if (pipe2(from_browser, O_CLOEXEC) != 0) return;
  // Copies above 9, so that the dup2 onto 3 and 4 never meets one of them.
  const int browser_in = fcntl(to_browser[0], F_DUPFD_CLOEXEC, 10);
  const int browser_out = fcntl(from_browser[1], F_DUPFD_CLOEXEC, 10);
  close(to_browser[0]);
  close(from_browser[1]);
  to_browser_ = to_browser[1];
  from_browser_ = from_browser[0];
  const std::string profile_flag = "--user-data-dir=" + profile;
  std::vector<std::string> args = {browser,
                                   "--headless",
                                   "--no-sandbox",
                                   "--disable-gpu",
                                   "--hide-scrollbars",
                                   "--remote-debugging-pipe",
                                   profile_flag,
                                   "--window-size=1200,900",
                                   "about:blank"};
  std::vector<char*> argv;
  for (std::string& arg : args) argv.push_back(arg.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, browser_in, 3);
  posix_spawn_file_actions_adddup2(&actions, browser_out, 4);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  if (posix_spawnp(&pid_, browser.c_str(), &actions, nullptr, argv.data(), environ) != 0) {
    pid_ = -1;
  }
  posix_spawn_file_actions_destroy(&actions);
  close(browser_in);
  close(browser_out);
}

DevToolsBrowser::~DevToolsBrowser() {
  if (pid_ > 0) {
    Call("Browser.close", nlohmann::json::object(), "", milliseconds(5000));
    // Its helper processes write the profile until it exits: wait for that (bounded), so
    // that the profile can be removed; then never leave it behind.
    const auto deadline = steady_clock::now() + milliseconds(5000);
    while (waitpid(pid_, nullptr, WNOHANG) == 0 && steady_clock::now() < deadline) {
      std::this_thread::sleep_for(milliseconds(20));
    }
    if (kill(pid_, SIGKILL) == 0) waitpid(pid_, nullptr, 0);
  }
  if (to_browser_ >= 0) close(to_browser_);
  if (from_browser_ >= 0) close(from_browser_);
}

nlohmann::json DevToolsBrowser::Call(const std::string& method, const nlohmann::json& params,
                                     const std::string& session, milliseconds time) {
  if (pid_ <= 0) return nullptr;
  const int id = next_id_++;
  nlohmann::json message = {{"id", id}, {"method", method}, {"params", params}};
  if (!session.empty()) message["sessionId"] = session;
  std::string bytes = message.dump();
  bytes.push_back('\0');
  if (write(to_browser_, bytes.data(), bytes.size()) != static_cast<ssize_t>(bytes.size())) {
    return nullptr;
  }
  const auto deadline = steady_clock::now() + time;
  while (true) {
    const std::size_t end = pending_.find('\0');
    if (end != std::string::npos) {
      const nlohmann::json answer = nlohmann::json::parse(pending_.substr(0, end), nullptr, false);
      pending_.erase(0, end + 1);
      // Events (no id) and answers to earlier calls are passed over.
      if (answer.is_object() && answer.value("id", -1) == id) {
        return answer.contains("result") ? answer["result"] : nlohmann::json();
      }
      continue;
    }
    const auto left = std::chrono::duration_cast<milliseconds>(deadline - steady_clock::now());
    pollfd readable = {from_browser_, POLLIN, 0};
    if (left.count() <= 0 || poll(&readable, 1, static_cast<int>(left.count())) <= 0) {
      return nullptr;
    }
    char buffer[65536];
    const ssize_t got = read(from_browser_, buffer, sizeof(buffer));
    if (got <= 0) return nullptr;
    pending_.append(buffer, static_cast<std::size_t>(got));
  }
}

std::string DevToolsBrowser::OpenPage(const std::string& url, int width, int height) {
  const nlohmann::json target = Call("Target.createTarget", {{"url", url}});
  if (!target.is_object() || !target.contains("targetId")) return "";
  const nlohmann::json attached =
      Call("Target.attachToTarget", {{"targetId", target["targetId"]}, {"flatten", true}});
  const std::string session = attached.is_object() ? attached.value("sessionId", "") : "";
  if (session.empty()) return "";
  Call("Emulation.setDeviceMetricsOverride",
       {{"width", width}, {"height", height}, {"deviceScaleFactor", 1}, {"mobile", false}},
       session);
  return session;
}

std::string DevToolsBrowser::Evaluate(const std::string& session, const std::string& expression) {
  const nlohmann::json result =
      Call("Runtime.evaluate", {{"expression", expression}, {"returnByValue", true}}, session);
  if (!result.is_object() || !result.contains("result")) return "";
  const nlohmann::json& value = result["result"];
  return value.contains("value") && value["value"].is_string() ? value["value"].get<std::string>()
                                                               : "";
}

std::string DevToolsBrowser::CaptureFullPage(const std::string& session, int width) {
  const nlohmann::json metrics = Call("Page.getLayoutMetrics", nlohmann::json::object(), session);
  const double height = metrics.is_object() && metrics.contains("cssContentSize")
                            ? metrics["cssContentSize"].value("height", 900.0)
                            : 900.0;
  const nlohmann::json shot =
      Call("Page.captureScreenshot",
           {{"format", "png"},
            {"captureBeyondViewport", true},
            {"clip", {{"x", 0}, {"y", 0}, {"width", width}, {"height", height}, {"scale", 1}}}},
           session);
  return shot.is_object() ? FromBase64(shot.value("data", std::string())) : "";
}

}  // namespace ironfit
