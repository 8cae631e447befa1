#include "service/http_front.h"

#include <fcntl.h>
#include <glog/logging.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/epoll.h>
#include <sys/eventfd.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <deque>
#include <mutex>
#include <set>
#include <thread>
#include <unordered_map>
#include <utility>
#include <vector>

// Last: see calibration_service.h.
#include "common/count_newlines.h"
#include "service/front_stream.h"

namespace ironfit {
namespace {

using Clock = std::chrono::steady_clock;

thread_local bool in_front = false;
thread_local Clock::time_point request_start;
thread_local bool close_after_answer = false;

Clock::duration Seconds(double seconds) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
}

// httplib's request handling, reached from outside: process_request is protected.
class FrontServer : public httplib::Server {
 public:
  bool Process(httplib::Stream& stream, bool close_connection, bool* client_closes) {
    bool connection_closed = false;
    const bool written = process_request(stream, close_connection, connection_closed, nullptr);
    *client_closes = connection_closed;
    return written;
  }
};

// One connection while the loop holds it (or a handler, for one request).
struct Connection {
  int fd = -1;
  std::string bytes;  // Read and not yet handled: the head so far, maybe more.
  Clock::time_point start;
  Clock::time_point deadline;
  bool idle = false;         // Keep-alive, no byte of a next request yet.
  std::size_t whole = 0;     // Bytes of head and body to wait for; 0 while the head is read.
  std::size_t scanned = 0;   // Bytes already searched for the end of the head.
  std::size_t newlines = 0;  // '\n' in those bytes.
  HeadInfo head;             // Parsed by Scan once the head is whole; the handler reads it.
  int requests = 0;          // Answered on this connection.
  SocketAddresses addresses;
};

std::string CannedAnswer(int status, const char* reason, const std::string& message,
                         const std::string& extra_header) {
  std::string body = "{\"error\": \"" + message + "\"}\n";
  return "HTTP/1.1 " + std::to_string(status) + " " + reason +
         "\r\nContent-Type: application/json\r\nContent-Length: " + std::to_string(body.size()) +
         "\r\n" + extra_header + "Connection: close\r\n\r\n" + body;
}

}  // namespace

Status FrontOptions::Check() const {
  if (max_connections < 1 || max_connections > 100000) {
    return Status::BadInput("--max_connections must be 1 to 100000");
  }
  if (!(head_timeout_s > 0.0 && head_timeout_s <= 3600.0)) {
    return Status::BadInput("--head_timeout_s must be more than 0 and at most 3600 seconds");
  }
  if (!(keep_alive_s > 0.0 && keep_alive_s <= 3600.0)) {
    return Status::BadInput("--keep_alive_s must be more than 0 and at most 3600 seconds");
  }
  if (max_header_count < 1 || max_header_count > 10000) {
    return Status::BadInput("--max_header_count must be 1 to 10000");
  }
  if (max_header_bytes < 256 || max_header_bytes > (std::size_t{16} << 20)) {
    return Status::BadInput("--max_header_bytes must be 256 to 16777216");
  }
  return Status::Ok();
}

class HttpFront::Loop {
 public:
  Loop(const FrontOptions& options, FrontAnswerLog log) : options_(options), log_(std::move(log)) {
    wake_fd_ = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
    epoll_fd_ = epoll_create1(EPOLL_CLOEXEC);
    PCHECK(wake_fd_ >= 0 && epoll_fd_ >= 0) << "eventfd, epoll";
  }
  ~Loop() {
    for (auto& [fd, connection] : waiting_) CloseSocket(fd);
    if (listen_fd_ >= 0) close(listen_fd_);
    close(epoll_fd_);
    close(wake_fd_);
  }

  int Listen(const std::string& host, int port);
  void Run();
  void Stop() {
    stopping_ = true;
    Wake();
  }
  int open() const { return open_.load(); }
  FrontServer server;

 private:
  void Wake() {
    const uint64_t one = 1;
    if (::write(wake_fd_, &one, sizeof(one)) < 0) {
    }
  }
  void Accept();
  void Read(int fd);
  // Looks for the end of the head; hands a whole one on, refuses one over the caps.
  void Scan(std::unique_ptr<Connection>& connection);
  void Dispatch(int fd);  // To a handler thread.
  void Watch(std::unique_ptr<Connection> connection);
  std::unique_ptr<Connection> Unwatch(int fd);
  void SetDeadline(Connection* connection, Clock::time_point deadline);
  void Refuse(std::unique_ptr<Connection> connection, int status, const char* reason,
              const std::string& message);
  void Expire();
  void TakeReturned();
  void CloseEverythingWaiting();
  void Handlers();
  void Handle(std::unique_ptr<Connection> connection);
  void Closed() { --open_; }
  int NextTimeoutMs() const;

  const FrontOptions options_;
  const FrontAnswerLog log_;
  int listen_fd_ = -1, epoll_fd_ = -1, wake_fd_ = -1;
  std::atomic<bool> stopping_{false};
  std::atomic<int> open_{0};
  bool accept_paused_ = false;
  Clock::time_point accept_resume_;
  // The loop thread's own: connections waiting for (more of) a head, by deadline.
  std::unordered_map<int, std::unique_ptr<Connection>> waiting_;
  std::set<std::pair<Clock::time_point, int>> deadlines_;
  // Shared with the handler threads.
  std::mutex mutex_;
  // A handler thread waiting for work. The most recently idle one is woken first: its stack and
  // its allocator's memory are still in the cache. Waking them in turn (one condition for all)
  // spread 8 clients' requests over all 32 threads, and a service request took 2.5 % more CPU.
  struct IdleHandler {
    std::condition_variable wake;
    bool listed = false;  // In idle_handlers_.
  };
  std::vector<IdleHandler*> idle_handlers_;            // The most recently idle last.
  std::deque<std::unique_ptr<Connection>> queue_;      // Whole heads, to handle.
  std::vector<std::unique_ptr<Connection>> returned_;  // Kept alive, back to the loop.
  int in_handlers_ = 0;                                // Queued or being handled.
  bool handlers_done_ = false;
};

int HttpFront::Loop::Listen(const std::string& host, int port) {
  // Every connection is a descriptor: the soft limit (often 1,024) up to the hard one.
  rlimit files = {};
  if (getrlimit(RLIMIT_NOFILE, &files) == 0 && files.rlim_cur < files.rlim_max) {
    files.rlim_cur = files.rlim_max;
    setrlimit(RLIMIT_NOFILE, &files);
  }
  if (getrlimit(RLIMIT_NOFILE, &files) == 0 &&
      files.rlim_cur < static_cast<rlim_t>(options_.max_connections) + 64) {
    LOG(WARNING) << "only " << files.rlim_cur << " open files allowed (ulimit -n) for "
                 << options_.max_connections << " connections (--max_connections)";
  }
  addrinfo hints = {};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE;
  addrinfo* found = nullptr;
  if (getaddrinfo(host.c_str(), std::to_string(port).c_str(), &hints, &found) != 0) return -1;
  for (addrinfo* a = found; a != nullptr && listen_fd_ < 0; a = a->ai_next) {
    const int fd = socket(a->ai_family, a->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (fd < 0) continue;
    // Not SO_REUSEPORT: a second server on the same port must fail, not split the stations.
    const int on = 1;
    setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &on, sizeof(on));
    if (bind(fd, a->ai_addr, a->ai_addrlen) == 0 && listen(fd, SOMAXCONN) == 0) {
      listen_fd_ = fd;
    } else {
      close(fd);
    }
  }
  freeaddrinfo(found);
  if (listen_fd_ < 0) return -1;
  sockaddr_storage address = {};
  socklen_t length = sizeof(address);
  getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&address), &length);
  return address.ss_family == AF_INET6 ? ntohs(reinterpret_cast<sockaddr_in6*>(&address)->sin6_port)
                                       : ntohs(reinterpret_cast<sockaddr_in*>(&address)->sin_port);
}

int HttpFront::Loop::NextTimeoutMs() const {
  Clock::time_point next = Clock::time_point::max();
  if (!deadlines_.empty()) next = deadlines_.begin()->first;
  if (accept_paused_) next = std::min(next, accept_resume_);
  if (next == Clock::time_point::max()) return -1;
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(next - Clock::now());
  return static_cast<int>(std::clamp<int64_t>(ms.count() + 1, 0, 60000));
}

void HttpFront::Loop::Run() {
  std::vector<std::thread> threads;
  for (int i = 0; i < options_.handler_threads; ++i) threads.emplace_back([this] { Handlers(); });
  epoll_event event = {};
  event.events = EPOLLIN;
  event.data.fd = wake_fd_;
  epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, wake_fd_, &event);
  event.data.fd = listen_fd_;
  epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, listen_fd_, &event);
  std::vector<epoll_event> events(256);
  for (;;) {
    if (stopping_ && listen_fd_ >= 0) {
      // New connections are refused by the kernel from now on, and those that were waiting
      // for a head (idle, or slow) are closed: only requests whose heads came are answered.
      close(listen_fd_);
      listen_fd_ = -1;
      CloseEverythingWaiting();
    }
    if (stopping_) {
      TakeReturned();
      std::lock_guard<std::mutex> lock(mutex_);
      if (in_handlers_ == 0 && returned_.empty()) break;
    }
    if (accept_paused_ && Clock::now() >= accept_resume_ && listen_fd_ >= 0) {
      accept_paused_ = false;
      event.data.fd = listen_fd_;
      epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, listen_fd_, &event);
    }
    const int ready =
        epoll_wait(epoll_fd_, events.data(), static_cast<int>(events.size()), NextTimeoutMs());
    for (int i = 0; i < ready; ++i) {
      const int fd = events[i].data.fd;
      if (fd == wake_fd_) {
        uint64_t count = 0;
        if (::read(wake_fd_, &count, sizeof(count)) < 0) {
        }
        TakeReturned();
      } else if (fd == listen_fd_) {
        Accept();
      } else {
        Read(fd);
      }
    }
    Expire();
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    handlers_done_ = true;
    for (IdleHandler* idle : idle_handlers_) idle->wake.notify_one();
  }
  for (std::thread& thread : threads) thread.join();
}

void HttpFront::Loop::Accept() {
  for (;;) {
    const int fd = accept4(listen_fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) {
      if (errno == EINTR || errno == ECONNABORTED) continue;
      if (errno == EMFILE || errno == ENFILE || errno == ENOBUFS || errno == ENOMEM) {
        // Out of descriptors: the listening socket stays readable, so stop watching it for a
        // moment instead of spinning; the kernel holds the connections in its backlog.
        LOG(WARNING) << "accept: " << std::strerror(errno) << "; accepting again in 100 ms";
        epoll_ctl(epoll_fd_, EPOLL_CTL_DEL, listen_fd_, nullptr);
        accept_paused_ = true;
        accept_resume_ = Clock::now() + std::chrono::milliseconds(100);
      }
      return;
    }
    const Clock::time_point now = Clock::now();
    auto connection = std::make_unique<Connection>();
    connection->fd = fd;
    connection->addresses = AddressesOf(fd);
    if (open_.load() >= options_.max_connections) {
      const std::string message = "more than " + std::to_string(options_.max_connections) +
                                  " connections are open (--max_connections); try again";
      SendAndClose(fd,
                   CannedAnswer(503, "Service Unavailable", message,
                                "Retry-After: " + std::to_string(options_.retry_after_s) + "\r\n"));
      if (log_) log_(503, 0.0, connection->addresses.remote);
      continue;
    }
    ++open_;
    // httplib writes an answer's headers and body separately; with Nagle's algorithm the body
    // would wait for the client's delayed ACK (40 ms on Linux) on every request.
    const int on = 1;
    setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &on, sizeof(on));
    connection->start = now;
    connection->deadline = now + Seconds(options_.head_timeout_s);
    Watch(std::move(connection));
  }
}

void HttpFront::Loop::Watch(std::unique_ptr<Connection> connection) {
  const int fd = connection->fd;
  epoll_event event = {};
  event.events = EPOLLIN | EPOLLRDHUP;
  event.data.fd = fd;
  epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, fd, &event);
  deadlines_.insert({connection->deadline, fd});
  auto& slot = waiting_[fd];
  slot = std::move(connection);
  if (!slot->bytes.empty()) Scan(slot);  // A pipelined request came with the last one.
}

std::unique_ptr<Connection> HttpFront::Loop::Unwatch(int fd) {
  auto it = waiting_.find(fd);
  std::unique_ptr<Connection> connection = std::move(it->second);
  waiting_.erase(it);
  deadlines_.erase({connection->deadline, fd});
  epoll_ctl(epoll_fd_, EPOLL_CTL_DEL, fd, nullptr);
  return connection;
}

void HttpFront::Loop::SetDeadline(Connection* connection, Clock::time_point deadline) {
  deadlines_.erase({connection->deadline, connection->fd});
  connection->deadline = deadline;
  deadlines_.insert({deadline, connection->fd});
}

void HttpFront::Loop::Read(int fd) {
  auto it = waiting_.find(fd);
  if (it == waiting_.end()) return;
  Connection* connection = it->second.get();
  // Never more than one byte past the cap (a head that long is refused anyway), nor past the
  // end of a small body the loop waits for.
  const std::size_t cap = connection->whole > 0 ? connection->whole : options_.max_header_bytes + 1;
  char buffer[16384];
  const std::size_t room =
      std::min(sizeof(buffer), cap - std::min(cap - 1, connection->bytes.size()));
  const ssize_t got = recv(fd, buffer, room, 0);
  if (got < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)) return;
  if (got <= 0) {  // The client closed, or the connection failed: nothing to answer.
    Unwatch(fd);
    CloseSocket(fd);
    Closed();
    return;
  }
  if (connection->idle) {
    // A keep-alive connection's next request: its time starts at its first byte.
    connection->idle = false;
    connection->start = Clock::now();
    SetDeadline(connection, connection->start + Seconds(options_.head_timeout_s));
  }
  std::string& bytes = connection->bytes;
  const std::size_t needed = bytes.size() + static_cast<std::size_t>(got);
  if (needed > bytes.capacity()) {
    bytes.reserve(std::min(cap, std::max(needed, 2 * bytes.capacity())));
  }
  bytes.append(buffer, static_cast<std::size_t>(got));
  Scan(it->second);
}

void HttpFront::Loop::Scan(std::unique_ptr<Connection>& slot) {
  Connection* connection = slot.get();
  const std::string& bytes = connection->bytes;
  if (connection->whole > 0) {
    if (bytes.size() >= connection->whole) Dispatch(connection->fd);
    return;
  }
  const std::size_t from = connection->scanned >= 3 ? connection->scanned - 3 : 0;
  const std::size_t end = bytes.find("\r\n\r\n", from);
  const std::size_t limit = end == std::string::npos ? bytes.size() : end + 2;
  if (limit > connection->scanned) {
    connection->newlines += CountNewlines(
        std::string_view(bytes).substr(connection->scanned, limit - connection->scanned));
    connection->scanned = limit;
  }
  const int fd = connection->fd;
  // Lines after the request line; the blank line that ends the head is not one.
  if (connection->newlines > static_cast<std::size_t>(options_.max_header_count) + 1) {
    return Refuse(Unwatch(fd), 431, "Request Header Fields Too Large",
                  "more than " + std::to_string(options_.max_header_count) +
                      " header lines (--max_header_count)");
  }
  if ((end == std::string::npos ? bytes.size() : end + 4) > options_.max_header_bytes) {
    return Refuse(Unwatch(fd), 431, "Request Header Fields Too Large",
                  "the request line and headers are larger than " +
                      std::to_string(options_.max_header_bytes) + " bytes (--max_header_bytes)");
  }
  if (end == std::string::npos) return;
  // A small body is waited for here too, so that a client sending it slowly holds no handler
  // thread either (a 2,000-sample CSV is 28 KB). A larger one, or one that waits for
  // "100 Continue", is read on the handler thread within --request_timeout_s.
  connection->head = ParseHead(bytes, end);
  const HeadInfo& head = connection->head;
  const std::size_t body_bytes =
      static_cast<std::size_t>(std::max<int64_t>(0, head.content_length));
  if (!head.transfer_encoding && !head.expect && body_bytes <= options_.loop_body_bytes &&
      bytes.size() < head.bytes + body_bytes) {
    connection->whole = head.bytes + body_bytes;
    SetDeadline(connection, connection->start + Seconds(options_.io_timeout_s));
    return;
  }
  Dispatch(fd);
}

void HttpFront::Loop::Dispatch(int fd) {
  std::unique_ptr<Connection> whole = Unwatch(fd);
  std::lock_guard<std::mutex> lock(mutex_);
  ++in_handlers_;
  queue_.push_back(std::move(whole));
  if (!idle_handlers_.empty()) {
    // Under the lock: a handler that is not listed may return, and its condition go with it.
    IdleHandler* idle = idle_handlers_.back();
    idle_handlers_.pop_back();
    idle->listed = false;
    idle->wake.notify_one();
  }
}

void HttpFront::Loop::Refuse(std::unique_ptr<Connection> connection, int status, const char* reason,
                             const std::string& message) {
  SendAndClose(connection->fd, CannedAnswer(status, reason, message, ""));
  Closed();
  if (log_) {
    log_(status, std::chrono::duration<double>(Clock::now() - connection->start).count(),
         connection->addresses.remote);
  }
}

void HttpFront::Loop::Expire() {
  const Clock::time_point now = Clock::now();
  while (!deadlines_.empty() && deadlines_.begin()->first <= now) {
    std::unique_ptr<Connection> connection = Unwatch(deadlines_.begin()->second);
    if (connection->idle) {  // Kept alive and not used again: closed without a word.
      CloseSocket(connection->fd);
      Closed();
      continue;
    }
    char seconds[32];
    const bool body = connection->whole > 0;
    std::snprintf(seconds, sizeof(seconds), "%g",
                  body ? options_.io_timeout_s : options_.head_timeout_s);
    Refuse(std::move(connection), 408, "Request Timeout",
           std::string(body ? "the request took longer than "
                            : "the request line and headers "
                              "took longer than ") +
               seconds + (body ? " s (--request_timeout_s)" : " s (--head_timeout_s)"));
  }
}

void HttpFront::Loop::TakeReturned() {
  std::vector<std::unique_ptr<Connection>> back;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    back.swap(returned_);
  }
  for (std::unique_ptr<Connection>& connection : back) {
    if (stopping_) {
      CloseSocket(connection->fd);
      Closed();
    } else {
      Watch(std::move(connection));
    }
  }
}

void HttpFront::Loop::CloseEverythingWaiting() {
  for (auto& [fd, connection] : waiting_) {
    epoll_ctl(epoll_fd_, EPOLL_CTL_DEL, fd, nullptr);
    CloseSocket(fd);
    Closed();
  }
  waiting_.clear();
  deadlines_.clear();
}

void HttpFront::Loop::Handlers() {
  IdleHandler self;
  for (;;) {
    std::unique_ptr<Connection> connection;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      while (!handlers_done_ && queue_.empty()) {
        if (!self.listed) idle_handlers_.push_back(&self);
        self.listed = true;
        self.wake.wait(lock);
      }
      if (self.listed) {  // Woken otherwise than by Dispatch (stopping, or spuriously).
        idle_handlers_.erase(std::find(idle_handlers_.begin(), idle_handlers_.end(), &self));
        self.listed = false;
      }
      if (queue_.empty()) return;
      connection = std::move(queue_.front());
      queue_.pop_front();
    }
    Handle(std::move(connection));
    Wake();
  }
}

void HttpFront::Loop::Handle(std::unique_ptr<Connection> connection) {
  const HeadInfo head = connection->head;  // Scan's: every connection handled passed it.
  FrontStream stream(connection->fd, std::move(connection->bytes), options_.io_timeout_s,
                     &connection->addresses);
  in_front = true;
  request_start = connection->start;
  close_after_answer = false;
  const bool last = stopping_ || ++connection->requests >= options_.max_requests_per_connection;
  bool client_closes = false;
  const bool processed = server.Process(stream, last, &client_closes);
  const bool written = stream.Flush() && processed;  // The head of an answer without a body.
  // Kept only when the next byte is a next request's: the body was read to its end (a chunked
  // one, rare from a station, is not followed), and the routes did not ask to close.
  const bool body_read =
      !head.transfer_encoding &&
      stream.consumed() >=
          head.bytes + static_cast<std::size_t>(std::max<int64_t>(0, head.content_length));
  const bool keep =
      written && !last && !client_closes && !close_after_answer && body_read && !stopping_;
  in_front = false;
  if (keep) {
    connection->bytes = stream.TakeUnread();
    connection->idle = connection->bytes.empty();
    connection->start = Clock::now();
    connection->scanned = connection->newlines = connection->whole = 0;
    connection->deadline = connection->start + Seconds(connection->idle ? options_.keep_alive_s
                                                                        : options_.head_timeout_s);
  } else {
    CloseSocket(connection->fd);
    Closed();
  }
  std::lock_guard<std::mutex> lock(mutex_);
  --in_handlers_;
  if (keep) returned_.push_back(std::move(connection));
}

HttpFront::HttpFront(const FrontOptions& options, FrontAnswerLog log)
    : loop_(std::make_unique<Loop>(options, std::move(log))) {}
HttpFront::~HttpFront() = default;
httplib::Server* HttpFront::server() { return &loop_->server; }
int HttpFront::Listen(const std::string& host, int port) { return loop_->Listen(host, port); }
void HttpFront::Run() { loop_->Run(); }
void HttpFront::Stop() { loop_->Stop(); }
int HttpFront::open_connections() const { return loop_->open(); }

Clock::time_point FrontRequestStart() { return in_front ? request_start : Clock::now(); }
void FrontCloseAfterAnswer() { close_after_answer = true; }

}  // namespace ironfit
