// The three byte streams of `ironfit live` (io/line_source.h): opening each kind, bounded reads
// split into lines, and bounded writes. Every wait is a poll with a deadline, so that nothing
// blocks forever: reads poll before each read (standard input may be a blocking descriptor we
// must not change, as its file description is shared with the shell), writes poll POLLOUT on
// descriptors opened non-blocking, and connect is a non-blocking connect polled for POLLOUT.
#include "io/line_source.h"

#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <utility>

namespace ironfit {
namespace {

using Clock = std::chrono::steady_clock;

constexpr std::size_t kReadChunkBytes = 4096;
constexpr std::size_t kMaxBytesPerCall = 64 * 1024;

std::string ErrnoText(int error) { return std::strerror(error); }

struct BaudConstant {
  int rate;
  speed_t constant;
};

// The standard rates; Linux's termios defines every one of them (glibc's bits/termios-baud.h).
constexpr BaudConstant kBaudConstants[] = {
    {1200, B1200},       {1800, B1800},       {2400, B2400},       {4800, B4800},
    {9600, B9600},       {19200, B19200},     {38400, B38400},     {57600, B57600},
    {115200, B115200},   {230400, B230400},   {460800, B460800},   {500000, B500000},
    {576000, B576000},   {921600, B921600},   {1000000, B1000000}, {1152000, B1152000},
    {1500000, B1500000}, {2000000, B2000000}, {2500000, B2500000}, {3000000, B3000000},
    {3500000, B3500000}, {4000000, B4000000},
};

std::string SupportedBaudList() {
  std::string list;
  for (const BaudConstant& baud : kBaudConstants) {
    if (!list.empty()) list += ", ";
    list += std::to_string(baud.rate);
  }
  return list;
}

int RemainingMs(Clock::time_point deadline) {
  const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
  return left.count() > 0 ? static_cast<int>(left.count()) : 0;
}

// poll for one descriptor, retried on EINTR until the deadline: the revents, 0 on a timeout,
// -1 on an error (errno set).
int PollUntil(int fd, short events, Clock::time_point deadline) {
  while (true) {
    pollfd entry{fd, events, 0};
    const int ready = poll(&entry, 1, RemainingMs(deadline));
    if (ready > 0) return entry.revents;
    if (ready == 0) return 0;
    if (errno != EINTR) return -1;
  }
}

// Raw 8N1 at `speed`, no flow control: cfmakeraw, CLOCAL (ignore the modem lines) | CREAD,
// VMIN 1 so that a read of a non-blocking port with nothing there is EAGAIN and 0 is a hang-up.
Status ConfigureSerial(int fd, const std::string& path, speed_t speed) {
  termios settings{};
  if (tcgetattr(fd, &settings) != 0) {
    return Status::BadInput("--port=" + path + " is not a serial port (" + ErrnoText(errno) + ")");
  }
  cfmakeraw(&settings);
  settings.c_cflag |= CLOCAL | CREAD;
  settings.c_cflag &= ~(CRTSCTS | CSTOPB | PARENB);
  settings.c_iflag &= ~(IXON | IXOFF | IXANY);
  settings.c_cc[VMIN] = 1;
  settings.c_cc[VTIME] = 0;
  if (cfsetispeed(&settings, speed) != 0 || cfsetospeed(&settings, speed) != 0 ||
      tcsetattr(fd, TCSANOW, &settings) != 0) {
    return Status::BadInput("cannot configure serial port " + path + ": " + ErrnoText(errno));
  }
  return Status::Ok();
}

Status OpenSerial(const LineSourceSpec& spec, int* fd) {
  const BaudConstant* baud = nullptr;
  for (const BaudConstant& candidate : kBaudConstants) {
    if (candidate.rate == spec.baud) baud = &candidate;
  }
  if (baud == nullptr) {
    return Status::BadInput("--baud=" + std::to_string(spec.baud) +
                            " is not a supported rate; supported: " + SupportedBaudList());
  }
  *fd = open(spec.path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (*fd < 0) {
    const int error = errno;
    std::string message = "cannot open serial port " + spec.path + ": " + ErrnoText(error);
    if (error == EACCES) message += " (is the user in the dialout group?)";
    return Status::BadInput(message);
  }
  if (!isatty(*fd)) {
    close(*fd);
    *fd = -1;
    return Status::BadInput("--port=" + spec.path +
                            " is not a serial port (not a terminal device); for a file or FIFO "
                            "use --input=" +
                            spec.path);
  }
  const Status configured = ConfigureSerial(*fd, spec.path, baud->constant);
  if (!configured.ok()) {
    close(*fd);
    *fd = -1;
  }
  return configured;
}

// Standard input is duplicated so that closing the source never closes descriptor 0; a path is
// opened non-blocking, so that a FIFO without a writer yet does not block the open (poll then
// waits for the writer).
Status OpenInput(const LineSourceSpec& spec, int* fd) {
  if (spec.path == "-") {
    *fd = fcntl(0, F_DUPFD_CLOEXEC, 3);
    if (*fd < 0) return Status::BadInput("cannot read standard input: " + ErrnoText(errno));
    return Status::Ok();
  }
  *fd = open(spec.path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (*fd < 0) return Status::BadInput("cannot open " + spec.path + ": " + ErrnoText(errno));
  struct stat info {};
  if (fstat(*fd, &info) == 0 && S_ISDIR(info.st_mode)) {
    close(*fd);
    *fd = -1;
    return Status::BadInput("cannot read " + spec.path + ": it is a directory");
  }
  return Status::Ok();
}

// One non-blocking connect to `address`, waited for up to timeout_ms: 0, or the errno.
int ConnectOne(const addrinfo& address, int timeout_ms, int* fd) {
  *fd = socket(address.ai_family, address.ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC,
               address.ai_protocol);
  if (*fd < 0) return errno;
  int error = 0;
  if (connect(*fd, address.ai_addr, address.ai_addrlen) != 0) {
    error = errno;
    if (error == EINPROGRESS) {
      const auto deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
      const int ready = PollUntil(*fd, POLLOUT, deadline);
      socklen_t length = sizeof(error);
      if (ready == 0) {
        error = ETIMEDOUT;
      } else if (ready < 0) {
        error = errno;
      } else if (getsockopt(*fd, SOL_SOCKET, SO_ERROR, &error, &length) != 0) {
        error = errno;
      }
    }
  }
  if (error != 0) {
    close(*fd);
    *fd = -1;
  }
  return error;
}

// getaddrinfo (numeric ports, any family), then each address in turn until one connects.
// Name resolution is getaddrinfo's own wait (a numeric address resolves at once).
Status OpenTcp(const LineSourceSpec& spec, const std::string& name, int* fd) {
  if (spec.port < 1 || spec.port > 65535) {
    return Status::BadInput("--connect=" + name + ": the port must be 1..65535");
  }
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_NUMERICSERV;
  addrinfo* addresses = nullptr;
  const int resolved =
      getaddrinfo(spec.host.c_str(), std::to_string(spec.port).c_str(), &hints, &addresses);
  if (resolved != 0) {
    return Status::BadInput("cannot resolve " + spec.host + ": " + gai_strerror(resolved));
  }
  int error = 0;
  for (const addrinfo* address = addresses; address != nullptr; address = address->ai_next) {
    error = ConnectOne(*address, spec.connect_timeout_ms, fd);
    if (error == 0) break;
  }
  freeaddrinfo(addresses);
  if (*fd < 0) {
    const std::string reason =
        error == ETIMEDOUT ? "no answer within " + std::to_string(spec.connect_timeout_ms) + " ms"
                           : ErrnoText(error);
    return Status::BadInput("cannot connect to " + name + ": " + reason);
  }
  const int on = 1;  // Small lines, sent as they come: no Nagle delay.
  setsockopt(*fd, IPPROTO_TCP, TCP_NODELAY, &on, sizeof(on));
  return Status::Ok();
}

std::string SourceName(const LineSourceSpec& spec) {
  switch (spec.kind) {
    case LineSourceSpec::Kind::kSerial:
      return spec.path;
    case LineSourceSpec::Kind::kInput:
      return spec.path == "-" ? "standard input" : spec.path;
    case LineSourceSpec::Kind::kTcp:
      break;
  }
  const bool ipv6 = spec.host.find(':') != std::string::npos;
  return (ipv6 ? "[" + spec.host + "]" : spec.host) + ":" + std::to_string(spec.port);
}

}  // namespace

Status ParseHostPort(std::string_view text, std::string* host, int* port, const char* flag,
                     bool any_port) {
  const std::string quoted = "--" + std::string(flag) + "=" + std::string(text);
  std::string_view host_part;
  std::string_view port_part;
  if (!text.empty() && text.front() == '[') {
    const std::size_t close = text.find("]:");
    if (close == std::string_view::npos) {
      return Status::BadInput(quoted + ": expected [IPV6]:PORT");
    }
    host_part = text.substr(1, close - 1);
    port_part = text.substr(close + 2);
  } else {
    const std::size_t colon = text.rfind(':');
    if (colon == std::string_view::npos || text.find(':') != colon) {
      return Status::BadInput(quoted + ": expected HOST:PORT (an IPv6 address as [ADDR]:PORT)");
    }
    host_part = text.substr(0, colon);
    port_part = text.substr(colon + 1);
  }
  int value = 0;
  bool digits = !port_part.empty() && port_part.size() <= 5;
  for (char c : port_part) {
    digits = digits && c >= '0' && c <= '9';
    if (digits) value = value * 10 + (c - '0');
  }
  if (host_part.empty() || !digits || value < (any_port ? 0 : 1) || value > 65535) {
    return Status::BadInput(quoted + (any_port
                                          ? ": expected HOST:PORT with a port 0..65535 (0: any "
                                            "free port)"
                                          : ": expected HOST:PORT with a port 1..65535"));
  }
  *host = std::string(host_part);
  *port = value;
  return Status::Ok();
}

const std::vector<int>& SupportedBaudRates() {
  static const std::vector<int>* const rates = [] {
    auto* list = new std::vector<int>();
    for (const BaudConstant& baud : kBaudConstants) list->push_back(baud.rate);
    return list;
  }();
  return *rates;
}

const char* ReadResultName(ReadResult result) {
  switch (result) {
    case ReadResult::kData:
      return "data";
    case ReadResult::kIdle:
      return "idle";
    case ReadResult::kEnded:
      return "ended";
    case ReadResult::kFailed:
      return "failed";
  }
  return "?";
}

Status LineSource::Open(const LineSourceSpec& spec, std::unique_ptr<LineSource>* source) {
  int fd = -1;
  const std::string name = SourceName(spec);
  Status opened;
  switch (spec.kind) {
    case LineSourceSpec::Kind::kSerial:
      opened = OpenSerial(spec, &fd);
      break;
    case LineSourceSpec::Kind::kInput:
      opened = OpenInput(spec, &fd);
      break;
    case LineSourceSpec::Kind::kTcp:
      opened = OpenTcp(spec, name, &fd);
      break;
  }
  if (!opened.ok()) return opened;
  source->reset(new LineSource(spec.kind, fd, name, spec.write_timeout_ms));
  return Status::Ok();
}

LineSource::LineSource(LineSourceSpec::Kind kind, int fd, std::string name, int write_timeout_ms)
    : kind_(kind), fd_(fd), name_(std::move(name)), write_timeout_ms_(write_timeout_ms) {}

LineSource::~LineSource() {
  if (fd_ >= 0) close(fd_);
}

long LineSource::ReadOnce() {
  char buffer[kReadChunkBytes];
  const ssize_t count = read(fd_, buffer, sizeof(buffer));
  if (count > 0) {
    pending_.append(buffer, static_cast<std::size_t>(count));
    bytes_received_ += static_cast<std::uint64_t>(count);
    return count;
  }
  const int error = count < 0 ? errno : 0;
  if (error == EAGAIN || error == EWOULDBLOCK || error == EINTR) return -1;
  if (kind_ == LineSourceSpec::Kind::kSerial && (count == 0 || error == EIO)) {
    failure_ = name_ + ": the device is gone (unplugged?)" +
               (error != 0 ? ": " + ErrnoText(error) : std::string(": it hung up"));
    return -2;
  }
  if (count == 0) return 0;
  failure_ = "cannot read " + name_ + ": " + ErrnoText(error);
  return -2;
}

void LineSource::TakeLines(bool ended, std::vector<std::string>* lines) {
  std::size_t start = 0;
  while (true) {
    const std::size_t newline = pending_.find('\n', start);
    if (newline == std::string::npos) break;
    std::size_t end = newline;
    if (end > start && pending_[end - 1] == '\r') --end;
    if (!dropping_) {
      const bool overlong = end - start > kMaxLineBytes;
      lines->emplace_back(pending_, start, overlong ? kMaxLineBytes : end - start);
      if (overlong) ++cut_lines_;
    }
    dropping_ = false;
    start = newline + 1;
  }
  pending_.erase(0, start);
  if (dropping_) {
    pending_.clear();  // Still inside a line already handed over cut.
  } else if (pending_.size() >= kMaxLineBytes) {
    lines->emplace_back(pending_, 0, kMaxLineBytes);
    ++cut_lines_;
    pending_.clear();
    dropping_ = true;
  }
  if (ended && !pending_.empty()) {
    lines->push_back(std::move(pending_));
    pending_.clear();
    ++cut_lines_;
  }
}

ReadResult LineSource::Finish(ReadResult result, std::vector<std::string>* lines) {
  final_ = result;
  TakeLines(/*ended=*/true, lines);
  return result;
}

ReadResult LineSource::ReadLines(int timeout_ms, std::vector<std::string>* lines) {
  if (final_ != ReadResult::kData) return final_;
  const auto deadline = Clock::now() + std::chrono::milliseconds(timeout_ms > 0 ? timeout_ms : 0);
  std::size_t read_bytes = 0;
  // The first poll waits; later ones only ask whether more is there, so that one call drains
  // what has arrived without ever blocking in read.
  while (read_bytes < kMaxBytesPerCall) {
    const int ready = PollUntil(fd_, POLLIN, read_bytes == 0 ? deadline : Clock::now());
    if (ready < 0) {
      failure_ = "cannot wait for " + name_ + ": " + ErrnoText(errno);
      return Finish(ReadResult::kFailed, lines);
    }
    if (ready == 0) break;
    if ((ready & POLLNVAL) != 0) {
      failure_ = "cannot read " + name_ + ": the descriptor is not open";
      return Finish(ReadResult::kFailed, lines);
    }
    const long count = ReadOnce();
    if (count == -2) return Finish(ReadResult::kFailed, lines);
    if (count == 0) return Finish(ReadResult::kEnded, lines);
    if (count < 0) break;
    read_bytes += static_cast<std::size_t>(count);
    // A FIFO with no writer yet polls as readable with nothing to read only after a writer
    // came and went (then read gives 0, the end), so this loop cannot spin.
  }
  TakeLines(/*ended=*/false, lines);
  return read_bytes > 0 ? ReadResult::kData : ReadResult::kIdle;
}

Status LineSource::Write(std::string_view bytes) {
  if (kind_ == LineSourceSpec::Kind::kInput) {
    return Status::BadInput("cannot send to " + name_ +
                            ": it is read only (sending needs --port or --connect)");
  }
  const auto deadline = Clock::now() + std::chrono::milliseconds(write_timeout_ms_);
  while (!bytes.empty()) {
    const int ready = PollUntil(fd_, POLLOUT, deadline);
    if (ready < 0) return Status::BadInput("cannot send to " + name_ + ": " + ErrnoText(errno));
    if (ready == 0) {
      return Status::BadInput("cannot send to " + name_ + ": " + std::to_string(bytes.size()) +
                              " bytes not taken within " + std::to_string(write_timeout_ms_) +
                              " ms");
    }
    // MSG_NOSIGNAL: a closed peer is an EPIPE to report, not a SIGPIPE that ends the process.
    const ssize_t written = kind_ == LineSourceSpec::Kind::kTcp
                                ? send(fd_, bytes.data(), bytes.size(), MSG_NOSIGNAL)
                                : write(fd_, bytes.data(), bytes.size());
    if (written < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)) continue;
    if (written < 0) {
      const int error = errno;
      if (kind_ == LineSourceSpec::Kind::kSerial && error == EIO) {
        return Status::BadInput("cannot send to " + name_ + ": the device is gone (unplugged?)");
      }
      return Status::BadInput("cannot send to " + name_ + ": " + ErrnoText(error));
    }
    bytes.remove_prefix(static_cast<std::size_t>(written));
  }
  return Status::Ok();
}

}  // namespace ironfit
