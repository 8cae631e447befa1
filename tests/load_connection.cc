#include "tests/load_connection.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <strings.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>

namespace ironfit {
namespace {

// A send or receive without progress for this long fails (httplib's client had the same for
// reads and writes; its connect's 5 s does not apply on loopback, where a connect is at once).
constexpr int kTimeoutSeconds = 60;
constexpr std::chrono::milliseconds kIdleLook(50);
constexpr std::size_t kMostHeadBytes = 64 * 1024;

// The value of header `name` (lower case, with its colon) in `head`, or nullptr.
const char* HeaderValue(const std::string& head, const char* name) {
  const std::size_t length = std::strlen(name);
  for (std::size_t line = head.find("\r\n"); line != std::string::npos;
       line = head.find("\r\n", line + 2)) {
    const char* start = head.c_str() + line + 2;
    if (strncasecmp(start, name, length) != 0) continue;
    start += length;
    while (*start == ' ' || *start == '\t') ++start;
    return start;
  }
  return nullptr;
}

}  // namespace

bool LoadConnection::Connect() {
  socket_ = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (socket_ < 0) return false;
  const int one = 1;
  setsockopt(socket_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
  const timeval timeout = {kTimeoutSeconds, 0};
  setsockopt(socket_, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof(timeout));
  setsockopt(socket_, SOL_SOCKET, SO_SNDTIMEO, &timeout, sizeof(timeout));
  sockaddr_in address = {};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<uint16_t>(port_));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (connect(socket_, reinterpret_cast<const sockaddr*>(&address), sizeof(address)) != 0) {
    Close();
    return false;
  }
  return true;
}

void LoadConnection::Close() {
  if (socket_ >= 0) close(socket_);
  socket_ = -1;
  buffer_.clear();
}

bool LoadConnection::SendAll(const std::string& bytes) {
  for (std::size_t sent = 0; sent < bytes.size();) {
    const ssize_t n = send(socket_, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    sent += static_cast<std::size_t>(n);
  }
  return true;
}

bool LoadConnection::ReceiveAtLeast(std::size_t size) {
  char chunk[16384];
  while (buffer_.size() < size) {
    const ssize_t n = recv(socket_, chunk, sizeof(chunk), 0);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    buffer_.append(chunk, static_cast<std::size_t>(n));
  }
  return true;
}

bool LoadConnection::ReadAnswer(int* status, std::string* answer) {
  std::size_t head_end;
  while ((head_end = buffer_.find("\r\n\r\n")) == std::string::npos) {
    if (buffer_.size() > kMostHeadBytes || !ReceiveAtLeast(buffer_.size() + 1)) return false;
  }
  const std::string head = buffer_.substr(0, head_end + 2);  // With its last line's end.
  buffer_.erase(0, head_end + 4);
  if (head.compare(0, 7, "HTTP/1.") != 0 || head.size() < 12) return false;
  *status = std::atoi(head.c_str() + 9);
  const char* connection = HeaderValue(head, "connection:");
  const bool closes = connection != nullptr && strncasecmp(connection, "close", 5) == 0;
  const char* length = HeaderValue(head, "content-length:");
  if (length != nullptr) {
    const std::size_t bytes = std::strtoull(length, nullptr, 10);
    if (!ReceiveAtLeast(bytes)) return false;
    answer->assign(buffer_, 0, bytes);
    buffer_.erase(0, bytes);
  } else if (HeaderValue(head, "transfer-encoding:") != nullptr) {
    return false;  // The service answers a POST with a length; chunks are not read here.
  } else {
    // Framed by the connection's end: only a clean end (not a reset or the timeout) ends it.
    char chunk[16384];
    for (;;) {
      const ssize_t n = recv(socket_, chunk, sizeof(chunk), 0);
      if (n > 0) {
        buffer_.append(chunk, static_cast<std::size_t>(n));
      } else if (n == 0) {
        break;
      } else if (errno != EINTR) {
        return false;
      }
    }
    *answer = std::move(buffer_);
    Close();
  }
  if (closes) Close();
  return true;
}

bool LoadConnection::Post(const std::string& target, const std::string& body, int* status,
                          std::string* answer) {
  // A connection idle for a while may have been closed by the server's keep-alive timeout (after
  // an answer of its own, such as a 408): one look, without waiting, before it is used again, as
  // httplib's client looks before every request. Not between a load's back-to-back requests.
  if (socket_ >= 0 && std::chrono::steady_clock::now() - last_answer_ > kIdleLook) {
    char byte;
    const ssize_t n = recv(socket_, &byte, 1, MSG_PEEK | MSG_DONTWAIT);
    if (n >= 0 || (errno != EAGAIN && errno != EWOULDBLOCK)) Close();
  }
  if (socket_ < 0 && !Connect()) return false;
  std::string request = "POST " + target +
                        " HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: text/csv\r\n"
                        "Content-Length: " +
                        std::to_string(body.size()) + "\r\n\r\n";
  request += body;
  const bool answered = SendAll(request) && ReadAnswer(status, answer);
  last_answer_ = std::chrono::steady_clock::now();
  if (!answered) Close();
  return answered;
}

}  // namespace ironfit
