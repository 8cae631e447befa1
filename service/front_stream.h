// The pieces of the front (service/http_front.h) that work on one connection: the Stream that
// replays the bytes the loop already read and then reads the socket, what the front needs to
// know of a request head, and the socket calls with their timeouts.
#ifndef IRONFIT_SERVICE_FRONT_STREAM_H_
#define IRONFIT_SERVICE_FRONT_STREAM_H_

#include <sys/types.h>

#include <cstddef>
#include <cstdint>
#include <string>

// Last: see calibration_service.h.
#include <httplib.h>

namespace ironfit {

// A request head as the front sees it: where it ends and what says how long its body is.
struct HeadInfo {
  std::size_t bytes = 0;        // The request line and headers, the blank line included.
  int header_lines = 0;         // Lines after the request line.
  int64_t content_length = -1;  // -1: none, or not a number (httplib refuses it).
  bool transfer_encoding = false;
  bool expect = false;  // Expect: 100-continue (the client waits before it sends the body).
};
// `text` holds a whole head (it ends at the first "\r\n\r\n", which the caller found).
HeadInfo ParseHead(const std::string& text, std::size_t head_end);

// Waits until `fd` is ready for `events` (POLLIN, POLLOUT), at most timeout_s.
bool WaitReady(int fd, short events, double timeout_s);
// "ip:port" of the peer, for logs.
std::string PeerAddress(int fd, std::string* ip, int* port);
// Sends what fits without waiting, then closes: the answers the loop gives by itself.
void SendAndClose(int fd, const std::string& bytes);
// Shuts the connection down and closes it (what is unread is dropped).
void CloseSocket(int fd);

// Both ends of a connection, found once when it is accepted rather than by two system calls
// for every request (httplib asks for them per request).
struct SocketAddresses {
  std::string remote;  // "ip:port", for the log.
  std::string remote_ip;
  int remote_port = 0;
  std::string local_ip;
  int local_port = 0;
};
SocketAddresses AddressesOf(int fd);

// Writes: an answer's head that announces a Content-Length, when it is the stream's first write,
// is held and sent in one send() with the body httplib writes next (httplib writes them
// separately: two sends, two segments, and a second wake-up of the client for every answer).
// Anything else is sent at once, and a held head is sent before any read, when httplib asks
// is_writable (a content provider may wait) and by Flush, so a head without a body (HEAD,
// 100 Continue, a chunked stream's) never waits.
class FrontStream : public httplib::Stream {
 public:
  FrontStream(int fd, std::string buffered, double timeout_s, const SocketAddresses* addresses)
      : fd_(fd), buffer_(std::move(buffered)), timeout_s_(timeout_s), addresses_(addresses) {}

  bool is_readable() const override;
  bool is_writable() const override;
  ssize_t read(char* ptr, size_t size) override;
  ssize_t write(const char* ptr, size_t size) override;
  void get_remote_ip_and_port(std::string& ip, int& port) const override;
  void get_local_ip_and_port(std::string& ip, int& port) const override;
  int socket() const override { return fd_; }

  // Sends a held head; false when it could not be sent (the connection is then lost).
  bool Flush() const;

  // Bytes handed to httplib so far, the head included.
  std::size_t consumed() const { return consumed_; }
  // What was read from the socket and not handed on: the start of a next (pipelined) request.
  std::string TakeUnread() { return buffer_.substr(position_); }

 private:
  const int fd_;
  std::string buffer_;
  std::size_t position_ = 0;
  std::size_t consumed_ = 0;
  const double timeout_s_;
  // The connection's. Read only by get_*_ip_and_port, while the request is processed: the loop
  // may free the connection once the handler has given it back, before the stream is gone.
  const SocketAddresses* const addresses_;
  // An answer's head, waiting for its body; mutable: the const is_writable sends it.
  mutable std::string held_;
  bool wrote_ = false;  // Anything written yet: only a first write is held.
};

}  // namespace ironfit

#endif  // IRONFIT_SERVICE_FRONT_STREAM_H_
