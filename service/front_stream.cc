#include "service/front_stream.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>

namespace ironfit {
namespace {

using Clock = std::chrono::steady_clock;

// Bytes read from the socket at once on a handler thread; may run into a next request.
constexpr std::size_t kReadChunk = 16u << 10;

bool StartsWithNoCase(const std::string& text, std::size_t at, const char* prefix) {
  const std::size_t length = std::strlen(prefix);
  if (text.size() - at < length) return false;
  for (std::size_t i = 0; i < length; ++i) {
    if (std::tolower(static_cast<unsigned char>(text[at + i])) != prefix[i]) return false;
  }
  return true;
}

std::string AddressText(const sockaddr_storage& address, int* port) {
  char text[INET6_ADDRSTRLEN] = "";
  *port = 0;
  if (address.ss_family == AF_INET) {
    const auto* in = reinterpret_cast<const sockaddr_in*>(&address);
    inet_ntop(AF_INET, &in->sin_addr, text, sizeof(text));
    *port = ntohs(in->sin_port);
  } else if (address.ss_family == AF_INET6) {
    const auto* in6 = reinterpret_cast<const sockaddr_in6*>(&address);
    inet_ntop(AF_INET6, &in6->sin6_addr, text, sizeof(text));
    *port = ntohs(in6->sin6_port);
  }
  return text;
}

}  // namespace

HeadInfo ParseHead(const std::string& text, std::size_t head_end) {
  HeadInfo head;
  head.bytes = head_end + 4;
  std::size_t line = text.find("\r\n");  // End of the request line.
  while (line != std::string::npos && line < head_end) {
    const std::size_t start = line + 2;
    ++head.header_lines;
    if (StartsWithNoCase(text, start, "content-length:")) {
      std::size_t at = start + 15;
      while (at < head_end && (text[at] == ' ' || text[at] == '\t')) ++at;
      int64_t value = 0;
      std::size_t digits = 0;
      while (at < head_end && digits < 19 && std::isdigit(static_cast<unsigned char>(text[at]))) {
        value = value * 10 + (text[at++] - '0');
        ++digits;
      }
      head.content_length = digits > 0 ? value : -1;
    } else if (StartsWithNoCase(text, start, "transfer-encoding:")) {
      head.transfer_encoding = true;
    } else if (StartsWithNoCase(text, start, "expect:")) {
      head.expect = true;
    }
    line = text.find("\r\n", start);
  }
  return head;
}

bool WaitReady(int fd, short events, double timeout_s) {
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(timeout_s));
  for (;;) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
    pollfd wait = {fd, events, 0};
    const int ready = poll(&wait, 1, static_cast<int>(std::max<int64_t>(0, left)));
    if (ready < 0 && errno == EINTR) continue;
    return ready > 0;
  }
}

std::string PeerAddress(int fd, std::string* ip, int* port) {
  sockaddr_storage address = {};
  socklen_t length = sizeof(address);
  if (getpeername(fd, reinterpret_cast<sockaddr*>(&address), &length) != 0) {
    *ip = "";
    *port = 0;
  } else {
    *ip = AddressText(address, port);
  }
  return *ip + ":" + std::to_string(*port);
}

void CloseSocket(int fd) {
  shutdown(fd, SHUT_RDWR);
  close(fd);
}

void SendAndClose(int fd, const std::string& bytes) {
  // What the client already sent is read first where it is there at once: closing a socket
  // with unread bytes resets the connection, and the client may then lose the answer.
  char drain[4096];
  for (int i = 0; i < 16 && recv(fd, drain, sizeof(drain), MSG_DONTWAIT) > 0; ++i) {
  }
  send(fd, bytes.data(), bytes.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
  CloseSocket(fd);
}

bool FrontStream::is_readable() const {
  return position_ < buffer_.size() || WaitReady(fd_, POLLIN, timeout_s_);
}

bool FrontStream::is_writable() const { return WaitReady(fd_, POLLOUT, timeout_s_); }

ssize_t FrontStream::read(char* ptr, size_t size) {
  if (position_ == buffer_.size()) {
    buffer_.clear();
    position_ = 0;
    if (!WaitReady(fd_, POLLIN, timeout_s_)) return -1;
    buffer_.resize(kReadChunk);
    ssize_t got;
    do {
      got = recv(fd_, buffer_.data(), buffer_.size(), 0);
    } while (got < 0 && errno == EINTR);
    buffer_.resize(got > 0 ? static_cast<std::size_t>(got) : 0);
    if (got <= 0) return got;
  }
  const std::size_t n = std::min(size, buffer_.size() - position_);
  std::memcpy(ptr, buffer_.data() + position_, n);
  position_ += n;
  consumed_ += n;
  return static_cast<ssize_t>(n);
}

ssize_t FrontStream::write(const char* ptr, size_t size) {
  for (;;) {
    if (!WaitReady(fd_, POLLOUT, timeout_s_)) return -1;
    const ssize_t sent = send(fd_, ptr, size, MSG_NOSIGNAL);
    if (sent < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)) continue;
    return sent;
  }
}

void FrontStream::get_remote_ip_and_port(std::string& ip, int& port) const {
  PeerAddress(fd_, &ip, &port);
}

void FrontStream::get_local_ip_and_port(std::string& ip, int& port) const {
  sockaddr_storage address = {};
  socklen_t length = sizeof(address);
  ip.clear();
  port = 0;
  if (getsockname(fd_, reinterpret_cast<sockaddr*>(&address), &length) == 0) {
    ip = AddressText(address, &port);
  }
}

}  // namespace ironfit
