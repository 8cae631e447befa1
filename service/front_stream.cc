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
#include <string_view>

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

SocketAddresses AddressesOf(int fd) {
  SocketAddresses addresses;
  addresses.remote = PeerAddress(fd, &addresses.remote_ip, &addresses.remote_port);
  sockaddr_storage address = {};
  socklen_t length = sizeof(address);
  if (getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length) == 0) {
    addresses.local_ip = AddressText(address, &addresses.local_port);
  }
  return addresses;
}

bool FrontStream::is_readable() const {
  return position_ < buffer_.size() || WaitReady(fd_, POLLIN, timeout_s_);
}

bool FrontStream::is_writable() const { return Flush() && WaitReady(fd_, POLLOUT, timeout_s_); }

ssize_t FrontStream::read(char* ptr, size_t size) {
  if (!Flush()) return -1;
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

namespace {

// The whole of `bytes`, waiting (within timeout_s each time) only when the socket is full.
bool SendAll(int fd, const char* bytes, std::size_t size, double timeout_s) {
  while (size > 0) {
    const ssize_t sent = send(fd, bytes, size, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (sent > 0) {
      bytes += sent;
      size -= static_cast<std::size_t>(sent);
    } else if (sent < 0 && errno == EINTR) {
      continue;
    } else if (sent < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      if (!WaitReady(fd, POLLOUT, timeout_s)) return false;
    } else {
      return false;
    }
  }
  return true;
}

// httplib's head of an answer with a body of known length: "HTTP/1.1 ...", one write, ending
// with the blank line. Small: a larger write is sent as it is.
bool IsHeadWithLength(const char* ptr, std::size_t size) {
  constexpr std::size_t kMostHeld = 16u << 10;
  const std::string_view text(ptr, size);
  return size <= kMostHeld && text.substr(0, 7) == "HTTP/1." && text.size() >= 4 &&
         text.substr(text.size() - 4) == "\r\n\r\n" &&
         text.find("\r\nContent-Length: ") != std::string_view::npos;
}

// Bodies up to this size go out in the head's send; a larger one is sent after it, not copied.
constexpr std::size_t kMostJoined = 64u << 10;

}  // namespace

bool FrontStream::Flush() const {
  if (held_.empty()) return true;
  const bool sent = SendAll(fd_, held_.data(), held_.size(), timeout_s_);
  held_.clear();
  return sent;
}

ssize_t FrontStream::write(const char* ptr, size_t size) {
  const bool first = !wrote_;
  wrote_ = true;
  if (first && IsHeadWithLength(ptr, size)) {
    held_.assign(ptr, size);
    return static_cast<ssize_t>(size);
  }
  if (!held_.empty() && size <= kMostJoined) {
    held_.append(ptr, size);
    return Flush() ? static_cast<ssize_t>(size) : -1;
  }
  if (!Flush()) return -1;
  return SendAll(fd_, ptr, size, timeout_s_) ? static_cast<ssize_t>(size) : -1;
}

void FrontStream::get_remote_ip_and_port(std::string& ip, int& port) const {
  ip = addresses_->remote_ip;
  port = addresses_->remote_port;
}

void FrontStream::get_local_ip_and_port(std::string& ip, int& port) const {
  ip = addresses_->local_ip;
  port = addresses_->local_port;
}

}  // namespace ironfit
