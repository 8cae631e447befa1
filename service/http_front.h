// The front of `ironfit serve`: our own accept loop in front of cpp-httplib's request handling.
// One thread with epoll accepts, counts the connections open (beyond --max_connections: a canned
// 503 with Retry-After, then closed), and reads every request head into a bounded buffer within
// a deadline (408 after --head_timeout_s, 431 beyond --max_header_count lines or
// --max_header_bytes bytes, both answered by the loop itself), then a small body too. A whole
// head (with its small body) goes to a handler thread with the bytes already read; there a
// Stream replays them and then reads the socket, and httplib's process_request answers with the
// routes unchanged. A keep-alive connection then comes back to the loop to wait for its next
// head, costing no thread while idle.
//
// Why our own loop: cpp-httplib 0.11 (Debian 12) reads request heads on its pool threads with a
// per-read timeout only (a client sending a byte every few seconds holds a thread for ever),
// queues connections beyond its pool without limit instead of refusing them, has no cap on the
// header count or bytes (a head of endless header lines grows the server without bound), and its
// stop waits for all of them. Boost.Beast would mean rewriting every route and the tests' client;
// libmicrohttpd the same. process_request is a protected member, so a subclass calls it.
//
// Memory: a connection in the loop holds at most max_header_bytes + loop_body_bytes (64 KiB
// with the defaults, 64 MiB for 1,024 connections); a request being handled holds its body
// (--max_body_bytes) on one of handler_threads threads.
#ifndef IRONFIT_SERVICE_HTTP_FRONT_H_
#define IRONFIT_SERVICE_HTTP_FRONT_H_

#include <chrono>
#include <cstddef>
#include <functional>
#include <memory>
#include <string>

#include "common/status.h"

namespace httplib {
class Server;
}  // namespace httplib

namespace ironfit {

struct FrontOptions {
  // Connections open at once, idle ones included; beyond: 503 with Retry-After, closed.
  int max_connections = 1024;
  // Requests handled at once (bodies read, fits queued for a slot, answers written).
  int handler_threads = 32;
  // From accept (or a keep-alive request's first byte) to the end of the request head.
  double head_timeout_s = 10.0;
  // A keep-alive connection with no byte of a next request for this long is closed.
  double keep_alive_s = 5.0;
  // Each read and write of a body or an answer on a handler thread.
  double io_timeout_s = 30.0;
  int max_header_count = 100;
  std::size_t max_header_bytes = 32u << 10;  // The request line and the headers.
  // A body of at most this many bytes is read by the loop before a handler sees the request,
  // within io_timeout_s of accept: a client that sends it slowly holds no thread.
  std::size_t loop_body_bytes = 32u << 10;
  int max_requests_per_connection = 1000;
  int retry_after_s = 1;

  Status Check() const;
};

// What the front answered by itself (408, 431, 503): for the access log and the metrics.
using FrontAnswerLog = std::function<void(int status, double seconds, const std::string& remote)>;

class HttpFront {
 public:
  HttpFront(const FrontOptions& options, FrontAnswerLog log);
  ~HttpFront();
  HttpFront(const HttpFront&) = delete;
  HttpFront& operator=(const HttpFront&) = delete;

  // The server the routes are installed on; the front calls its process_request.
  httplib::Server* server();
  // Binds `host:port` (0: any free port) and listens; the port bound, or -1.
  int Listen(const std::string& host, int port);
  // Serves until Stop(); returns once every request in flight has been answered.
  void Run();
  // From any thread (not a signal handler): stop accepting, close every connection that is not
  // in a handler (idle, or sending its head), and let the handlers finish.
  void Stop();
  // Connections open now (any thread).
  int open_connections() const;

 private:
  class Loop;
  std::unique_ptr<Loop> loop_;
};

// On the thread that handles a request: when the request started, at accept for a connection's
// first request and at the first byte of a later one on a keep-alive connection. Now, outside
// the front.
std::chrono::steady_clock::time_point FrontRequestStart();
// Closes the connection after this answer (its body may be unread, or it was refused).
void FrontCloseAfterAnswer();

}  // namespace ironfit

#endif  // IRONFIT_SERVICE_HTTP_FRONT_H_
