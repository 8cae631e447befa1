// One keep-alive HTTP/1.1 connection of the load (service_load.h) to a server on loopback:
// each POST goes out in one send, head and body together, as curl and Python's http.client send
// a small body, and its answer is read with blocking receives. Why not httplib's client: it
// sends the head and the body apart and polls before every send and receive (7 polls, 2 sends
// and 2 receives a request), and the load generator shares the server's two cores, so its own
// system calls were taken from the throughput it measures.
#ifndef IRONFIT_TESTS_LOAD_CONNECTION_H_
#define IRONFIT_TESTS_LOAD_CONNECTION_H_

#include <chrono>
#include <string>

namespace ironfit {

class LoadConnection {
 public:
  explicit LoadConnection(int port) : port_(port) {}
  ~LoadConnection() { Close(); }
  LoadConnection(const LoadConnection&) = delete;
  LoadConnection& operator=(const LoadConnection&) = delete;

  // POSTs `body` (text/csv) to `target` and reads the whole answer. False when the connection
  // failed (refused, reset, closed early, 60 s without progress, an answer it cannot frame);
  // the next call connects again.
  bool Post(const std::string& target, const std::string& body, int* status, std::string* answer);

 private:
  bool Connect();
  void Close();
  bool SendAll(const std::string& bytes);
  // Reads until `buffer_` holds `size` bytes; false at the end of the stream or an error.
  bool ReceiveAtLeast(std::size_t size);
  bool ReadAnswer(int* status, std::string* answer);

  const int port_;
  int socket_ = -1;
  std::string buffer_;                                 // Received and not yet consumed.
  std::chrono::steady_clock::time_point last_answer_;  // When the last request ended.
};

}  // namespace ironfit

#endif  // IRONFIT_TESTS_LOAD_CONNECTION_H_
