// The simulated board of tests/live_device.h: the motion and the lines (DeviceScript), and the
// thread that paces them into a pseudo-terminal or a TCP connection (LiveDevice).
#include "tests/live_device.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <pty.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "solver/synthetic.h"

namespace ironfit {
namespace {

using Clock = std::chrono::steady_clock;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegPerRad = 180.0 / kPi;
constexpr double kAccelCountsPerG = 8192.0;  // io/motioncal.h (MotionCal's G_PER_COUNT).
constexpr double kGyroCountsPerDps = 16.0;   // DEG_PER_SEC_PER_COUNT.
constexpr double kMagCountsPerUt = 10.0;     // UT_PER_COUNT.
constexpr double kMaxTwistDeg = 30.0;
constexpr int kPollSliceMs = 20;  // How often a waiting thread looks at the stop flag.

int ClampToInt16(double value) {
  return static_cast<int>(std::clamp(std::lround(value), -32768L, 32767L));
}

// A uniformly random rotation (Shoemake's method: a uniform point on the unit 3-sphere).
Eigen::Quaterniond RandomRotation(std::mt19937_64* random) {
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const double u1 = uniform(*random), u2 = uniform(*random), u3 = uniform(*random);
  const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
  return Eigen::Quaterniond(b * std::cos(2 * kPi * u3), a * std::sin(2 * kPi * u2),
                            a * std::cos(2 * kPi * u2), b * std::sin(2 * kPi * u3));
}

}  // namespace

DeviceScript::DeviceScript(const LiveDeviceOptions& options)
    : options_(options), random_(options.seed) {
  truth_.offset_ut = options.offset_ut;
  truth_.soft_iron = SoftIronUndoing(options.distortion);
  truth_.radius_ut = options.field_ut;
  orientation_ = RandomRotation(&random_);
  visited_[CoverageCell(FieldBody())] = true;
}

// The next turn, as a person makes it who watches the coverage map of the live view: toward
// the nearest of solver/coverage.h's 100 cells that the field has not passed through yet (all of
// them again once every one has been), by the rotation that takes the body-frame field to its
// centre, twisted about it at random so that gravity moves too.
void DeviceScript::StartSegment() {
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  for (int attempt = 0; attempt <= 2 * kCoverageCells; ++attempt) {
    if (std::find(visited_.begin(), visited_.end(), false) == visited_.end()) visited_.fill(false);
    const Eigen::Vector3d field_body = FieldBody();
    int target_cell = -1;
    for (int cell = 0; cell < kCoverageCells; ++cell) {
      if (visited_[cell]) continue;
      if (target_cell < 0 || CoverageCellCentre(cell).dot(field_body) >
                                 CoverageCellCentre(target_cell).dot(field_body)) {
        target_cell = cell;
      }
    }
    const Eigen::Vector3d target = CoverageCellCentre(target_cell);
    const double twist = (2.0 * uniform(random_) - 1.0) * kMaxTwistDeg / kDegPerRad;
    // Q with Q⁻¹·field_body = target: the new orientation is orientation·Q.
    const Eigen::Quaterniond step = Eigen::Quaterniond::FromTwoVectors(target, field_body) *
                                    Eigen::Quaterniond(Eigen::AngleAxisd(twist, target));
    const Eigen::AngleAxisd angle_axis(step);
    if (angle_axis.angle() * kDegPerRad < 1.0) {
      visited_[target_cell] = true;
      continue;
    }
    segment_axis_ = angle_axis.axis();
    segment_left_deg_ = angle_axis.angle() * kDegPerRad;
    segment_rate_dps_ =
        options_.turn_min_dps + (options_.turn_max_dps - options_.turn_min_dps) * uniform(random_);
    return;
  }
}

Eigen::Vector3d DeviceScript::FieldBody() const {
  const double inclination = options_.inclination_deg / kDegPerRad;
  return orientation_.inverse() *
         Eigen::Vector3d(std::cos(inclination), 0.0, -std::sin(inclination));
}

void DeviceScript::Advance(double step_s) {
  body_rate_dps_ = Eigen::Vector3d::Zero();
  if (time_s() < options_.rest_s) return;
  while (step_s > 0.0) {
    if (segment_left_deg_ <= 0.0) StartSegment();
    if (segment_left_deg_ <= 0.0 || segment_rate_dps_ <= 0.0) return;  // No rate to turn at.
    const double turn_deg = std::min(segment_rate_dps_ * step_s, segment_left_deg_);
    orientation_ = (orientation_ * Eigen::AngleAxisd(turn_deg / kDegPerRad, segment_axis_));
    orientation_.normalize();
    segment_left_deg_ -= turn_deg;
    visited_[CoverageCell(FieldBody())] = true;
    step_s -= turn_deg / segment_rate_dps_;
    body_rate_dps_ = segment_rate_dps_ * segment_axis_;
  }
}

std::string DeviceScript::RawLine() {
  std::normal_distribution<double> gauss(0.0, 1.0);
  const auto noise = [&](double sigma) {
    return Eigen::Vector3d(sigma * gauss(random_), sigma * gauss(random_), sigma * gauss(random_));
  };
  const Eigen::Quaterniond to_body = orientation_.inverse();
  // At rest an accelerometer reads the reaction to gravity: +1 g along world up.
  const Eigen::Vector3d accel_g =
      to_body * Eigen::Vector3d::UnitZ() + noise(options_.accel_noise_g);
  const Eigen::Vector3d gyro_dps = body_rate_dps_ + noise(options_.gyro_noise_dps);
  const Eigen::Vector3d mag_ut = options_.distortion * (options_.field_ut * FieldBody()) +
                                 options_.offset_ut + noise(options_.noise_ut);
  char line[128];
  std::snprintf(
      line, sizeof(line), "Raw:%d,%d,%d,%d,%d,%d,%d,%d,%d\r\n",
      ClampToInt16(accel_g.x() * kAccelCountsPerG), ClampToInt16(accel_g.y() * kAccelCountsPerG),
      ClampToInt16(accel_g.z() * kAccelCountsPerG), ClampToInt16(gyro_dps.x() * kGyroCountsPerDps),
      ClampToInt16(gyro_dps.y() * kGyroCountsPerDps),
      ClampToInt16(gyro_dps.z() * kGyroCountsPerDps), ClampToInt16(mag_ut.x() * kMagCountsPerUt),
      ClampToInt16(mag_ut.y() * kMagCountsPerUt), ClampToInt16(mag_ut.z() * kMagCountsPerUt));
  return line;
}

std::string DeviceScript::Next() {
  std::string bytes = RawLine();
  if (options_.binary_noise) {
    std::uniform_int_distribution<int> byte(0, 255);
    for (char& c : bytes) c = static_cast<char>(byte(random_));
  }
  ++samples_;
  if (options_.cut_every_lines > 0 && samples_ % options_.cut_every_lines == 0) {
    bytes.resize(bytes.size() / 2);  // The rest lost (an overrun): it runs into the next line.
  }
  if (options_.text_every_lines > 0 && samples_ % options_.text_every_lines == 0) {
    bytes += "# battery 3.9V\r\n";
  }
  Advance(1.0 / options_.rate_hz);
  return bytes;
}

std::string DeviceText(const LiveDeviceOptions& options, long samples) {
  DeviceScript script(options);
  std::string text;
  for (long i = 0; i < samples; ++i) text += script.Next();
  return text;
}

LiveDevice::LiveDevice(const LiveDeviceOptions& options, Link link)
    : options_(options), link_(link) {}

int ListenOnLoopback(int* port) {
  const int listener = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t length = sizeof(address);
  if (listener < 0 || bind(listener, reinterpret_cast<sockaddr*>(&address), length) != 0 ||
      listen(listener, 1) != 0 ||
      getsockname(listener, reinterpret_cast<sockaddr*>(&address), &length) != 0) {
    const int saved = errno;  // close() must not change what the caller reports.
    if (listener >= 0) close(listener);
    errno = saved;
    return -1;
  }
  *port = ntohs(address.sin_port);
  return listener;
}

std::unique_ptr<LiveDevice> LiveDevice::Start(const LiveDeviceOptions& options, Link link,
                                              std::string* error) {
  std::unique_ptr<LiveDevice> device(new LiveDevice(options, link));
  device->truth_ = DeviceScript(options).truth();
  if (link == Link::kPty) {
    // Raw from the start, so that nothing is echoed back before the host sets raw mode itself;
    // the slave is closed at once: the master polls POLLHUP until the host opens the path.
    termios raw{};
    cfmakeraw(&raw);
    int master = -1, slave = -1;
    char path[256];
    if (openpty(&master, &slave, path, &raw, nullptr) != 0) {
      *error = std::string("openpty: ") + std::strerror(errno);
      return nullptr;
    }
    close(slave);
    fcntl(master, F_SETFD, FD_CLOEXEC);
    fcntl(master, F_SETFL, fcntl(master, F_GETFL) | O_NONBLOCK);
    device->master_fd_ = master;
    device->address_ = path;
  } else {
    const int listener = ListenOnLoopback(&device->tcp_port_);
    if (listener < 0) {
      *error = std::string("listen on 127.0.0.1: ") + std::strerror(errno);
      return nullptr;
    }
    device->listen_fd_ = listener;
    device->address_ = "127.0.0.1:" + std::to_string(device->tcp_port_);
  }
  device->thread_ = std::thread([raw = device.get()] { raw->Run(); });
  return device;
}

LiveDevice::~LiveDevice() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  CloseLink();
  if (listen_fd_ >= 0) close(listen_fd_);
}

// Until the host opens the pty's slave (POLLHUP clears) or connects; false when stopped.
bool LiveDevice::AwaitConnection() {
  while (!stop_) {
    if (link_ == Link::kPty) {
      std::unique_lock<std::mutex> lock(link_mutex_);
      pollfd entry{master_fd_, POLLOUT, 0};
      if (master_fd_ < 0) return false;  // Unplugged before the host opened it.
      if (poll(&entry, 1, 0) >= 0 && (entry.revents & POLLHUP) == 0) return true;
      lock.unlock();
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      continue;
    }
    pollfd entry{listen_fd_, POLLIN, 0};
    if (poll(&entry, 1, kPollSliceMs) > 0) {
      const int connection = accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK);
      if (connection >= 0) {
        std::lock_guard<std::mutex> lock(link_mutex_);
        master_fd_ = connection;
        return true;
      }
    }
  }
  return false;
}

// Reads what the host wrote; stops the stream when the host closed its end.
void LiveDevice::Drain() {
  std::lock_guard<std::mutex> lock(link_mutex_);
  if (master_fd_ < 0) return;
  char buffer[4096];
  while (true) {
    const ssize_t count = read(master_fd_, buffer, sizeof(buffer));
    if (count > 0) {
      std::lock_guard<std::mutex> data_lock(mutex_);
      received_.append(buffer, static_cast<std::size_t>(count));
      continue;
    }
    if (count < 0 && (errno == EAGAIN || errno == EINTR)) return;
    done_ = true;  // 0 or EIO: the host closed the port or the connection.
    return;
  }
}

bool LiveDevice::SendAll(const std::string& bytes) {
  std::size_t sent = 0;
  while (sent < bytes.size() && !stop_) {
    ssize_t count = -1;
    {
      std::lock_guard<std::mutex> lock(link_mutex_);
      if (master_fd_ < 0) return false;
      count = send(master_fd_, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
      if (count < 0 && errno == ENOTSOCK) {
        count = write(master_fd_, bytes.data() + sent, bytes.size() - sent);
      }
    }
    if (count > 0) {
      std::lock_guard<std::mutex> data_lock(mutex_);
      sent_.append(bytes, sent, static_cast<std::size_t>(count));
      sent += static_cast<std::size_t>(count);
    } else if (count < 0 && (errno == EAGAIN || errno == EINTR)) {
      Drain();  // The host is not reading: wait, but keep taking what it writes.
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    } else {
      return false;
    }
  }
  return sent == bytes.size();
}

// One sample period at a time, paced from the connection's start; a pause longer than 100 ms
// (the host not reading) restarts the pacing, so that the device never bursts to catch up.
void LiveDevice::Run() {
  if (!AwaitConnection()) {
    done_ = true;
    return;
  }
  DeviceScript script(options_);
  const auto period = std::chrono::duration<double>(1.0 / options_.rate_hz);
  auto start = Clock::now();
  long paced = 0;
  while (!stop_ && !done_) {
    const long samples = script.samples();
    if (options_.unplug_after_lines >= 0 && samples >= options_.unplug_after_lines) {
      CloseLink();
      break;
    }
    if (options_.silent_after_lines >= 0 && samples >= options_.silent_after_lines) break;
    if (!SendAll(script.Next())) break;
    lines_sent_ = script.samples();
    ++paced;
    const auto next = start + std::chrono::duration_cast<Clock::duration>(paced * period);
    if (Clock::now() > next + std::chrono::milliseconds(100)) start = Clock::now(), paced = 0;
    while (!stop_ && !done_ && Clock::now() < next) {
      Drain();
      std::this_thread::sleep_for(
          std::min<Clock::duration>(next - Clock::now(), std::chrono::milliseconds(2)));
    }
  }
  done_ = true;
  // Silent, stopped or unplugged: keep taking what the host writes (the calibration packet).
  while (!stop_) {
    Drain();
    std::this_thread::sleep_for(std::chrono::milliseconds(kPollSliceMs));
  }
}

void LiveDevice::CloseLink() {
  std::lock_guard<std::mutex> lock(link_mutex_);
  if (master_fd_ >= 0) close(master_fd_);
  master_fd_ = -1;
}

void LiveDevice::Unplug() { CloseLink(); }

std::string LiveDevice::SentBytes() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return sent_;
}

std::string LiveDevice::ReceivedBytes() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return received_;
}

bool LiveDevice::WaitForReceived(std::size_t bytes, int timeout_ms) const {
  const auto deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
  while (Clock::now() < deadline) {
    if (ReceivedBytes().size() >= bytes) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return ReceivedBytes().size() >= bytes;
}

bool LiveDevice::WaitUntilDone(int timeout_ms) const {
  const auto deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
  while (!done_ && Clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return done_;
}

}  // namespace ironfit
