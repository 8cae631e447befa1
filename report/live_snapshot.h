// What `ironfit live` knows at one moment, for its terminal view (report/live_view.h), its
// progress line and its page (report/live_page.h, as JSON: LiveSnapshotJson). Plain data: the
// live session (pipeline/live_session.h) fills it.
#ifndef IRONFIT_REPORT_LIVE_SNAPSHOT_H_
#define IRONFIT_REPORT_LIVE_SNAPSHOT_H_

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "solver/coverage.h"
#include "solver/verdict.h"

namespace ironfit {

// The lines of the stream so far.
struct LiveCounts {
  int64_t received = 0;       // Lines received, whatever they hold.
  int64_t samples = 0;        // Sample lines read.
  int64_t kept = 0;           // Samples kept for the fit.
  int64_t dropped_close = 0;  // Samples closer than the spacing to one kept: not kept.
  int64_t other = 0;          // Text lines, headers, MotionCal's Cal1:/Cal2:.
  int64_t bad = 0;            // Sample lines its reader refused (cut, out of range, noise).
};

enum class LiveState {
  kWaiting,     // No sample yet.
  kCollecting,  // Samples arrive; a gate fails, or there is no fit yet.
  kSettling,    // Every gate holds; waiting out --settle_s.
  kDone,        // Finished by itself (settled) or by --until.
  kStopped,     // Stopped by the user (Enter, Ctrl-C).
  kFault,       // The stream failed: unplugged, silent, noise.
};
const char* LiveStateName(LiveState state);

struct LiveSnapshot {
  std::string source;  // "/dev/ttyACM0", "standard input", "host:port".
  std::string format;  // "MotionCal Raw:", "CSV", "" until told.
  LiveState state = LiveState::kWaiting;
  std::string message;  // The fault, or what to do next, in words; may be "".
  double elapsed_s = 0.0;
  LiveCounts counts;
  double spacing_ut = 0.0;
  // Of the kept samples, calibrated by the current fit (by their min/max before one).
  std::array<int, kCoverageCells> cells{};
  double coverage_fraction = 0.0;
  std::vector<std::string> missing;  // Orientations not visited, in words.
  bool has_fit = false;
  std::string no_fit_reason;  // Without a fit: why ("12 samples, 20 needed", the fit's reason).
  double rms_percent = 0.0;
  double direction_uncertainty_deg = 0.0;  // 1σ, worst direction.
  double field_ut = 0.0;
  Eigen::Vector3d offset_ut = Eigen::Vector3d::Zero();
  Eigen::Matrix3d soft_iron = Eigen::Matrix3d::Identity();
  std::vector<GateResult> gates;  // Every gate that is on; empty without a fit.
  double settle_held_s = 0.0;     // How long every gate has held.
  double settle_needed_s = 0.0;   // --settle_s.
  // Calibrated kept samples, µT, at most kLiveSnapshotPoints (evenly chosen), for plots.
  std::vector<Eigen::Vector3d> points_ut;
};

inline constexpr std::size_t kLiveSnapshotPoints = 2000;

// The schema the live page reads (docs/cli.md, "Calibrate live").
nlohmann::json LiveSnapshotJson(const LiveSnapshot& snapshot);
// That JSON as text: bytes that are not UTF-8 (a port's name, a line's reason) become U+FFFD,
// where nlohmann's dump() would throw.
std::string LiveSnapshotText(const LiveSnapshot& snapshot);

}  // namespace ironfit

#endif  // IRONFIT_REPORT_LIVE_SNAPSHOT_H_
