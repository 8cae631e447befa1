// The front of `ironfit serve` (service/http_front.h, issue 16 item 4): no client can hold it or
// exhaust it. Slow request heads hold no thread and end in 408 at the deadline; connections
// beyond --max_connections are answered 503 with Retry-After at once; header lines beyond the
// caps are 431 and cost the server no memory; SIGTERM closes idle and slow connections at once
// and still answers the requests in flight; keep-alive connections are kept; a request's time
// starts at accept. Small deadlines through flags keep every test to a few seconds.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "tests/raw_http.h"
#include "tests/server_process.h"
#include "tests/service_load.h"
#include "tests/testing.h"

// Last: it brings in <resolv.h>, whose `_res` macro breaks Eigen's headers.
#include <httplib.h>

namespace ironfit {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// The server's resident memory in KiB (VmRSS), or -1.
long ResidentKib(int pid) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::atol(line.c_str() + 6);
  }
  return -1;
}

const std::string& GoodBody() {
  static const std::string body = LoadBodies(2000, 1)[0];
  return body;
}

std::string PostPath(const std::string& device) {
  return "/v1/calibrations?device=" + device + "&" + LoadQuery();
}

class FrontTest : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::TempDir() + "/front_" +
           testing::UnitTest::GetInstance()->current_test_info()->name() + "." +
           std::to_string(getpid());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (server_.running()) {
      EXPECT_EQ(server_.Stop(), 0) << "the server did not stop cleanly";
    }
    for (int fd : fds_) close(fd);
    fs::remove_all(dir_);
  }
  void StartServer(const std::vector<std::string>& flags) {
    std::string error;
    ASSERT_TRUE(server_.Start(dir_ + "/calibrations.db", flags, log(), &error)) << error;
  }
  std::string log() const { return dir_ + "/server.log"; }
  // n connections, kept until the end of the test.
  std::vector<int> Open(int n) {
    std::vector<int> fds;
    for (int i = 0; i < n; ++i) {
      const int fd = Connect(server_.port());
      EXPECT_GE(fd, 0) << "connection " << i;
      if (fd < 0) break;
      fds.push_back(fd);
      fds_.push_back(fd);
    }
    return fds;
  }
  // A POST of good samples on a connection of its own: its status, *seconds its time.
  int TimedPost(const std::string& device, double* seconds) {
    httplib::Client client("127.0.0.1", server_.port());
    client.set_read_timeout(30);
    const auto start = Clock::now();
    const httplib::Result reply = client.Post(PostPath(device).c_str(), GoodBody(), "text/csv");
    *seconds = SecondsSince(start);
    return reply ? reply->status : 0;
  }
  int TimedGet(const std::string& path, double* seconds) {
    httplib::Client client("127.0.0.1", server_.port());
    client.set_read_timeout(30);
    const auto start = Clock::now();
    const httplib::Result reply = client.Get(path.c_str());
    *seconds = SecondsSince(start);
    return reply ? reply->status : 0;
  }

  std::string dir_;
  ServerProcess server_;
  std::vector<int> fds_;
};

// 300 clients send a byte every 0.1 s, 200 of their heads and 100 of their small bodies: a
// normal request is answered at once, and each slow one gets 408 at its deadline (1 s here) and
// is closed.
TEST_F(FrontTest, SlowHeadsAndBodiesHoldNothingAndEndIn408AtTheDeadline) {
  StartServer({"--head_timeout_s=1", "--request_timeout_s=1"});
  const auto opened = Clock::now();
  const std::vector<int> slow = Open(300);
  for (std::size_t i = 200; i < slow.size(); ++i) {
    SendAll(slow[i], "POST " + PostPath("SN-SLOW") + " HTTP/1.1\r\nContent-Length: 1000\r\n\r\n");
  }
  std::atomic<bool> done{false};
  std::thread trickle([&] {
    const std::string head = "GET /healthz HTTP/1.1\r\nHost: x\r\nX-Slow: " + std::string(99, 'a');
    for (std::size_t k = 0; !done && k < head.size(); ++k) {
      for (int fd : slow) send(fd, head.data() + k, 1, MSG_NOSIGNAL | MSG_DONTWAIT);
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  double seconds = 0;
  EXPECT_EQ(TimedPost("SN-F1", &seconds), 201);
  EXPECT_LT(seconds, 1.0) << "a POST waited behind slow heads or bodies";
  EXPECT_EQ(TimedGet("/healthz", &seconds), 200);
  EXPECT_LT(seconds, 1.0) << "/healthz waited behind slow heads";
  EXPECT_EQ(TimedGet("/metrics", &seconds), 200);
  EXPECT_LT(seconds, 1.0) << "/metrics waited behind slow heads";
  int answered_408 = 0, closed_in_time = 0;
  for (int fd : slow) {
    bool closed = false;
    const std::string answer = ReadUntilClosed(fd, 3.0 - SecondsSince(opened), &closed);
    answered_408 += StatusCodes(answer) == std::vector<int>{408};
    closed_in_time += closed;
  }
  const double waited = SecondsSince(opened);
  done = true;
  trickle.join();
  EXPECT_EQ(answered_408, 300);
  EXPECT_EQ(closed_in_time, 300);
  EXPECT_GE(waited, 0.95) << "closed before the deadline";
  EXPECT_LT(waited, 2.0) << "the deadline of 1 s was not kept";
}

// Beyond --max_connections a connection is answered 503 with Retry-After and closed at once,
// never queued; a connection closed makes room again.
TEST_F(FrontTest, ConnectionsBeyondTheLimitAre503AtOnce) {
  StartServer({"--max_connections=20", "--head_timeout_s=30"});
  std::vector<int> idle = Open(20);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // Accepted and counted.
  const auto start = Clock::now();
  int refused = 0;
  for (int i = 0; i < 30; ++i) {
    const int fd = Connect(server_.port());
    ASSERT_GE(fd, 0);
    SendAll(fd, "GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n");
    bool closed = false;
    const std::string answer = ReadUntilClosed(fd, 2.0, &closed);
    close(fd);
    refused += StatusCodes(answer) == std::vector<int>{503} && closed &&
               answer.find("\r\nRetry-After: 1\r\n") != std::string::npos;
  }
  EXPECT_EQ(refused, 30);
  EXPECT_LT(SecondsSince(start), 2.0) << "the refusals were not at once";
  for (int fd : idle) close(fd);
  fds_.clear();
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  double seconds = 0;
  EXPECT_EQ(TimedGet("/healthz", &seconds), 200) << "the closed connections still counted";
}

// More header lines than --max_header_count, or more bytes than --max_header_bytes, are 431;
// 8 clients sending endless 8 KB header lines cost the server no memory worth the name.
TEST_F(FrontTest, HeadsBeyondTheCapsAre431AndCostNoMemory) {
  StartServer({});
  const std::string get = "GET /healthz HTTP/1.1\r\nHost: x\r\n";
  std::string lines;
  for (int i = 0; i < 99; ++i) lines += "X-" + std::to_string(i) + ": y\r\n";
  int fd = Connect(server_.port());
  SendAll(fd, get + lines + "Connection: close\r\n\r\n");  // 100 header lines besides Host.
  EXPECT_EQ(StatusCodes(ReadUntilClosed(fd, 5.0)), std::vector<int>{431});
  close(fd);
  fd = Connect(server_.port());
  SendAll(fd, get + lines + "\r\n");  // 100 in all: within the cap.
  EXPECT_EQ(StatusCodes(ReadUntilClosed(fd, 0.5)), std::vector<int>{200});
  close(fd);

  const long before_kib = ResidentKib(server_.pid());
  // Within httplib's 8 KB limit for one line, as the were.
  const std::string line = "X-Long: " + std::string(8000, 'z') + "\r\n";
  std::vector<std::thread> senders;
  std::atomic<int> refused{0};
  for (int c = 0; c < 8; ++c) {
    senders.emplace_back([&] {
      const int sender = Connect(server_.port());
      SendAll(sender, "GET /healthz HTTP/1.1\r\n");
      // 16 MB each unless the server closes first; it does after 32 KiB.
      for (int k = 0; k < 2048; ++k) {
        if (send(sender, line.data(), line.size(), MSG_NOSIGNAL) <= 0) break;
      }
      bool closed = false;
      const std::string answer = ReadUntilClosed(sender, 5.0, &closed);
      // The 431 may be lost to a reset: the server closes with the client's bytes unread.
      refused += closed && (answer.empty() || StatusCodes(answer) == std::vector<int>{431});
      close(sender);
    });
  }
  for (std::thread& sender : senders) sender.join();
  const long after_kib = ResidentKib(server_.pid());
  EXPECT_EQ(refused, 8);
  EXPECT_LT(after_kib - before_kib, 4096)
      << "the server grew from " << before_kib << " KiB to " << after_kib << " KiB";
  double seconds = 0;
  EXPECT_EQ(TimedGet("/healthz", &seconds), 200);
}

// SIGTERM closes idle and slow connections at once; a request whose head came and whose body is
// larger than the front reads itself (32 KiB) is still answered.
TEST_F(FrontTest, SigtermClosesIdleAndSlowConnectionsAndFinishesRequestsInFlight) {
  StartServer({"--head_timeout_s=30"});
  const std::vector<int> idle = Open(50);
  const std::vector<int> slow = Open(50);
  for (int fd : slow) SendAll(fd, "GET /healthz HTTP/1.1\r\nHost:");
  const std::string body = LoadBodies(5000, 1)[0];
  ASSERT_GT(body.size(), 40000u);
  const int in_flight = Connect(server_.port());
  SendAll(in_flight, "POST " + PostPath("SN-F2") + " HTTP/1.1\r\nHost: x\r\nContent-Length: " +
                         std::to_string(body.size()) + "\r\n\r\n" + body.substr(0, 100));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const auto signalled = Clock::now();
  server_.Signal(SIGTERM);
  int closed_at_once = 0;
  for (int fd : idle) {
    bool closed = false;
    ReadUntilClosed(fd, 1.0 - SecondsSince(signalled), &closed);
    closed_at_once += closed;
  }
  for (int fd : slow) {
    bool closed = false;
    ReadUntilClosed(fd, 1.0 - SecondsSince(signalled), &closed);
    closed_at_once += closed;
  }
  EXPECT_EQ(closed_at_once, 100) << "idle or slow connections kept open after SIGTERM";
  SendAll(in_flight, body.substr(100));
  EXPECT_EQ(StatusCodes(ReadUntilClosed(in_flight, 10.0)), std::vector<int>{201});
  close(in_flight);
  EXPECT_EQ(server_.Wait(5.0), 0);
  EXPECT_LT(SecondsSince(signalled), 3.0);
}

// A client that sends many requests keeps its connection (the access log shows one remote
// port); pipelined requests are each answered; an idle kept connection is closed after
// --keep_alive_s; a refusal closes its connection, so a body it did not read is never run.
TEST_F(FrontTest, KeepAliveKeepsTheConnectionAndARefusalClosesIt) {
  StartServer({"--keep_alive_s=0.5"});
  {
    httplib::Client client("127.0.0.1", server_.port());
    client.set_keep_alive(true);
    for (int i = 0; i < 5; ++i) {
      const httplib::Result posted = client.Post(PostPath("SN-K").c_str(), GoodBody(), "text/csv");
      ASSERT_TRUE(posted);
      EXPECT_EQ(posted->status, 201);
      const httplib::Result health = client.Get("/healthz");
      ASSERT_TRUE(health);
      EXPECT_EQ(health->status, 200);
    }
  }
  const std::string get = "GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n";
  int fd = Connect(server_.port());
  SendAll(fd, get + get + get);
  const auto sent = Clock::now();
  bool closed = false;
  const std::string answers = ReadUntilClosed(fd, 3.0, &closed);
  EXPECT_EQ(StatusCodes(answers), std::vector<int>(3, 200));
  EXPECT_TRUE(closed);
  EXPECT_GT(SecondsSince(sent), 0.45) << "an idle kept connection closed before --keep_alive_s";
  EXPECT_LT(SecondsSince(sent), 1.5) << "an idle kept connection outlived --keep_alive_s";
  close(fd);

  const std::string hidden = "GET /v1/devices/SMUGGLED/calibration HTTP/1.1\r\nHost: x\r\n\r\n";
  fd = Connect(server_.port());
  SendAll(fd, "GET /nowhere HTTP/1.1\r\nHost: x\r\n\r\n" + hidden);
  const auto refused = Clock::now();
  EXPECT_EQ(StatusCodes(ReadUntilClosed(fd, 3.0, &closed)), std::vector<int>{404});
  EXPECT_TRUE(closed);
  EXPECT_LT(SecondsSince(refused), 0.5) << "a refused connection was kept";
  close(fd);

  std::set<std::string> remotes;
  const std::regex line(
      "access method=(POST|GET) path=/(v1/calibrations|healthz) status=\\d+ .*"
      "remote=([0-9.:]+)");
  const std::string text = Slurp(log());
  for (std::sregex_iterator it(text.begin(), text.end(), line), end; it != end; ++it) {
    remotes.insert((*it)[3]);
  }
  EXPECT_EQ(remotes.size(), 2u) << "ten requests of one client and three pipelined ones should "
                                   "come from two connections:\n"
                                << text;
  EXPECT_EQ(text.find("SMUGGLED"), std::string::npos) << "a request after a refusal was run";
}

// Requests one after another go to the handler thread that was idle last, whose memory is still
// in the cache, not in turn to each of the 32 (glog's thread id in the access log says which).
TEST_F(FrontTest, RequestsOneAfterAnotherGoToTheHandlerLastIdle) {
  StartServer({});
  httplib::Client client("127.0.0.1", server_.port());
  client.set_keep_alive(true);
  constexpr int kRequests = 40;
  for (int i = 0; i < kRequests; ++i) {
    const httplib::Result health = client.Get("/healthz");
    ASSERT_TRUE(health);
    ASSERT_EQ(health->status, 200);
  }
  // Stopped first: httplib logs a request after its answer is sent, so the last line may not
  // be written yet when the client has its answer.
  ASSERT_EQ(server_.Stop(), 0);
  std::set<std::string> threads;
  int lines = 0;
  const std::regex line(
      "\\d+:\\d+:[0-9.]+ +(\\d+) [a-z_]+\\.cc:\\d+\\] access method=GET path=/healthz");
  const std::string text = Slurp(log());
  for (std::sregex_iterator it(text.begin(), text.end(), line), end; it != end; ++it) {
    threads.insert((*it)[1]);
    ++lines;
  }
  ASSERT_EQ(lines, kRequests) << text;
  // The last idle handler may not have listed itself again before the next request comes: then
  // the one idle before it takes it. Two, a few more on a loaded machine; in turn, all 32.
  EXPECT_LE(threads.size(), 8u) << text;
}

// The request time in the access log and the metrics starts at accept, not at the end of the
// head: a head sent over 0.6 s is a request of at least 0.6 s.
TEST_F(FrontTest, ARequestsTimeStartsAtAccept) {
  StartServer({"--head_timeout_s=5"});
  const int fd = Connect(server_.port());
  const std::string head = "GET /healthz HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n";
  for (std::size_t at = 0; at < head.size(); at += head.size() / 4 + 1) {
    SendAll(fd, head.substr(at, head.size() / 4 + 1));
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  EXPECT_EQ(StatusCodes(ReadUntilClosed(fd, 3.0)), std::vector<int>{200});
  close(fd);
  httplib::Client client("127.0.0.1", server_.port());
  const httplib::Result metrics = client.Get("/metrics");
  ASSERT_TRUE(metrics);
  std::smatch sum;
  const std::regex series(
      "ironfit_http_request_duration_seconds_sum\\{route=\"GET /healthz\"\\} ([0-9.e+-]+)");
  ASSERT_TRUE(std::regex_search(metrics->body, sum, series)) << metrics->body;
  EXPECT_GE(std::stod(sum[1]), 0.55) << "the request time started after the head";
  EXPECT_LT(std::stod(sum[1]), 2.0);
  ASSERT_EQ(server_.Stop(), 0);
  std::smatch ms;
  const std::string text = Slurp(log());
  ASSERT_TRUE(std::regex_search(text, ms, std::regex("path=/healthz status=200 ms=([0-9.]+)")))
      << text;
  EXPECT_GE(std::stod(ms[1]), 550.0) << "the access log's time started after the head";
}

}  // namespace
}  // namespace ironfit
