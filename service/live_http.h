// The live session's web server (`ironfit live --http=HOST:PORT`): the page of
// report/live_page.h, the latest snapshot, and a stream of snapshots as server-sent events.
#ifndef IRONFIT_SERVICE_LIVE_HTTP_H_
#define IRONFIT_SERVICE_LIVE_HTTP_H_

#include <memory>
#include <string>

#include "common/status.h"

namespace ironfit {

// Serves, on its own threads (cpp-httplib's pool):
//   GET /          the live page (text/html)
//   GET /snapshot  the latest published snapshot (application/json; 503 before the first)
//   GET /events    text/event-stream: the latest snapshot at once, then each newer one as
//                  `data: <json>`, and a keep-alive comment after ~10 s of silence.
// A slow client is never queued to: each stream sends only the newest snapshot when it can
// write, skipping those published meanwhile. At most kMaxEventStreams streams at once (each
// holds a worker thread; the rest of the pool stays free for the page and /snapshot).
// Publish may be called from any thread; Stop lets each open stream send its last chunk (it
// waits at most 250 ms for them) and then ends the server.
class LiveHttpServer {
 public:
  static constexpr int kMaxEventStreams = 4;

  explicit LiveHttpServer(std::string title = "ironfit live");
  ~LiveHttpServer();  // Stops.
  LiveHttpServer(const LiveHttpServer&) = delete;
  LiveHttpServer& operator=(const LiveHttpServer&) = delete;

  // Binds HOST:PORT (port 0: any free port; port() says which) and starts serving. Whether a
  // non-loopback HOST is wise is the caller's to say: it is bound as given. BadInput when the
  // address cannot be bound or the server is already started.
  Status Start(const std::string& host, int port);
  // The newest snapshot, one JSON document (newlines in it are allowed: each line is sent as a
  // `data:` line of the same event).
  void Publish(std::string snapshot_json);
  // Ends the streams and the server, and waits for its threads. Idempotent.
  void Stop();
  // The bound port, 0 before Start.
  int port() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace ironfit

#endif  // IRONFIT_SERVICE_LIVE_HTTP_H_
