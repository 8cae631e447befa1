// Headless Chromium for the tests that look at a page as a browser draws it: which browser is
// on PATH, and a browser driven through the DevTools protocol on a pipe (open a page, evaluate
// an expression in it, take a picture of the whole page). Shared by tests/html_report_test.cc,
// tests/live_http_test.cc and tests/live_page_test.cc.
#ifndef IRONFIT_TESTS_DEVTOOLS_BROWSER_H_
#define IRONFIT_TESTS_DEVTOOLS_BROWSER_H_

#include <sys/types.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <string>

namespace ironfit {

// The first headless-capable browser on PATH (chromium, chromium-browser, google-chrome), or
// empty: the caller then uses IRONFIT_SKIP_OR_FAIL_IN_CI.
std::string ChromiumOnPath();

// The bytes of base64 TEXT; '=' padding, line breaks and other characters are passed over.
std::string FromBase64(const std::string& text);

// Headless Chromium driven through the DevTools protocol on a pipe (--remote-debugging-pipe:
// JSON messages ended by NUL on the browser's fds 3 and 4), because its --dump-dom and
// --screenshot act at the load event, before the first event of a stream arrives, and
// --virtual-time-budget waits for every fetch to end, which a stream never does (measured: it
// hangs until killed). Through the protocol a test waits, in real time and bounded, until the
// page's script shows the expected state, then reads the DOM and takes the picture.
class DevToolsBrowser {
 public:
  // Starts BROWSER with its own PROFILE directory; started() says whether it did.
  DevToolsBrowser(const std::string& browser, const std::string& profile);
  // Closes the browser (killed after 5 s), so that the profile can be removed.
  ~DevToolsBrowser();
  DevToolsBrowser(const DevToolsBrowser&) = delete;
  DevToolsBrowser& operator=(const DevToolsBrowser&) = delete;

  bool started() const { return pid_ > 0; }

  // The result of METHOD (in SESSION when not empty), or null when the browser answered with
  // an error or not within TIME.
  nlohmann::json Call(const std::string& method, const nlohmann::json& params,
                      const std::string& session = "",
                      std::chrono::milliseconds time = std::chrono::milliseconds(20000));

  // Opens URL in a new page of WIDTH×HEIGHT CSS pixels; its session, or "" when it failed.
  std::string OpenPage(const std::string& url, int width, int height);
  // The value of a JavaScript EXPRESSION that gives a string, in the page of SESSION ("" when
  // it gave no string or the browser did not answer).
  std::string Evaluate(const std::string& session, const std::string& expression);
  // A PNG of the whole page of SESSION, WIDTH CSS pixels wide however long it is ("" on failure).
  std::string CaptureFullPage(const std::string& session, int width);

 private:
  pid_t pid_ = -1;
  int to_browser_ = -1, from_browser_ = -1;
  int next_id_ = 1;
  std::string pending_;  // Bytes read from the browser, not yet a whole message.
};

}  // namespace ironfit

#endif  // IRONFIT_TESTS_DEVTOOLS_BROWSER_H_
