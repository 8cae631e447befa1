// The simulated board of the live tests: it streams MotionCal `Raw:` lines (io/motioncal.h) of
// a synthetic distorted sphere, turned as a person turns a board, over a pseudo-terminal (the
// test gives address() to `ironfit live --port=`) or a TCP socket on 127.0.0.1 (for
// --connect), and keeps every byte the host sends back (the calibration packet).
//
// The motion is a person's who watches the live view's coverage map (solver/coverage.h): one
// slerp after another, each toward the nearest cell the field has not passed through yet, at a
// rate drawn from turn_min_dps..turn_max_dps about a fixed body axis, twisted about the field at
// random so that gravity moves too. At the defaults (60-90 °/s) every cell is reached within
// about 30 s (27-32 s over seeds 1-20; tests/line_source_test.cc checks 40 s), then a new round
// starts. The accelerometer reads gravity in the body frame (8192 counts/g), the gyroscope the
// body-frame angular rate (16 counts/(°/s)), the magnetometer m = A·B_body + offset + noise in 0.1
// µT counts, with truth() the Calibration that undoes it. Everything is deterministic given the
// seed (one std::mt19937_64).
#ifndef IRONFIT_TESTS_LIVE_DEVICE_H_
#define IRONFIT_TESTS_LIVE_DEVICE_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "solver/calibration.h"
#include "solver/coverage.h"

namespace ironfit {

struct LiveDeviceOptions {
  double rate_hz = 100.0;  // Sample lines a second (paced in real time).
  std::uint64_t seed = 1;
  double field_ut = 48.0;
  double inclination_deg = 60.0;  // The field's dip below the horizontal.
  Eigen::Vector3d offset_ut = Eigen::Vector3d(20.0, -15.0, 35.0);
  // A, the symmetric soft-iron distortion (about 10 % off-diagonal).
  Eigen::Matrix3d distortion = (Eigen::Matrix3d() << 1.06, 0.10, -0.07,  //
                                0.10, 0.94, 0.09,                        //
                                -0.07, 0.09, 1.01)
                                   .finished();
  double noise_ut = 0.15;  // Per axis, measurement space.
  double accel_noise_g = 0.005;
  double gyro_noise_dps = 0.3;
  double turn_min_dps = 60.0;
  double turn_max_dps = 90.0;

  // Faults and habits of real boards.
  double rest_s = 0.0;           // Lies still (no turning) for the first rest_s seconds.
  long unplug_after_lines = -1;  // Closes the port after that many sample lines.
  long silent_after_lines = -1;  // Stops sending after that many (stays open, silent).
  bool binary_noise = false;     // Random bytes at the same byte rate (a wrong baud rate).
  int cut_every_lines = 0;       // Every Nth sample line loses its second half (overrun).
  int text_every_lines = 0;      // "# battery 3.9V" after every Nth sample line.
};

// The lines themselves, one step at a time, without any transport: the live device's source,
// and what a test feeds through a pipe or compares a recording with.
class DeviceScript {
 public:
  explicit DeviceScript(const LiveDeviceOptions& options);
  // The bytes of the next sample period: one Raw: line with CRLF (cut, or followed by a text
  // line, as the options say), or random bytes under binary_noise.
  std::string Next();
  // The calibration that maps the magnetometer (in µT) onto the field sphere.
  const Calibration& truth() const { return truth_; }
  long samples() const { return samples_; }
  double time_s() const { return samples_ / options_.rate_hz; }

  // The orientation at the current time (body to world) and its angular rate in the body
  // frame, °/s: for tests of the motion itself.
  Eigen::Quaterniond orientation() const { return orientation_; }
  Eigen::Vector3d body_rate_dps() const { return body_rate_dps_; }

 private:
  void Advance(double step_s);
  void StartSegment();
  Eigen::Vector3d FieldBody() const;  // The field's direction in the body frame, unit.
  std::string RawLine();

  LiveDeviceOptions options_;
  Calibration truth_;
  std::mt19937_64 random_;
  std::array<bool, kCoverageCells> visited_{};  // Cells the field has passed this round.
  Eigen::Quaterniond orientation_ = Eigen::Quaterniond::Identity();
  Eigen::Vector3d segment_axis_ = Eigen::Vector3d::UnitX();  // Body frame.
  double segment_left_deg_ = 0.0;
  double segment_rate_dps_ = 0.0;
  Eigen::Vector3d body_rate_dps_ = Eigen::Vector3d::Zero();
  long samples_ = 0;
};

// A listening socket on 127.0.0.1 at a free port (set in *port); -1 with errno on failure.
int ListenOnLoopback(int* port);

// The whole text of the first `samples` sample periods (no pacing).
std::string DeviceText(const LiveDeviceOptions& options, long samples);

// A running simulated board: a thread paces DeviceScript at rate_hz into a pseudo-terminal's
// master or a TCP connection and reads what the host writes back. It starts streaming when the
// host opens the port (the master stops polling POLLHUP) or connects, so the host's first line
// is the script's first, and it stops when the host closes it.
class LiveDevice {
 public:
  enum class Link { kPty, kTcp };

  // nullptr and *error on failure (openpty, socket).
  static std::unique_ptr<LiveDevice> Start(const LiveDeviceOptions& options, Link link,
                                           std::string* error);
  ~LiveDevice();  // Stops the thread and closes everything.
  LiveDevice(const LiveDevice&) = delete;
  LiveDevice& operator=(const LiveDevice&) = delete;

  // kPty: the slave's path for --port=. kTcp: "127.0.0.1:PORT" for --connect=.
  const std::string& address() const { return address_; }
  int tcp_port() const { return tcp_port_; }
  const Calibration& truth() const { return truth_; }

  long lines_sent() const { return lines_sent_.load(); }
  std::string SentBytes() const;      // Every byte written so far.
  std::string ReceivedBytes() const;  // Every byte the host wrote back so far.
  // Waits up to timeout_ms until at least `bytes` have come back; whether they did.
  bool WaitForReceived(std::size_t bytes, int timeout_ms) const;
  // Waits up to timeout_ms until the script is done (unplugged, silent or stopped).
  bool WaitUntilDone(int timeout_ms) const;
  // Unplugs now: closes the master (or the connection).
  void Unplug();

 private:
  LiveDevice(const LiveDeviceOptions& options, Link link);
  void Run();
  bool AwaitConnection();
  bool SendAll(const std::string& bytes);
  void Drain();
  void CloseLink();

  LiveDeviceOptions options_;
  Link link_;
  Calibration truth_;
  std::string address_;
  int tcp_port_ = 0;
  int master_fd_ = -1;  // The pty master, or the accepted TCP connection.
  int listen_fd_ = -1;
  std::atomic<bool> stop_{false};
  std::atomic<bool> done_{false};
  std::atomic<long> lines_sent_{0};
  mutable std::mutex mutex_;
  std::string sent_;
  std::string received_;
  std::mutex link_mutex_;  // Guards master_fd_ against Unplug from the test's thread.
  std::thread thread_;
};

}  // namespace ironfit

#endif  // IRONFIT_TESTS_LIVE_DEVICE_H_
