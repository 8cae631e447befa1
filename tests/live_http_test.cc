// The live page's server (service/live_http.h) through httplib's client: the page, the latest
// snapshot, the event stream and a prompt stop; and the page itself (report/live_page.h) in
// headless Chromium (tests/devtools_browser.h), drawing a snapshot it received from the stream.
// The picture in docs/ is a real run's page: tests/live_page_test.cc writes it, not this file.
#include "service/live_http.h"

#include <gtest/gtest.h>
#include <sys/socket.h>

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "report/live_page.h"
#include "solver/coverage.h"
#include "tests/devtools_browser.h"
#include "tests/testing.h"

// Last: see service/calibration_service.h.
#include <httplib.h>

namespace ironfit {
namespace {

using std::chrono::milliseconds;
using std::chrono::steady_clock;

std::size_t Occurrences(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

class LiveHttpTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const Status status = server_.Start("127.0.0.1", 0);
    ASSERT_TRUE(status.ok()) << status.message();
    ASSERT_GT(server_.port(), 0);
  }
  httplib::Client Client() {
    httplib::Client client("127.0.0.1", server_.port());
    client.set_read_timeout(5, 0);
    client.set_connection_timeout(2, 0);
    return client;
  }
  LiveHttpServer server_{"ironfit live: test"};
};

// An /events client on its own thread: collects the bytes, lets the test wait for a text in
// them (bounded), and ends its request when told or when the server ends the stream.
class StreamReader {
 public:
  // With PAUSE, the reader stops reading after the first event (a slow client) until Resume()
  // or for at most that long; with RECEIVE_BUFFER_BYTES, its socket's receive buffer is that
  // small (no autotuning).
  explicit StreamReader(int port, milliseconds pause = milliseconds(0),
                        int receive_buffer_bytes = 0)
      : client_("127.0.0.1", port) {
    client_.set_read_timeout(5, 0);
    if (receive_buffer_bytes > 0) {
      client_.set_socket_options([receive_buffer_bytes](socket_t socket) {
        setsockopt(socket, SOL_SOCKET, SO_RCVBUF, &receive_buffer_bytes,
                   sizeof(receive_buffer_bytes));
      });
    }
    thread_ = std::thread([this, pause] {
      bool paused = false;
      auto result = client_.Get("/events", [&](const char* data, std::size_t length) {
        {
          std::lock_guard<std::mutex> lock(mutex_);
          received_.append(data, length);
          changed_.notify_all();
          if (quit_) return false;
        }
        if (!paused && pause.count() > 0) {
          // After the first event (the stream's opening comment and retry line come before).
          std::unique_lock<std::mutex> lock(mutex_);
          if (received_.find("data: ") == std::string::npos) return true;
          changed_.wait_for(lock, pause, [&] { return resumed_ || quit_; });
        }
        paused = true;
        return true;
      });
      std::lock_guard<std::mutex> lock(mutex_);
      ended_ = true;
      status_ = result ? result->status : -1;
      changed_.notify_all();
    });
  }
  ~StreamReader() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      quit_ = true;
    }
    client_.stop();  // Between keep-alives the receiver is not called: end the request now.
    thread_.join();
  }
  // Whether TEXT arrived within the time (the whole stream so far is in `received()`).
  bool WaitFor(const std::string& text, milliseconds time = milliseconds(3000)) {
    std::unique_lock<std::mutex> lock(mutex_);
    return changed_.wait_for(lock, time, [&] { return received_.find(text) != std::string::npos; });
  }
  // Ends the pause: the reader reads again.
  void Resume() {
    std::lock_guard<std::mutex> lock(mutex_);
    resumed_ = true;
    changed_.notify_all();
  }
  bool WaitForEnd(milliseconds time) {
    std::unique_lock<std::mutex> lock(mutex_);
    return changed_.wait_for(lock, time, [&] { return ended_; });
  }
  std::string received() {
    std::lock_guard<std::mutex> lock(mutex_);
    return received_;
  }
  int status() {
    std::lock_guard<std::mutex> lock(mutex_);
    return status_;
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::string received_;
  bool quit_ = false;
  bool resumed_ = false;
  bool ended_ = false;
  int status_ = 0;
  httplib::Client client_;
  std::thread thread_;
};

TEST_F(LiveHttpTest, ServesTheSelfContainedPage) {
  auto response = Client().Get("/");
  ASSERT_TRUE(response);
  EXPECT_EQ(response->status, 200);
  EXPECT_EQ(response->get_header_value("Content-Type"), "text/html; charset=utf-8");
  const std::string& page = response->body;
  EXPECT_EQ(page, LivePageHtml("ironfit live: test"));
  EXPECT_NE(page.find("<title>ironfit live: test</title>"), std::string::npos);
  EXPECT_NE(page.find("new EventSource(\"events\")"), std::string::npos);
  // Nothing fetched from elsewhere: no absolute URL, no linked file, no imported style or font.
  for (const char* fetch : {"http://", "https://", "<link", " src=", "@import", "url(", "//cdn"}) {
    EXPECT_EQ(page.find(fetch), std::string::npos) << fetch;
  }
}

TEST_F(LiveHttpTest, TitleIsEscaped) {
  const std::string page = LivePageHtml("<b>&</b>");
  EXPECT_NE(page.find("<title>&lt;b&gt;&amp;&lt;/b&gt;</title>"), std::string::npos);
  EXPECT_EQ(page.find("<b>&</b>"), std::string::npos);
}

TEST_F(LiveHttpTest, SnapshotIsTheLatestPublished) {
  auto before = Client().Get("/snapshot");
  ASSERT_TRUE(before);
  EXPECT_EQ(before->status, 503);  // Nothing published yet: not an empty 200.
  EXPECT_NE(before->body.find("no snapshot yet"), std::string::npos);
  for (const std::string snapshot : {"{\"state\": \"collecting\", \"n\": 1}", "{\"n\": 2}"}) {
    server_.Publish(snapshot);
    auto response = Client().Get("/snapshot");
    ASSERT_TRUE(response);
    EXPECT_EQ(response->status, 200);
    EXPECT_EQ(response->get_header_value("Content-Type"), "application/json");
    EXPECT_EQ(response->body, snapshot);
  }
}

TEST_F(LiveHttpTest, EventsDeliverTheCurrentSnapshotThenEachNewOne) {
  server_.Publish("{\"n\": 1}");
  StreamReader reader(server_.port());
  ASSERT_TRUE(reader.WaitFor("data: {\"n\": 1}\n\n")) << reader.received();
  server_.Publish("{\"n\": 2}");
  ASSERT_TRUE(reader.WaitFor("data: {\"n\": 2}\n\n")) << reader.received();
  const std::string stream = reader.received();
  EXPECT_EQ(stream.find("retry: "), 0u) << stream;  // The browser's reconnect delay first.
  EXPECT_LT(stream.find("{\"n\": 1}"), stream.find("{\"n\": 2}"));
}

TEST_F(LiveHttpTest, EventsWaitForTheFirstSnapshot) {
  StreamReader reader(server_.port());
  ASSERT_TRUE(reader.WaitFor(": ironfit live\n\n")) << reader.received();  // The stream is open.
  EXPECT_EQ(reader.received().find("data:"), std::string::npos);
  server_.Publish("{\"n\": 1}");
  EXPECT_TRUE(reader.WaitFor("data: {\"n\": 1}\n\n")) << reader.received();
}

// The event-stream format ends an event at a blank line: each line of a pretty-printed
// snapshot must be a data line of the same event, and a CR must not end up in the data.
TEST_F(LiveHttpTest, AMultiLineSnapshotIsOneEvent) {
  server_.Publish("{\r\n  \"n\": 3\n}");
  StreamReader reader(server_.port());
  EXPECT_TRUE(reader.WaitFor("\n\ndata: {\ndata:   \"n\": 3\ndata: }\n\n")) << reader.received();
}

// The stream waits on a condition variable that Stop notifies: it ends at once, well within
// the 500 ms allowed here for scheduling on a loaded machine, and the client sees the last
// chunk, not a read timeout.
TEST_F(LiveHttpTest, StopEndsAnOpenStreamAtOnce) {
  server_.Publish("{\"n\": 1}");
  StreamReader reader(server_.port());
  ASSERT_TRUE(reader.WaitFor("data: {\"n\": 1}"));
  const auto start = steady_clock::now();
  server_.Stop();
  const auto took = std::chrono::duration_cast<milliseconds>(steady_clock::now() - start);
  EXPECT_LT(took.count(), 500) << "Stop took " << took.count() << " ms";
  EXPECT_TRUE(reader.WaitForEnd(milliseconds(1000)));
  EXPECT_EQ(reader.status(), 200);
  server_.Stop();  // Again: nothing left to stop.
}

// An idle kept-alive connection (a browser's, after the page) holds its worker until httplib's
// keep-alive timeout, set to 1 s: Stop takes at most that, plus the same 500 ms of scheduling.
TEST_F(LiveHttpTest, StopWaitsAtMostASecondForAnIdleConnection) {
  StreamReader reader(server_.port());
  ASSERT_TRUE(reader.WaitFor(": ironfit live"));
  httplib::Client page_client = Client();
  page_client.set_keep_alive(true);
  ASSERT_TRUE(page_client.Get("/"));
  const auto start = steady_clock::now();
  server_.Stop();
  const auto took = std::chrono::duration_cast<milliseconds>(steady_clock::now() - start);
  EXPECT_LT(took.count(), 1500) << "Stop took " << took.count() << " ms";
  EXPECT_TRUE(reader.WaitForEnd(milliseconds(1000)));
}

// A client that stops reading while snapshots keep coming is not queued to: once the socket's
// buffers are full the stream holds only the newest snapshot, so after the pause the client gets
// the last one and at most what the buffers held before it. 200 snapshots of 100 kB are 20 MB;
// the buffers hold the sender's maximum (tcp_wmem) plus twice the receiver's 64 kB.
TEST_F(LiveHttpTest, ASlowClientGetsOnlyTheLatestSnapshot) {
  const int snapshots = 200;
  const std::size_t snapshot_bytes = 100000;
  const int receive_buffer_bytes = 65536;
  std::ifstream wmem("/proc/sys/net/ipv4/tcp_wmem");
  long send_min = 0, send_default = 0, send_max = 0;
  if (!(wmem >> send_min >> send_default >> send_max)) GTEST_SKIP() << "no tcp_wmem to bound by";
  const std::size_t buffered = static_cast<std::size_t>(send_max) + 2 * receive_buffer_bytes;
  const std::size_t most_events = buffered / snapshot_bytes + 3;  // + the start, first, last.
  ASSERT_LT(most_events, static_cast<std::size_t>(snapshots)) << "buffers too large to tell";

  const std::string padding(snapshot_bytes, 'x');
  const auto snapshot = [&](int n) {
    return "{\"n\": " + std::to_string(n) + ", \"pad\": \"" + padding + "\"}";
  };
  server_.Publish(snapshot(0));
  // Paused until every snapshot is published, however slowly (a sanitizer build publishes
  // 20 MB far slower than a reader would wait by the clock).
  StreamReader reader(server_.port(), milliseconds(30000), receive_buffer_bytes);
  ASSERT_TRUE(reader.WaitFor("{\"n\": 0,"));
  for (int n = 1; n <= snapshots; ++n) server_.Publish(snapshot(n));
  reader.Resume();
  ASSERT_TRUE(reader.WaitFor("{\"n\": " + std::to_string(snapshots) + ",", milliseconds(10000)));
  const std::string stream = reader.received();
  const std::size_t events = Occurrences(stream, "data: ");
  RecordProperty("events_received", static_cast<int>(events));
  EXPECT_LE(events, most_events) << "of " << snapshots + 1 << " published";
}

TEST_F(LiveHttpTest, StreamsBeyondTheLimitAreRefused) {
  std::vector<std::unique_ptr<StreamReader>> readers;
  for (int i = 0; i < LiveHttpServer::kMaxEventStreams; ++i) {
    readers.push_back(std::make_unique<StreamReader>(server_.port()));
    ASSERT_TRUE(readers.back()->WaitFor(": ironfit live")) << "stream " << i;
  }
  auto refused = Client().Get("/events");
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->status, 503);
  EXPECT_NE(refused->body.find("too many event streams"), std::string::npos);
  auto page = Client().Get("/");  // The page is still served beside them.
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
}

TEST(LiveHttpStartTest, ABoundPortOrABadAddressIsAMessage) {
  LiveHttpServer first;
  ASSERT_TRUE(first.Start("127.0.0.1", 0).ok());
  LiveHttpServer second;
  const Status taken = second.Start("127.0.0.1", first.port());
  EXPECT_FALSE(taken.ok());
  EXPECT_NE(taken.message().find("cannot serve the live page on 127.0.0.1:"), std::string::npos)
      << taken.message();
  LiveHttpServer third;
  EXPECT_FALSE(third.Start("203.0.113.7", 0).ok());  // TEST-NET-3: not an address of this host.
  EXPECT_FALSE(third.Start("", 0).ok());
  EXPECT_FALSE(third.Start("127.0.0.1", 70000).ok());
  EXPECT_FALSE(first.Start("127.0.0.1", 0).ok());  // Already started.
}

// What the browser showed: the DOM and a PNG of the whole page, 1200 pixels wide.
struct Rendered {
  std::string state;  // The page's state word when the wait ended.
  std::string dom;
  std::string png;
};

class LiveHttpChromiumTest : public ::testing::Test {
 protected:
  // Opens URL and waits (at most 20 s) until the page's state word is STATE.
  static Rendered RenderWhen(const std::string& browser, const std::string& url,
                             const std::string& state) {
    Rendered rendered;
    const std::string profile = TempPath("chromium_profile");
    {
      DevToolsBrowser chrome(browser, profile);
      EXPECT_TRUE(chrome.started()) << browser;
      const std::string session = chrome.OpenPage(url, 1200, 900);
      if (session.empty()) {
        ADD_FAILURE() << "the browser opened no page for " << url;
        return rendered;
      }
      const auto deadline = steady_clock::now() + milliseconds(20000);
      while (steady_clock::now() < deadline) {
        rendered.state =
            chrome.Evaluate(session, "(document.getElementById('state') || {}).textContent || ''");
        if (rendered.state == state) break;
        std::this_thread::sleep_for(milliseconds(100));
      }
      rendered.dom = chrome.Evaluate(session, "document.documentElement.outerHTML");
      rendered.png = chrome.CaptureFullPage(session, 1200);
    }
    std::error_code ignored;  // A file left in the test's temporary directory harms nothing.
    std::filesystem::remove_all(profile, ignored);
    EXPECT_EQ(rendered.state, state) << rendered.dom.substr(0, 3000);
    return rendered;
  }
};

// Calibrated points on a sphere of 48.1 µT with 0.3 µT of noise on each axis, in directions
// spread evenly over z/|B| > −0.6: the two zones around −Z stay empty, the rest is full.
std::vector<Eigen::Vector3d> CapOfSphere(double field_ut, int count) {
  std::mt19937 random(14);
  std::uniform_real_distribution<double> z(-0.6, 1.0), longitude(0.0, 2.0 * M_PI);
  std::normal_distribution<double> noise_ut(0.0, 0.3);
  std::vector<Eigen::Vector3d> points_ut;
  for (int i = 0; i < count; ++i) {
    const double height = z(random), angle = longitude(random);
    const double across = std::sqrt(1.0 - height * height);
    const Eigen::Vector3d direction(across * std::cos(angle), across * std::sin(angle), height);
    points_ut.push_back(field_ut * direction +
                        Eigen::Vector3d(noise_ut(random), noise_ut(random), noise_ut(random)));
  }
  return points_ut;
}

// A snapshot as the live session publishes it, its numbers computed from the points.
nlohmann::json SnapshotOf(const std::vector<Eigen::Vector3d>& points_ut, double field_ut) {
  double squares = 0.0;
  nlohmann::json points = nlohmann::json::array();
  for (const Eigen::Vector3d& p : points_ut) {
    squares += (p.norm() - field_ut) * (p.norm() - field_ut);
    points.push_back({p.x(), p.y(), p.z()});
  }
  const double rms_percent = 100.0 * std::sqrt(squares / points_ut.size()) / field_ut;
  const Coverage100 coverage = ComputeCoverage(points_ut);
  const int kept = static_cast<int>(points_ut.size()), dropped = 400, other = 30, bad = 4;
  return {
      {"source", "/dev/ttyACM0"},
      {"state", "settling"},
      {"message", "every gate but coverage holds: turn the device upside down"},
      {"elapsed_s", 12.3},
      {"lines",
       {{"received", kept + dropped + other + bad},
        {"samples", kept + dropped},
        {"kept", kept},
        {"dropped_close", dropped},
        {"other", other},
        {"bad", bad}}},
      {"coverage", {{"fraction", coverage.fraction}, {"cells", coverage.counts}}},
      {"missing", coverage.missing},
      {"fit",
       {{"rms_percent", rms_percent},
        {"direction_uncertainty_deg", 0.31},
        {"field_ut", field_ut},
        {"offset_ut", {12.5, -3.25, 40.0}},
        {"soft_iron", {{1.02, 0.01, 0.0}, {0.01, 0.98, -0.02}, {0.0, -0.02, 1.0}}}}},
      {"gates",
       {{{"gate", "max_rms_percent"}, {"value", rms_percent}, {"limit", 3.0}, {"passed", true}},
        {{"gate", "min_coverage"},
         {"value", coverage.fraction},
         {"limit", 0.9},
         {"passed", coverage.fraction >= 0.9}}}},
      {"settle", {{"held_s", 0.8}, {"needed_s", 2.0}}},
      {"points_ut", points},
  };
}

// The row of the coverage grid labelled LABEL, as the browser built it.
std::string GridRow(const std::string& dom, const std::string& label) {
  const std::size_t start = dom.find("<th>" + label + "</th>");
  if (start == std::string::npos) return "";
  return dom.substr(start, dom.find("</tr>", start) - start);
}

TEST_F(LiveHttpChromiumTest, DrawsAStreamedSnapshot) {
  const std::string browser = ChromiumOnPath();
  if (browser.empty()) IRONFIT_SKIP_OR_FAIL_IN_CI("no chromium on PATH (Debian: chromium)");
  const double field_ut = 48.1;
  const std::vector<Eigen::Vector3d> points_ut = CapOfSphere(field_ut, 1500);
  const nlohmann::json snapshot = SnapshotOf(points_ut, field_ut);
  LiveHttpServer server;
  ASSERT_TRUE(server.Start("127.0.0.1", 0).ok());
  server.Publish(snapshot.dump());
  const Rendered rendered =
      RenderWhen(browser, "http://127.0.0.1:" + std::to_string(server.port()) + "/", "settling");
  const std::string& dom = rendered.dom;

  // The script ran and drew this snapshot: its state, counts, fit, gates and coverage.
  EXPECT_NE(dom.find("id=\"kept\">1500<"), std::string::npos);
  EXPECT_NE(dom.find("id=\"dropped_close\">400<"), std::string::npos);
  char rms[32];
  std::snprintf(rms, sizeof(rms), "id=\"rms\">%.2f %%<",
                snapshot["fit"]["rms_percent"].get<double>());
  EXPECT_NE(dom.find(rms), std::string::npos) << rms;
  EXPECT_NE(dom.find("<th>min_coverage</th>"), std::string::npos);
  EXPECT_NE(dom.find("<td class=\"fail\">fail</td>"), std::string::npos);  // min_coverage.
  EXPECT_NE(dom.find("<td class=\"pass\">pass</td>"), std::string::npos);  // max_rms_percent.
  EXPECT_EQ(Occurrences(dom, "data-points=\"1500\""), 3u);                 // Three projections.
  const Coverage100 coverage = ComputeCoverage(points_ut);
  ASSERT_FALSE(coverage.missing.empty());
  EXPECT_NE(dom.find("<li>" + coverage.missing[0] + "</li>"), std::string::npos);
  const int empty = static_cast<int>(std::count(coverage.counts.begin(), coverage.counts.end(), 0));
  EXPECT_EQ(empty, 20);  // Zones 0 and 1, by the construction of the points.
  EXPECT_EQ(Occurrences(dom, "class=\"empty\""), static_cast<std::size_t>(empty));
  // +Z at the top, full; −Z at the bottom, empty.
  EXPECT_LT(dom.find("<th>+Z</th>"), dom.find("<th>−Z</th>"));
  EXPECT_EQ(Occurrences(GridRow(dom, "+Z"), "class=\"empty\""), 0u);
  EXPECT_EQ(Occurrences(GridRow(dom, "−Z"), "class=\"empty\""), 10u);

  const std::string png = TempPath("live.png");
  WriteFile(png, rendered.png);
  const std::string& bytes = rendered.png;
  EXPECT_EQ(bytes.substr(0, 8), "\x89PNG\r\n\x1a\n");
  // A blank 1200×900 page compresses to a few kB; the points, grid and tables do not.
  EXPECT_GT(bytes.size(), 40000u);
}

TEST_F(LiveHttpChromiumTest, SaysWaitingBeforeTheFirstSnapshot) {
  const std::string browser = ChromiumOnPath();
  if (browser.empty()) IRONFIT_SKIP_OR_FAIL_IN_CI("no chromium on PATH (Debian: chromium)");
  LiveHttpServer server;
  ASSERT_TRUE(server.Start("127.0.0.1", 0).ok());
  const Rendered rendered = RenderWhen(
      browser, "http://127.0.0.1:" + std::to_string(server.port()) + "/", "waiting for samples");
  // The skeleton is drawn (the coverage grid is the script's), and no numbers yet.
  EXPECT_NE(rendered.dom.find("<th>+Z</th>"), std::string::npos);
  EXPECT_NE(rendered.dom.find("id=\"kept\">0<"), std::string::npos);
}

// A server with the page but no stream (as after the session ended): the page says so.
TEST_F(LiveHttpChromiumTest, SaysDisconnectedWhenTheStreamFails) {
  const std::string browser = ChromiumOnPath();
  if (browser.empty()) IRONFIT_SKIP_OR_FAIL_IN_CI("no chromium on PATH (Debian: chromium)");
  httplib::Server page_only;
  page_only.Get("/", [](const httplib::Request&, httplib::Response& response) {
    response.set_content(LivePageHtml("ironfit live"), "text/html; charset=utf-8");
  });
  const int port = page_only.bind_to_any_port("127.0.0.1");
  ASSERT_GT(port, 0);
  std::thread listener([&] { page_only.listen_after_bind(); });
  while (!page_only.is_running()) std::this_thread::sleep_for(milliseconds(1));
  const Rendered rendered =
      RenderWhen(browser, "http://127.0.0.1:" + std::to_string(port) + "/", "disconnected");
  page_only.stop();
  listener.join();
  EXPECT_NE(rendered.dom.find("the live session does not answer"), std::string::npos);
}

}  // namespace
}  // namespace ironfit
