// Raw HTTP over loopback for the service's tests (tests/service_test.cc,
// tests/service_front_test.cc): bytes no well-behaved client library would send, and clients
// that send them slowly or not at all.
#ifndef IRONFIT_TESTS_RAW_HTTP_H_
#define IRONFIT_TESTS_RAW_HTTP_H_

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <string>
#include <vector>

namespace ironfit {

// A connected socket to 127.0.0.1:port, or -1.
inline int Connect(int port) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address = {};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<uint16_t>(port));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)) != 0) {
    close(fd);
    return -1;
  }
  return fd;
}

// Writes what the server takes; it may answer and close before reading everything.
inline void SendAll(int fd, const std::string& bytes) {
  for (std::size_t sent = 0; sent < bytes.size();) {
    const ssize_t n = send(fd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) return;
    sent += static_cast<std::size_t>(n);
  }
}

// What the server sends on `fd` until it closes or `timeout_s` passes; *closed says which.
inline std::string ReadUntilClosed(int fd, double timeout_s, bool* closed = nullptr) {
  using Clock = std::chrono::steady_clock;
  const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
  std::string answer;
  char buffer[4096];
  if (closed != nullptr) *closed = false;
  while (Clock::now() < deadline) {
    pollfd wait = {fd, POLLIN, 0};
    if (poll(&wait, 1, 20) <= 0) continue;
    const ssize_t n = recv(fd, buffer, sizeof(buffer), 0);
    if (n <= 0) {
      if (closed != nullptr) *closed = true;
      break;
    }
    answer.append(buffer, static_cast<std::size_t>(n));
  }
  return answer;
}

// Sends `bytes` as they are on a new connection and returns everything the server answers until
// it closes (or `timeout_s` passes).
inline std::string RawExchange(int port, const std::string& bytes, double timeout_s = 10.0) {
  const int fd = Connect(port);
  if (fd < 0) return "";
  SendAll(fd, bytes);
  std::string answer = ReadUntilClosed(fd, timeout_s);
  close(fd);
  return answer;
}

// The status codes of every response in `answer`, in order.
inline std::vector<int> StatusCodes(const std::string& answer) {
  std::vector<int> codes;
  for (std::size_t at = answer.find("HTTP/1.1 "); at != std::string::npos;
       at = answer.find("HTTP/1.1 ", at + 1)) {
    codes.push_back(std::atoi(answer.c_str() + at + 9));
  }
  return codes;
}

}  // namespace ironfit

#endif  // IRONFIT_TESTS_RAW_HTTP_H_
