// The live session's web server: cpp-httplib (as `ironfit serve` uses it, service/serve.cc),
// with the event stream written by a chunked content provider that waits on a condition
// variable for a newer snapshot, so that a stream costs nothing between snapshots and Stop
// wakes every stream at once. Server-sent events rather than WebSocket: the page only listens,
// the browser reconnects by itself, and httplib has no WebSocket server in Debian 12's 0.11.
#include "service/live_http.h"

#include <signal.h>
#include <sys/socket.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <string_view>
#include <thread>

#include "report/live_page.h"

// Last: see calibration_service.h.
#include <httplib.h>

namespace ironfit {
namespace {

using Clock = std::chrono::steady_clock;

// A comment line after this much silence keeps proxies and the browser from closing the stream
// and lets a stream notice a client that has gone (the write fails).
constexpr auto kKeepAliveInterval = std::chrono::seconds(10);
// How long Stop waits for open streams to send their last chunk; a client whose socket is full
// cannot hold it longer (its stream then ends without that chunk).
constexpr auto kStreamsEndWithin = std::chrono::milliseconds(250);
// The first bytes of a stream: how soon the browser reconnects after an error, and a comment
// so that the browser sees the stream open before the first snapshot.
constexpr std::string_view kStreamStart = "retry: 2000\n: ironfit live\n\n";
constexpr std::string_view kKeepAliveComment = ": keep-alive\n\n";
// How long a stuck client can hold a worker (and so Stop): reading its request, idle between
// requests, and taking our bytes.
constexpr int kSocketTimeoutS = 1;

// One event of the stream: each line of the JSON as a `data:` line (the event-stream format
// joins them with newlines again), then the blank line that ends the event.
std::string EventOf(const std::string& json) {
  std::string event;
  event.reserve(json.size() + 16);
  std::size_t start = 0;
  while (start <= json.size()) {
    std::size_t end = json.find('\n', start);
    if (end == std::string::npos) end = json.size();
    std::string_view line(json.data() + start, end - start);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    event += "data: ";
    event += line;
    event += '\n';
    start = end + 1;
  }
  event += '\n';
  return event;
}

// What one /events client has been sent.
struct StreamProgress {
  bool started = false;
  std::uint64_t version_sent = 0;
  Clock::time_point last_write = Clock::now();
};

}  // namespace

struct LiveHttpServer::State {
  std::string page;
  httplib::Server server;
  std::thread listener;
  std::atomic<bool> listening_ended{false};
  int port = 0;

  std::mutex mutex;  // Guards everything below.
  std::condition_variable changed;
  std::shared_ptr<const std::string> snapshot;  // The latest JSON, null before the first.
  std::shared_ptr<const std::string> event;     // The same as an event of the stream.
  std::uint64_t version = 0;                    // Publications so far.
  bool stopping = false;
  int streams = 0;

  void Install();
  void StartStream(httplib::Response& response);
  bool SendNext(StreamProgress& progress, httplib::DataSink& sink);
};

void LiveHttpServer::State::Install() {
  server.Get("/", [this](const httplib::Request&, httplib::Response& response) {
    response.set_header("Cache-Control", "no-store");
    response.set_content(page, "text/html; charset=utf-8");
  });
  server.Get("/snapshot", [this](const httplib::Request&, httplib::Response& response) {
    std::shared_ptr<const std::string> latest;
    {
      std::lock_guard<std::mutex> lock(mutex);
      latest = snapshot;
    }
    response.set_header("Cache-Control", "no-store");
    if (latest == nullptr) {
      response.status = 503;
      response.set_content("{\"error\": \"no snapshot yet: no samples have arrived\"}\n",
                           "application/json");
      return;
    }
    response.set_content(*latest, "application/json");
  });
  server.Get("/events", [this](const httplib::Request&, httplib::Response& response) {
    StartStream(response);
  });
}

void LiveHttpServer::State::StartStream(httplib::Response& response) {
  {
    std::lock_guard<std::mutex> lock(mutex);
    if (stopping || streams >= kMaxEventStreams) {
      response.status = 503;
      response.set_content(stopping ? "the live session is stopping\n"
                                    : "too many event streams open (at most " +
                                          std::to_string(kMaxEventStreams) + ")\n",
                           "text/plain");
      return;
    }
    ++streams;
  }
  auto progress = std::make_shared<StreamProgress>();
  response.set_header("Cache-Control", "no-cache");
  response.set_chunked_content_provider(
      "text/event-stream",
      [this, progress](std::size_t, httplib::DataSink& sink) { return SendNext(*progress, sink); },
      [this](bool) {
        std::lock_guard<std::mutex> lock(mutex);
        --streams;
        changed.notify_all();  // Stop waits for the streams to end.
      });
}

// Called by httplib again and again while it returns true: writes one piece (the start, the
// newest snapshot, or a keep-alive comment), waiting for a newer snapshot at most until a
// keep-alive is due. Only the latest snapshot is ever held: a slow client skips the others.
bool LiveHttpServer::State::SendNext(StreamProgress& progress, httplib::DataSink& sink) {
  std::shared_ptr<const std::string> next;
  {
    std::unique_lock<std::mutex> lock(mutex);
    if (progress.started) {
      changed.wait_until(lock, progress.last_write + kKeepAliveInterval,
                         [&] { return stopping || version != progress.version_sent; });
    }
    if (stopping) {
      lock.unlock();
      sink.done();  // The last chunk: the browser sees the stream end, not a broken connection.
      return true;
    }
    if (version != progress.version_sent) {
      next = event;
      progress.version_sent = version;
    }
  }
  std::string_view bytes = next ? std::string_view(*next) : kKeepAliveComment;
  if (!progress.started) {
    progress.started = true;
    if (!sink.write(kStreamStart.data(), kStreamStart.size())) return false;
    if (!next) return true;  // Nothing published yet: wait for it on the next call.
  }
  progress.last_write = Clock::now();
  return sink.write(bytes.data(), bytes.size());
}

LiveHttpServer::LiveHttpServer(std::string title) : state_(std::make_unique<State>()) {
  state_->page = LivePageHtml(title);
  state_->Install();
}

LiveHttpServer::~LiveHttpServer() { Stop(); }

Status LiveHttpServer::Start(const std::string& host, int port) {
  if (host.empty()) return Status::BadInput("--http needs an address, e.g. 127.0.0.1:8090");
  if (port < 0 || port > 65535) {
    return Status::BadInput("--http port " + std::to_string(port) + " is not 0 to 65535");
  }
  {
    std::lock_guard<std::mutex> lock(state_->mutex);
    if (state_->listener.joinable() || state_->stopping) {
      return Status::BadInput("the live page's server was already started");
    }
  }
  // A browser tab closed mid-stream must not end the session: httplib writes with send(2)
  // without MSG_NOSIGNAL, so the write to a closed socket raises SIGPIPE (as in `serve`).
  signal(SIGPIPE, SIG_IGN);
  httplib::Server& server = state_->server;
  // Not httplib's default SO_REUSEPORT, with which a second session on the same port would
  // start without a word and the kernel would split the browsers between the two.
  server.set_socket_options([](socket_t socket) {
    const int on = 1;
    setsockopt(socket, SOL_SOCKET, SO_REUSEADDR, &on, sizeof(on));
  });
  server.set_read_timeout(kSocketTimeoutS, 0);
  server.set_write_timeout(kSocketTimeoutS, 0);
  server.set_keep_alive_timeout(kSocketTimeoutS);
  const int bound =
      port == 0 ? server.bind_to_any_port(host) : (server.bind_to_port(host, port) ? port : -1);
  if (bound < 0) {
    return Status::BadInput("cannot serve the live page on " + host + ":" + std::to_string(port) +
                            " (address in use, or not an address of this host)");
  }
  state_->port = bound;
  State* state = state_.get();
  state->listener = std::thread([state] {
    state->server.listen_after_bind();
    state->listening_ended = true;
  });
  // httplib's stop() does nothing before the listening loop has begun (service/serve.cc): wait
  // for it, so that a Stop right after Start is not lost.
  while (!server.is_running() && !state->listening_ended) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  if (state->listening_ended) {
    state->listener.join();
    return Status::Unavailable("the live page's server stopped as soon as it started");
  }
  return Status::Ok();
}

void LiveHttpServer::Publish(std::string snapshot_json) {
  auto event = std::make_shared<const std::string>(EventOf(snapshot_json));
  auto snapshot = std::make_shared<const std::string>(std::move(snapshot_json));
  {
    std::lock_guard<std::mutex> lock(state_->mutex);
    state_->snapshot = std::move(snapshot);
    state_->event = std::move(event);
    ++state_->version;
  }
  state_->changed.notify_all();
}

void LiveHttpServer::Stop() {
  {
    std::unique_lock<std::mutex> lock(state_->mutex);
    state_->stopping = true;
    state_->changed.notify_all();
    // Each open stream sends its last chunk on its next call (SendNext) and is released: wait
    // for that first. httplib's stop() makes its chunked loop end between two calls, so a stream
    // it caught there ended without the last chunk, and its client saw a broken stream (1 run in
    // 35 on a loaded machine).
    state_->changed.wait_for(lock, kStreamsEndWithin, [this] { return state_->streams == 0; });
  }
  if (!state_->listener.joinable()) return;
  state_->server.stop();
  state_->listener.join();  // listen_after_bind returns once its workers have joined.
}

int LiveHttpServer::port() const { return state_->port; }

}  // namespace ironfit
