// io/line_source.h on each of its streams (a pseudo-terminal as the serial port, a FIFO as the
// input, a TCP socket), and the simulated board of tests/live_device.h that the live tests
// drive `ironfit live` with.
#include "io/line_source.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <pty.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <Eigen/Eigenvalues>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "solver/coverage.h"
#include "tests/live_device.h"
#include "tests/testing.h"

namespace ironfit {
namespace {

using Clock = std::chrono::steady_clock;

enum class Link { kPty, kFifo, kTcp };

std::string LinkName(const testing::TestParamInfo<Link>& info) {
  switch (info.param) {
    case Link::kPty:
      return "Pty";
    case Link::kFifo:
      return "Fifo";
    case Link::kTcp:
      return "Tcp";
  }
  return "Unknown";
}

// The far end of a source: the pty's master, the FIFO's writer, or the accepted connection.
class Peer {
 public:
  ~Peer() {
    Close();
    if (listener_ >= 0) close(listener_);
  }

  // Makes the stream of `link` and opens a LineSource on it; false (with a test failure) if
  // either cannot be made.
  bool Open(Link link, std::unique_ptr<LineSource>* source) {
    LineSourceSpec spec;
    if (link == Link::kPty) {
      termios raw{};
      cfmakeraw(&raw);
      int slave = -1;
      char path[256];
      if (openpty(&fd_, &slave, path, &raw, nullptr) != 0) return Fail("openpty");
      close(slave);
      spec.kind = LineSourceSpec::Kind::kSerial;
      spec.path = path;
    } else if (link == Link::kFifo) {
      spec.kind = LineSourceSpec::Kind::kInput;
      spec.path = TempPath("fifo");
      unlink(spec.path.c_str());
      if (mkfifo(spec.path.c_str(), 0600) != 0) return Fail("mkfifo");
    } else {
      spec.kind = LineSourceSpec::Kind::kTcp;
      spec.host = "127.0.0.1";
      listener_ = ListenOnLoopback(&spec.port);
      if (listener_ < 0) return Fail("listen");
    }
    const Status opened = LineSource::Open(spec, source);
    if (!opened.ok()) return Fail(opened.message());
    // The FIFO's writer may open only once a reader has (O_NONBLOCK: ENXIO otherwise); the
    // connection completed against the backlog, so accept does not wait.
    if (link == Link::kFifo) fd_ = open(spec.path.c_str(), O_WRONLY | O_NONBLOCK | O_CLOEXEC);
    if (link == Link::kTcp) fd_ = accept4(listener_, nullptr, nullptr, SOCK_CLOEXEC);
    if (fd_ < 0) return Fail("the far end");
    fcntl(fd_, F_SETFL, fcntl(fd_, F_GETFL) | O_NONBLOCK);
    return true;
  }

  // Writes every byte within two seconds.
  void Send(const std::string& bytes) {
    std::size_t sent = 0;
    const auto deadline = Clock::now() + std::chrono::seconds(2);
    while (sent < bytes.size() && Clock::now() < deadline) {
      const ssize_t count = write(fd_, bytes.data() + sent, bytes.size() - sent);
      if (count > 0) sent += static_cast<std::size_t>(count);
      if (count <= 0) {
        pollfd entry{fd_, POLLOUT, 0};
        poll(&entry, 1, 50);
      }
    }
    ASSERT_EQ(sent, bytes.size()) << "the peer could not send its bytes";
  }

  // What arrived at this end within timeout_ms, once `bytes` have or the time is up.
  std::string Receive(std::size_t bytes, int timeout_ms) {
    std::string received;
    const auto deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
    char buffer[256];
    while (received.size() < bytes && Clock::now() < deadline) {
      pollfd entry{fd_, POLLIN, 0};
      if (poll(&entry, 1, 20) <= 0) continue;
      const ssize_t count = read(fd_, buffer, sizeof(buffer));
      if (count <= 0) break;
      received.append(buffer, static_cast<std::size_t>(count));
    }
    return received;
  }

  void Close() {
    if (fd_ >= 0) close(fd_);
    fd_ = -1;
  }

 private:
  bool Fail(const std::string& what) {
    ADD_FAILURE() << what << ": " << std::strerror(errno);
    return false;
  }

  int fd_ = -1;
  int listener_ = -1;
};

// Reads until `count` lines have come, the source is done, or two seconds have passed.
ReadResult ReadUntil(LineSource* source, std::size_t count, std::vector<std::string>* lines) {
  const auto deadline = Clock::now() + std::chrono::seconds(2);
  ReadResult result = ReadResult::kIdle;
  while (lines->size() < count && Clock::now() < deadline) {
    result = source->ReadLines(50, lines);
    if (result == ReadResult::kEnded || result == ReadResult::kFailed) break;
  }
  return result;
}

// How the far end's close shows: a serial port that hangs up is a device gone (Linux hangs
// up a pty's slave when its master closes: read 0, POLLHUP), the others simply end.
void ExpectClosedEnd(Link link, ReadResult result, const LineSource& source) {
  if (link == Link::kPty) {
    EXPECT_EQ(result, ReadResult::kFailed) << ReadResultName(result);
    EXPECT_NE(source.failure().find("the device is gone (unplugged?)"), std::string::npos)
        << source.failure();
    EXPECT_NE(source.failure().find(source.name()), std::string::npos) << source.failure();
  } else {
    EXPECT_EQ(result, ReadResult::kEnded) << ReadResultName(result);
    EXPECT_EQ(source.failure(), "");
  }
}

class LineSourceLinkTest : public testing::TestWithParam<Link> {
 protected:
  void SetUp() override { ASSERT_TRUE(peer_.Open(GetParam(), &source_)); }

  Peer peer_;
  std::unique_ptr<LineSource> source_;
};

TEST_P(LineSourceLinkTest, LineSplitAcrossReadsIsJoined) {
  peer_.Send("Raw:1,2");
  std::vector<std::string> lines;
  EXPECT_EQ(source_->ReadLines(1000, &lines), ReadResult::kData);
  EXPECT_TRUE(lines.empty()) << "a line without its end was handed over: " << lines[0];
  peer_.Send(",3\nnext\n");
  ReadUntil(source_.get(), 2, &lines);
  EXPECT_EQ(lines, (std::vector<std::string>{"Raw:1,2,3", "next"}));
  EXPECT_EQ(source_->cut_lines(), 0u);
  EXPECT_EQ(source_->bytes_received(), 15u);
}

TEST_P(LineSourceLinkTest, CrlfAndLfEndsAreRemovedAndABareCrKept) {
  peer_.Send("a\r\nb\n\r\nc\rd\n");
  std::vector<std::string> lines;
  ReadUntil(source_.get(), 4, &lines);
  EXPECT_EQ(lines, (std::vector<std::string>{"a", "b", "", "c\rd"}));
}

TEST_P(LineSourceLinkTest, PartialLastLineIsHandedOverCutAtTheEnd) {
  peer_.Send("whole\npart");
  std::vector<std::string> lines;
  ReadUntil(source_.get(), 1, &lines);
  // The partial line must have been read before the close: a pty's hang-up discards what its
  // slave had not read yet.
  const auto deadline = Clock::now() + std::chrono::seconds(2);
  while (source_->bytes_received() < 10 && Clock::now() < deadline) {
    source_->ReadLines(50, &lines);
  }
  peer_.Close();
  const ReadResult result = ReadUntil(source_.get(), 3, &lines);
  ExpectClosedEnd(GetParam(), result, *source_);
  EXPECT_EQ(lines, (std::vector<std::string>{"whole", "part"}));
  EXPECT_EQ(source_->cut_lines(), 1u);
}

TEST_P(LineSourceLinkTest, OverlongLineIsCutAndItsRestDropped) {
  const std::string noise(3 * LineSource::kMaxLineBytes + 100, 'z');
  peer_.Send(noise + "\nok\n");
  std::vector<std::string> lines;
  ReadUntil(source_.get(), 2, &lines);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0], std::string(LineSource::kMaxLineBytes, 'z'));
  EXPECT_EQ(lines[1], "ok");
  EXPECT_EQ(source_->cut_lines(), 1u);
}

TEST_P(LineSourceLinkTest, NothingWithinTheTimeoutIsIdle) {
  std::vector<std::string> lines;
  const auto start = Clock::now();
  EXPECT_EQ(source_->ReadLines(100, &lines), ReadResult::kIdle);
  const double waited_ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
  EXPECT_GE(waited_ms, 90.0);  // poll's own rounding is below a millisecond or two.
  EXPECT_LT(waited_ms, 1000.0);
  EXPECT_TRUE(lines.empty());
}

TEST_P(LineSourceLinkTest, PeerClosedIsTheEndEveryTimeAfter) {
  peer_.Close();
  std::vector<std::string> lines;
  const ReadResult result = ReadUntil(source_.get(), 1, &lines);
  ExpectClosedEnd(GetParam(), result, *source_);
  EXPECT_EQ(source_->ReadLines(0, &lines), result);
  EXPECT_TRUE(lines.empty());
}

TEST_P(LineSourceLinkTest, WriteReachesTheOtherSide) {
  const std::string packet("\x75\x54\x00\xff calibration", 16);
  const Status written = source_->Write(packet);
  if (GetParam() == Link::kFifo) {
    ASSERT_FALSE(written.ok());
    EXPECT_NE(written.message().find("read only"), std::string::npos) << written.message();
    return;
  }
  ASSERT_TRUE(written.ok()) << written.message();
  EXPECT_EQ(peer_.Receive(packet.size(), 2000), packet);
}

INSTANTIATE_TEST_SUITE_P(Links, LineSourceLinkTest,
                         testing::Values(Link::kPty, Link::kFifo, Link::kTcp), LinkName);

Status OpenSerial(const std::string& path, int baud, std::unique_ptr<LineSource>* source) {
  LineSourceSpec spec;
  spec.kind = LineSourceSpec::Kind::kSerial;
  spec.path = path;
  spec.baud = baud;
  return LineSource::Open(spec, source);
}

TEST(LineSourceTest, UnsupportedBaudIsRefusedListingTheSupportedRates) {
  std::unique_ptr<LineSource> source;
  const Status opened = OpenSerial("/dev/null", 12345, &source);
  ASSERT_FALSE(opened.ok());
  EXPECT_NE(opened.message().find("--baud=12345"), std::string::npos) << opened.message();
  EXPECT_NE(opened.message().find("1200, 1800"), std::string::npos) << opened.message();
  EXPECT_NE(opened.message().find("115200"), std::string::npos) << opened.message();
  EXPECT_NE(opened.message().find("4000000"), std::string::npos) << opened.message();
  EXPECT_EQ(source, nullptr);
  EXPECT_EQ(SupportedBaudRates().front(), 1200);
  EXPECT_EQ(SupportedBaudRates().back(), 4000000);
}

TEST(LineSourceTest, EverySupportedBaudOpensAPty) {
  for (int baud : SupportedBaudRates()) {
    int master = -1, slave = -1;
    char path[256];
    ASSERT_EQ(openpty(&master, &slave, path, nullptr, nullptr), 0);
    std::unique_ptr<LineSource> source;
    const Status opened = OpenSerial(path, baud, &source);
    EXPECT_TRUE(opened.ok()) << baud << ": " << opened.message();
    termios settings{};
    ASSERT_EQ(tcgetattr(slave, &settings), 0);
    EXPECT_EQ(settings.c_lflag & (ICANON | ECHO), 0u) << "not raw at " << baud;
    EXPECT_NE(settings.c_cflag & CLOCAL, 0u);
    EXPECT_EQ(settings.c_cflag & CRTSCTS, 0u);
    close(master);
    close(slave);
  }
}

TEST(LineSourceTest, MissingPortPathIsAClearError) {
  std::unique_ptr<LineSource> source;
  const std::string path = TempPath("ttyACM-none");
  const Status opened = OpenSerial(path, 115200, &source);
  ASSERT_FALSE(opened.ok());
  EXPECT_EQ(opened.message(), "cannot open serial port " + path + ": " + std::strerror(ENOENT));
}

TEST(LineSourceTest, PortThatIsNotATerminalIsRefused) {
  const std::string path = TempPath("not-a-tty");
  WriteFile(path, "Raw:1,2,3,4,5,6,7,8,9\n");
  std::unique_ptr<LineSource> source;
  const Status opened = OpenSerial(path, 115200, &source);
  ASSERT_FALSE(opened.ok());
  EXPECT_NE(opened.message().find("--port=" + path + " is not a serial port"), std::string::npos)
      << opened.message();
  EXPECT_NE(opened.message().find("--input=" + path), std::string::npos) << opened.message();
}

// The reason the header gives for termios over libserialport: its get_config fails the open
// when TIOCMGET fails, and on a Linux pty it does.
TEST(LineSourceTest, PseudoTerminalRefusesTiocmgetAsTheHeaderSays) {
  int master = -1, slave = -1;
  ASSERT_EQ(openpty(&master, &slave, nullptr, nullptr, nullptr), 0);
  int modem_bits = 0;
  EXPECT_NE(ioctl(slave, TIOCMGET, &modem_bits), 0);
  close(master);
  close(slave);
}

TEST(LineSourceTest, RefusedConnectionNamesTheHostAndTheReason) {
  int port = 0;
  const int listener = ListenOnLoopback(&port);
  ASSERT_GE(listener, 0);
  close(listener);  // Nothing listens on the port now: the connect is refused.
  LineSourceSpec spec;
  spec.kind = LineSourceSpec::Kind::kTcp;
  spec.host = "127.0.0.1";
  spec.port = port;
  std::unique_ptr<LineSource> source;
  const Status opened = LineSource::Open(spec, &source);
  ASSERT_FALSE(opened.ok());
  EXPECT_EQ(opened.message(), "cannot connect to 127.0.0.1:" + std::to_string(port) + ": " +
                                  std::strerror(ECONNREFUSED));
}

// A host that never answers: a listener whose accept queue is full drops the SYN (Linux holds
// backlog + 1 connections), so the connect waits; it must give up at connect_timeout_ms.
TEST(LineSourceTest, ConnectThatIsNotAnsweredGivesUpWithinItsBound) {
  int port = 0;
  const int listener = ListenOnLoopback(&port);
  ASSERT_GE(listener, 0);
  ASSERT_EQ(listen(listener, 0), 0);
  LineSourceSpec spec;
  spec.kind = LineSourceSpec::Kind::kTcp;
  spec.host = "127.0.0.1";
  spec.port = port;
  spec.connect_timeout_ms = 300;
  std::vector<std::unique_ptr<LineSource>> queued;
  Status opened;
  double took_ms = 0.0;
  for (int attempt = 0; attempt < 8 && opened.ok(); ++attempt) {
    std::unique_ptr<LineSource> source;
    const auto start = Clock::now();
    opened = LineSource::Open(spec, &source);
    took_ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
    if (opened.ok()) queued.push_back(std::move(source));
  }
  close(listener);
  ASSERT_FALSE(opened.ok()) << "every connect was answered";
  EXPECT_EQ(opened.message(),
            "cannot connect to 127.0.0.1:" + std::to_string(port) + ": no answer within 300 ms");
  EXPECT_GE(took_ms, 290.0);
  EXPECT_LT(took_ms, 2000.0);
}

TEST(LineSourceTest, HostPortIsParsedOrRefused) {
  std::string host;
  int port = 0;
  ASSERT_TRUE(ParseHostPort("192.168.4.1:8080", &host, &port).ok());
  EXPECT_EQ(host, "192.168.4.1");
  EXPECT_EQ(port, 8080);
  ASSERT_TRUE(ParseHostPort("[::1]:23", &host, &port).ok());
  EXPECT_EQ(host, "::1");
  EXPECT_EQ(port, 23);
  for (const char* bad : {"board", "board:", ":80", "board:0", "board:65536", "board:8o", "::1:80",
                          "[::1]80", "board:123456"}) {
    const Status parsed = ParseHostPort(bad, &host, &port);
    EXPECT_FALSE(parsed.ok()) << bad;
    EXPECT_NE(parsed.message().find(std::string("--connect=") + bad), std::string::npos)
        << parsed.message();
  }
}

TEST(LineSourceTest, RegularFileIsReadToItsEnd) {
  const std::string path = TempPath("stream.txt");
  WriteFile(path, "Raw:1\r\nRaw:2\nRaw:3");
  LineSourceSpec spec;
  spec.path = path;
  std::unique_ptr<LineSource> source;
  ASSERT_TRUE(LineSource::Open(spec, &source).ok());
  EXPECT_EQ(source->name(), path);
  std::vector<std::string> lines;
  EXPECT_EQ(ReadUntil(source.get(), 4, &lines), ReadResult::kEnded);
  EXPECT_EQ(lines, (std::vector<std::string>{"Raw:1", "Raw:2", "Raw:3"}));
  EXPECT_EQ(source->cut_lines(), 1u);
  EXPECT_FALSE(source->Write("x").ok());
}

TEST(LineSourceTest, MissingInputPathIsAClearError) {
  LineSourceSpec spec;
  spec.path = TempPath("absent.txt");
  std::unique_ptr<LineSource> source;
  const Status opened = LineSource::Open(spec, &source);
  ASSERT_FALSE(opened.ok());
  EXPECT_EQ(opened.message(), "cannot open " + spec.path + ": " + std::strerror(ENOENT));
}

TEST(LineSourceTest, StandardInputIsReadWithoutClosingIt) {
  int pipe_fds[2];
  ASSERT_EQ(pipe(pipe_fds), 0);
  const int saved_stdin = dup(0);
  ASSERT_GE(dup2(pipe_fds[0], 0), 0);
  LineSourceSpec spec;
  spec.path = "-";
  std::unique_ptr<LineSource> source;
  const Status opened = LineSource::Open(spec, &source);
  dup2(saved_stdin, 0);  // The source holds a duplicate: the test's stdin is back at once.
  close(saved_stdin);
  close(pipe_fds[0]);
  ASSERT_TRUE(opened.ok()) << opened.message();
  EXPECT_EQ(source->name(), "standard input");
  ASSERT_EQ(write(pipe_fds[1], "one\ntwo\n", 8), 8);
  close(pipe_fds[1]);
  std::vector<std::string> lines;
  EXPECT_EQ(ReadUntil(source.get(), 3, &lines), ReadResult::kEnded);
  EXPECT_EQ(lines, (std::vector<std::string>{"one", "two"}));
  source.reset();
  EXPECT_NE(fcntl(0, F_GETFD), -1) << "closing the source closed descriptor 0";
}

// A board that does not read (its buffer full) cannot hold the host: Write gives up after
// write_timeout_ms with what was left.
TEST(LineSourceTest, WriteThatIsNotTakenGivesUpWithinItsBound) {
  int master = -1, slave = -1;
  char path[256];
  termios raw{};
  cfmakeraw(&raw);
  ASSERT_EQ(openpty(&master, &slave, path, &raw, nullptr), 0);
  LineSourceSpec spec;
  spec.kind = LineSourceSpec::Kind::kSerial;
  spec.path = path;
  spec.write_timeout_ms = 200;
  std::unique_ptr<LineSource> source;
  ASSERT_TRUE(LineSource::Open(spec, &source).ok());
  const auto start = Clock::now();
  const Status written = source->Write(std::string(8 << 20, 'x'));  // More than a pty holds.
  const double took_ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
  ASSERT_FALSE(written.ok());
  EXPECT_NE(written.message().find("not taken within 200 ms"), std::string::npos)
      << written.message();
  EXPECT_GE(took_ms, 190.0);
  EXPECT_LT(took_ms, 2000.0);
  close(master);
  close(slave);
}

TEST(LineSourceTest, WriteToAGoneDeviceSaysSo) {
  Peer peer;
  std::unique_ptr<LineSource> source;
  ASSERT_TRUE(peer.Open(Link::kPty, &source));
  peer.Close();
  const Status written = source->Write("packet");
  ASSERT_FALSE(written.ok());
  EXPECT_NE(written.message().find("cannot send to " + source->name()), std::string::npos)
      << written.message();
  EXPECT_NE(written.message().find("gone"), std::string::npos) << written.message();
}

// The simulated board's lines, parsed: the nine fields of each Raw: line in order.
struct RawSample {
  Eigen::Vector3d accel_g, gyro_dps, mag_ut;
};
std::vector<RawSample> ParseRawLines(const std::string& text) {
  std::vector<RawSample> samples;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    int v[9];
    if (std::sscanf(text.c_str() + start, "Raw:%d,%d,%d,%d,%d,%d,%d,%d,%d", &v[0], &v[1], &v[2],
                    &v[3], &v[4], &v[5], &v[6], &v[7], &v[8]) == 9) {
      samples.push_back({Eigen::Vector3d(v[0], v[1], v[2]) / 8192.0,
                         Eigen::Vector3d(v[3], v[4], v[5]) / 16.0,
                         Eigen::Vector3d(v[6], v[7], v[8]) * 0.1});
    }
    start = end + 1;
  }
  return samples;
}

TEST(LiveDeviceTest, ScriptIsDeterministicGivenTheSeed) {
  LiveDeviceOptions options;
  const std::string first = DeviceText(options, 500);
  EXPECT_EQ(first, DeviceText(options, 500));
  options.seed = 2;
  EXPECT_NE(first, DeviceText(options, 500));
  EXPECT_EQ(ParseRawLines(first).size(), 500u);
}

// The radial error after the truth is the noise seen through the soft iron: per axis
// sqrt(noise² + q²/12) with q = 0.1 µT the count, scaled by S's scales (its eigenvalues). Over 4000
// samples the rms is known to about 1 %; the bounds allow the range of S's scales and 10 %.
TEST(LiveDeviceTest, MagnetometerLiesOnTheTruthSphereWithinTheNoise) {
  LiveDeviceOptions options;
  DeviceScript script(options);
  std::string text;
  for (int i = 0; i < 4000; ++i) text += script.Next();
  double sum_squares = 0.0;
  const std::vector<RawSample> samples = ParseRawLines(text);
  for (const RawSample& sample : samples) {
    const double radial_ut = script.truth().Apply(sample.mag_ut).norm() - options.field_ut;
    sum_squares += radial_ut * radial_ut;
  }
  const double rms_ut = std::sqrt(sum_squares / samples.size());
  const double per_axis_ut = std::sqrt(options.noise_ut * options.noise_ut + 0.01 / 12.0);
  // S is symmetric positive definite: its eigenvalues are its scales.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> scales(script.truth().soft_iron);
  EXPECT_GT(rms_ut, 0.9 * per_axis_ut * scales.eigenvalues().minCoeff());
  EXPECT_LT(rms_ut, 1.1 * per_axis_ut * scales.eigenvalues().maxCoeff());
  // The truth is the synthetic convention's: S = (A·Aᵀ)^(-1/2), the offset, the field.
  EXPECT_TRUE(script.truth().offset_ut.isApprox(options.offset_ut));
  EXPECT_DOUBLE_EQ(script.truth().radius_ut, options.field_ut);
}

// Each step turns the board by the gyroscope's rate about its axis (within a segment), the
// accelerometer reads 1 g, and the rate is in the turning range.
TEST(LiveDeviceTest, GyroIsTheTurnAndAccelIsGravity) {
  LiveDeviceOptions options;
  DeviceScript script(options);
  const double step_s = 1.0 / options.rate_hz;
  int consistent = 0;
  const int steps = 3000;
  for (int i = 0; i < steps; ++i) {
    const Eigen::Quaterniond before = script.orientation();
    const std::vector<RawSample> line = ParseRawLines(script.Next());
    ASSERT_EQ(line.size(), 1u);
    // Noise 0.005 g per axis and 1/8192 g counts: 1 g within 5 sigma.
    EXPECT_NEAR(line[0].accel_g.norm(), 1.0, 5 * 0.005 * std::sqrt(3.0));
    const Eigen::Vector3d rate_dps = script.body_rate_dps();
    const Eigen::Quaterniond expected =
        before * Eigen::AngleAxisd(rate_dps.norm() * step_s * M_PI / 180.0, rate_dps.normalized());
    if (script.orientation().angularDistance(expected) < 1e-9) ++consistent;
    EXPECT_GE(rate_dps.norm(), options.turn_min_dps - 1e-9);
    EXPECT_LE(rate_dps.norm(), options.turn_max_dps + 1e-9);
  }
  // Steps that end one segment and start the next are not one rotation: at 60-90 °/s over
  // segments of tens of degrees, they are a few in a hundred.
  EXPECT_GT(consistent, steps * 9 / 10);
}

// The coverage the live view shows: every one of solver/coverage.h's 100 equal-area cells
// holds a calibrated direction within 40 s of turning (about 30 s measured over seeds 1-20),
// and more than half within 20 s (about 67 cells measured).
TEST(LiveDeviceTest, TurnsCoverTheWholeSphereWithinFortySeconds) {
  LiveDeviceOptions options;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    options.seed = seed;
    DeviceScript script(options);
    std::array<int, kCoverageCells> counts{};
    int covered_at_20_s = 0;
    for (int i = 0; i < 40 * 100; ++i) {
      const RawSample sample = ParseRawLines(script.Next())[0];
      ++counts[CoverageCell(script.truth().Apply(sample.mag_ut))];
      if (i == 20 * 100) covered_at_20_s = CoverageFromCounts(counts).fraction * kCoverageCells;
    }
    EXPECT_EQ(CoverageFromCounts(counts).fraction, 1.0) << "seed " << seed;
    EXPECT_GT(covered_at_20_s, kCoverageCells / 2) << "seed " << seed;
  }
}

TEST(LiveDeviceTest, RestingBoardDoesNotTurn) {
  LiveDeviceOptions options;
  options.rest_s = 2.0;
  const std::vector<RawSample> samples = ParseRawLines(DeviceText(options, 300));
  ASSERT_EQ(samples.size(), 300u);
  // Resting: the field within 6 sigma of its first reading (noise 0.15 µT, two samples), the
  // gyroscope within 6 sigma of zero (0.3 °/s); turning after rest_s.
  for (int i = 0; i < 200; ++i) {
    EXPECT_LT((samples[i].mag_ut - samples[0].mag_ut).cwiseAbs().maxCoeff(), 6 * 0.15 * 1.5);
    EXPECT_LT(samples[i].gyro_dps.cwiseAbs().maxCoeff(), 6 * 0.3);
  }
  EXPECT_GT(samples[250].gyro_dps.norm(), options.turn_min_dps - 6 * 0.3);
}

TEST(LiveDeviceTest, HabitsOfRealBoardsAreInTheText) {
  LiveDeviceOptions options;
  options.text_every_lines = 10;
  std::string text = DeviceText(options, 100);
  std::size_t battery_lines = 0;
  for (std::size_t at = text.find("# battery 3.9V\r\n"); at != std::string::npos;
       at = text.find("# battery 3.9V\r\n", at + 1)) {
    ++battery_lines;
  }
  EXPECT_EQ(battery_lines, 10u);
  EXPECT_EQ(ParseRawLines(text).size(), 100u);
  // A cut line runs into the next, and the pair is one bad line: samples 25 and 26, 50 and
  // 51, 75 and 76 are lost, and the last, 100, ends the text half written.
  options = LiveDeviceOptions();
  options.cut_every_lines = 25;
  text = DeviceText(options, 100);
  EXPECT_EQ(ParseRawLines(text).size(), 100u - 7);
  EXPECT_NE(text.back(), '\n');
  options = LiveDeviceOptions();
  options.binary_noise = true;
  const std::string noise = DeviceText(options, 100);
  EXPECT_EQ(noise.find("Raw:"), std::string::npos);
  EXPECT_GT(noise.size(), 100u * 30);
}

// Opens the device's pty as `ironfit live --port` does.
std::unique_ptr<LineSource> OpenDevice(const LiveDevice& device, LiveDevice::Link link) {
  LineSourceSpec spec;
  if (link == LiveDevice::Link::kPty) {
    spec.kind = LineSourceSpec::Kind::kSerial;
    spec.path = device.address();
  } else {
    spec.kind = LineSourceSpec::Kind::kTcp;
    EXPECT_TRUE(ParseHostPort(device.address(), &spec.host, &spec.port).ok());
  }
  std::unique_ptr<LineSource> source;
  const Status opened = LineSource::Open(spec, &source);
  EXPECT_TRUE(opened.ok()) << opened.message();
  return source;
}

std::vector<std::string> ScriptLines(const LiveDeviceOptions& options, long samples) {
  std::vector<std::string> lines;
  const std::string text = DeviceText(options, samples);
  for (std::size_t start = 0; start < text.size();) {
    const std::size_t end = text.find("\r\n", start);
    lines.push_back(text.substr(start, end - start));
    start = end + 2;
  }
  return lines;
}

class LiveDeviceLinkTest : public testing::TestWithParam<LiveDevice::Link> {};

TEST_P(LiveDeviceLinkTest, StreamsTheScriptAtItsRateAndKeepsWhatComesBack) {
  LiveDeviceOptions options;
  options.rate_hz = 200.0;
  std::string error;
  const std::unique_ptr<LiveDevice> device = LiveDevice::Start(options, GetParam(), &error);
  ASSERT_NE(device, nullptr) << error;
  const std::unique_ptr<LineSource> source = OpenDevice(*device, GetParam());
  ASSERT_NE(source, nullptr);
  std::vector<std::string> lines;
  const auto start = Clock::now();
  ReadUntil(source.get(), 100, &lines);
  const double took_s = std::chrono::duration<double>(Clock::now() - start).count();
  ASSERT_GE(lines.size(), 100u);
  lines.resize(100);
  EXPECT_EQ(lines, ScriptLines(options, 100));
  // 100 lines at 200 Hz are 0.5 s; the machine may be slow, never faster than the rate.
  EXPECT_GT(took_s, 0.45);
  EXPECT_LT(took_s, 1.5);
  const std::string packet("\x75\x54 calibration packet", 22);
  ASSERT_TRUE(source->Write(packet).ok());
  ASSERT_TRUE(device->WaitForReceived(packet.size(), 2000));
  EXPECT_EQ(device->ReceivedBytes(), packet);
  EXPECT_EQ(device->SentBytes().substr(0, 200), DeviceText(options, 200).substr(0, 200));
}

TEST_P(LiveDeviceLinkTest, UnplugAfterLinesEndsTheStream) {
  LiveDeviceOptions options;
  options.rate_hz = 500.0;
  options.unplug_after_lines = 20;
  std::string error;
  const std::unique_ptr<LiveDevice> device = LiveDevice::Start(options, GetParam(), &error);
  ASSERT_NE(device, nullptr) << error;
  const std::unique_ptr<LineSource> source = OpenDevice(*device, GetParam());
  ASSERT_NE(source, nullptr);
  std::vector<std::string> lines;
  const ReadResult result = ReadUntil(source.get(), 1000, &lines);
  EXPECT_EQ(result,
            GetParam() == LiveDevice::Link::kPty ? ReadResult::kFailed : ReadResult::kEnded);
  // A hang-up discards what the pty had not delivered yet: at most the 20 lines sent.
  EXPECT_LE(lines.size(), 20u);
  EXPECT_EQ(device->lines_sent(), 20);
}

TEST_P(LiveDeviceLinkTest, SilentAfterLinesGoesIdleButStaysOpen) {
  LiveDeviceOptions options;
  options.rate_hz = 500.0;
  options.silent_after_lines = 10;
  std::string error;
  const std::unique_ptr<LiveDevice> device = LiveDevice::Start(options, GetParam(), &error);
  ASSERT_NE(device, nullptr) << error;
  const std::unique_ptr<LineSource> source = OpenDevice(*device, GetParam());
  ASSERT_NE(source, nullptr);
  std::vector<std::string> lines;
  ReadUntil(source.get(), 10, &lines);
  EXPECT_EQ(lines.size(), 10u);
  EXPECT_TRUE(device->WaitUntilDone(2000));
  EXPECT_EQ(source->ReadLines(200, &lines), ReadResult::kIdle);
  EXPECT_EQ(lines.size(), 10u);
  ASSERT_TRUE(source->Write("still there").ok());
  EXPECT_TRUE(device->WaitForReceived(11, 2000));
}

INSTANTIATE_TEST_SUITE_P(Links, LiveDeviceLinkTest,
                         testing::Values(LiveDevice::Link::kPty, LiveDevice::Link::kTcp),
                         [](const testing::TestParamInfo<LiveDevice::Link>& info) {
                           return std::string(info.param == LiveDevice::Link::kPty ? "Pty" : "Tcp");
                         });

}  // namespace
}  // namespace ironfit
