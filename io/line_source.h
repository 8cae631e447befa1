// Where `ironfit live` reads its lines from: a serial port, standard input / a FIFO / a file, or
// a TCP stream, behind one class that hands over whole lines and never blocks without a bound.
//
// Why termios and not Debian's libserialport (libserialport-dev 0.1.1): its sp_open ends in
// get_config, which calls ioctl(fd, TIOCMGET) and fails the open when that fails (sigrok's
// serialport.c, get_config: RETURN_FAIL("TIOCMGET ioctl failed"), read in an older and a
// recent version; a project that drives ptys through it patches that line out). On a Linux
// pseudo-terminal TIOCMGET fails with ENOTTY (LineSourceTest.PseudoTerminalRefusesTiocmget...),
// so the tests' simulated board (openpty) could not be opened through it at all. Besides, `live`
// polls the port beside the keyboard and a TCP socket, so it needs the plain descriptor anyway,
// and what it sets (raw mode, a standard baud rate, no flow control) is a dozen lines of termios.
//
// How each end is reported (measured on Linux 6.x):
//   - a regular file or a pipe/FIFO whose writer closed: kEnded;
//   - a TCP peer that closed: kEnded; a reset connection: kFailed;
//   - a serial port that hangs up (a USB adapter unplugged, or the master of a pseudo-terminal
//     closed: read returns 0 or EIO, poll POLLHUP): kFailed, "the device is gone (unplugged?)".
//     Bytes the port held unread at the hang-up are discarded by the kernel.
// At kEnded or kFailed a partial last line already received is handed over as a cut line.
#ifndef IRONFIT_IO_LINE_SOURCE_H_
#define IRONFIT_IO_LINE_SOURCE_H_

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "common/status.h"

namespace ironfit {

struct LineSourceSpec {
  enum class Kind { kSerial, kInput, kTcp };
  Kind kind = Kind::kInput;
  std::string path;   // kSerial: the device (/dev/ttyACM0); kInput: "-" or a file or FIFO path.
  int baud = 115200;  // kSerial only: one of SupportedBaudRates().
  std::string host;   // kTcp: a name or address, e.g. from ParseHostPort.
  int port = 0;       // kTcp: 1..65535.
  int connect_timeout_ms = 5000;  // kTcp: the bound on each connect attempt.
  int write_timeout_ms = 2000;    // Write: the bound on the whole write.
};

// "HOST:PORT" ("[::1]:PORT" for an IPv6 address) into its parts; a clear message otherwise,
// naming --FLAG. any_port: port 0 (any free port, for an address to listen on) is allowed.
Status ParseHostPort(std::string_view text, std::string* host, int* port,
                     const char* flag = "connect", bool any_port = false);

// The rates --baud accepts, the standard termios B* constants from 1200 to 4000000.
const std::vector<int>& SupportedBaudRates();

enum class ReadResult {
  kData,    // Bytes arrived (complete lines, if any, were appended).
  kIdle,    // Nothing arrived within the timeout.
  kEnded,   // End of file or the peer closed; every later call says so again.
  kFailed,  // A read error; failure() says what. Every later call says so again.
};
const char* ReadResultName(ReadResult result);

class LineSource {
 public:
  // A line longer than this without a line end is handed over cut at this length, and the rest
  // up to the next line end is dropped: binary noise (a wrong baud rate) cannot grow memory.
  static constexpr std::size_t kMaxLineBytes = 4096;

  // Opens the source (for kTcp: resolves and connects within connect_timeout_ms). Errors name
  // the port, path or host:port and the reason (errno's text).
  static Status Open(const LineSourceSpec& spec, std::unique_ptr<LineSource>* source);
  ~LineSource();
  LineSource(const LineSource&) = delete;
  LineSource& operator=(const LineSource&) = delete;

  // "/dev/ttyACM0", "standard input", the input path, or "host:port".
  const std::string& name() const { return name_; }
  // The descriptor to poll beside others (readable: call ReadLines).
  int fd() const { return fd_; }

  // Waits up to timeout_ms (0: no wait) for bytes, reads what is there (at most 64 KiB per
  // call), and appends every complete line, without its LF or CRLF, to `lines`. A bare CR stays
  // in the line (as the file readers refuse it, so does the caller).
  ReadResult ReadLines(int timeout_ms, std::vector<std::string>* lines);
  // Why the source failed, "" unless ReadLines returned kFailed.
  const std::string& failure() const { return failure_; }

  // Counters for the caller's view: bytes read, and lines handed over cut (overlong, or
  // partial at the end).
  std::uint64_t bytes_received() const { return bytes_received_; }
  std::uint64_t cut_lines() const { return cut_lines_; }

  // Writes every byte to the port or socket within the spec's write_timeout_ms; an error for
  // an input source, a timeout, or a device that is gone.
  Status Write(std::string_view bytes);

 private:
  LineSource(LineSourceSpec::Kind kind, int fd, std::string name, int write_timeout_ms);
  // Splits the pending bytes into lines; `ended` hands over a partial last line as cut.
  void TakeLines(bool ended, std::vector<std::string>* lines);
  // One read into the pending bytes: > 0 bytes read, 0 at the end, -1 on nothing (EAGAIN),
  // -2 on an error (failure_ set).
  long ReadOnce();
  ReadResult Finish(ReadResult result, std::vector<std::string>* lines);

  LineSourceSpec::Kind kind_;
  int fd_ = -1;
  std::string name_;
  int write_timeout_ms_ = 2000;
  std::string pending_;                   // Bytes after the last line end.
  bool dropping_ = false;                 // An overlong line was cut: drop up to its line end.
  ReadResult final_ = ReadResult::kData;  // kEnded or kFailed once the source is done.
  std::string failure_;
  std::uint64_t bytes_received_ = 0;
  std::uint64_t cut_lines_ = 0;
};

}  // namespace ironfit

#endif  // IRONFIT_IO_LINE_SOURCE_H_
