#include "tools/live_loop.h"

#include <poll.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <vector>

#include "common/utf8.h"
#include "report/live_view.h"

namespace ironfit {

namespace {

volatile std::sig_atomic_t interrupted = 0;

void OnInterrupt(int) {
  interrupted = 1;
  std::signal(SIGINT, SIG_DFL);  // A second Ctrl-C ends the process as usual.
}

// The view five times a second (the floor for a person watching the sphere fill), the
// progress line once a second, refits at most four times a second (a refit at 10,000 kept
// samples takes about 20 ms: docs/performance.md).
constexpr double kViewPeriodS = 0.2;
constexpr double kProgressPeriodS = 1.0;
constexpr double kRefitPeriodS = 0.25;
constexpr int kReadWaitMs = 50;
// Before the first sample: this many bytes, a quarter of them not text, is a wrong baud rate
// (at the wrong rate a UART delivers mostly bytes that are not printable ASCII nor UTF-8).
constexpr uint64_t kNoiseProbeBytes = 1024;

// Bytes of a line that text does not have: control characters, and every byte of a line that
// is not UTF-8.
std::size_t NoiseBytes(const std::string& line) {
  if (!IsUtf8(line)) return line.size();
  std::size_t noise = 0;
  for (const char c : line) {
    const unsigned char byte = static_cast<unsigned char>(c);
    noise += (byte < 0x20 && byte != '\t' && byte != '\r') || byte == 0x7f;
  }
  return noise;
}

// Whether Enter was pressed: a line waiting on standard input, read and dropped.
bool EnterPressed() {
  pollfd keyboard = {STDIN_FILENO, POLLIN, 0};
  if (poll(&keyboard, 1, 0) <= 0 || !(keyboard.revents & (POLLIN | POLLHUP))) return false;
  char bytes[256];
  const ssize_t n = read(STDIN_FILENO, bytes, sizeof(bytes));
  return n > 0;
}

class LiveLoop {
 public:
  LiveLoop(LineSource* source, LiveSession* session, const LiveLoopOptions& options)
      : source_(source), session_(session), options_(options) {}

  LiveLoopResult Run();

 private:
  double Now() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  // Reads what arrived; false with result_ set when the stream ended or failed.
  bool ReadStream(double now_s);
  // Whether the run is over for any reason but the stream's (result_ set).
  bool Ended(double now_s);
  void Show(double now_s, bool final);
  LiveState State() const;

  LineSource* source_;
  LiveSession* session_;
  LiveLoopOptions options_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  LiveLoopResult result_;
  bool over_ = false;
  double last_data_s_ = 0.0;
  double last_view_s_ = -1e9;
  double last_progress_s_ = -1e9;
  double last_refit_s_ = -1e9;
  uint64_t bytes_before_sample_ = 0;
  uint64_t noise_before_sample_ = 0;
};

bool LiveLoop::ReadStream(double now_s) {
  std::vector<std::string> lines;
  const ReadResult read = source_->ReadLines(kReadWaitMs, &lines);
  for (const std::string& line : lines) {
    if (options_.record) *options_.record += line + "\n";
    if (session_->counts().samples == 0) {
      bytes_before_sample_ += line.size() + 1;
      noise_before_sample_ += NoiseBytes(line);
    }
    session_->AddLine(line);
  }
  if (!lines.empty()) last_data_s_ = now_s;
  const auto fault = [&](LiveEnd end, const std::string& message) {
    result_ = {end, message, now_s};
    return false;
  };
  if (read == ReadResult::kEnded && options_.stream_is_input) {
    return fault(LiveEnd::kInputEnd, "the input ended");
  }
  if (read == ReadResult::kEnded) {
    return fault(LiveEnd::kFault, source_->name() + " closed the stream");
  }
  if (read == ReadResult::kFailed) return fault(LiveEnd::kFault, source_->failure());
  if (session_->counts().samples == 0 && bytes_before_sample_ >= kNoiseProbeBytes &&
      4 * noise_before_sample_ >= bytes_before_sample_) {
    return fault(LiveEnd::kFault,
                 "the bytes from " + source_->name() +
                     " are not text: is the baud rate right? (--baud; MotionCal's sketches "
                     "print at 115200)");
  }
  if (!options_.stream_is_input && now_s - last_data_s_ > options_.silence_s) {
    return fault(LiveEnd::kFault, "nothing arrived from " + source_->name() + " for " +
                                      std::to_string(static_cast<int>(options_.silence_s)) +
                                      " s (--silence_s): is the board still printing?");
  }
  return true;
}

bool LiveLoop::Ended(double now_s) {
  const auto end = [&](LiveEnd why, const std::string& message) {
    result_ = {why, message, now_s};
    return true;
  };
  if (!session_->status().ok()) return end(LiveEnd::kBadInput, session_->status().message());
  if (interrupted) return end(LiveEnd::kUser, "stopped by Ctrl-C");
  if (options_.keyboard && EnterPressed()) return end(LiveEnd::kUser, "stopped by Enter");
  if (options_.until_samples > 0 && session_->counts().samples >= options_.until_samples) {
    return end(LiveEnd::kUntil, "--until: " + std::to_string(options_.until_samples) + " samples");
  }
  if (options_.until_seconds > 0 && now_s >= options_.until_seconds) {
    return end(LiveEnd::kUntil, "--until: " + std::to_string(options_.until_seconds) + " s");
  }
  if (session_->Settled(now_s)) return end(LiveEnd::kSettled, "every gate held: done");
  return false;
}

LiveState LiveLoop::State() const {
  if (over_) {
    return result_.end == LiveEnd::kFault || result_.end == LiveEnd::kBadInput ? LiveState::kFault
           : result_.end == LiveEnd::kUser                                     ? LiveState::kStopped
                                                                               : LiveState::kDone;
  }
  if (session_->counts().samples == 0) return LiveState::kWaiting;
  return session_->HeldSeconds(Now()) > 0.0 ? LiveState::kSettling : LiveState::kCollecting;
}

void LiveLoop::Show(double now_s, bool final) {
  const bool view_due = now_s - last_view_s_ >= kViewPeriodS;
  const bool progress_due = now_s - last_progress_s_ >= kProgressPeriodS;
  if (!final && !view_due && !(progress_due && !options_.terminal)) return;
  const LiveSnapshot snapshot =
      MakeLiveSnapshot(*session_, source_->name(), State(), over_ ? result_.message : "", now_s);
  if (options_.http && (view_due || final)) options_.http->Publish(LiveSnapshotText(snapshot));
  if (view_due || final) last_view_s_ = now_s;
  if (options_.terminal && (view_due || final)) {
    const std::string keys = final               ? ""
                             : options_.keyboard ? "Enter or Ctrl-C: stop"
                                                 : "Ctrl-C: stop";
    std::string screen = "\033[H";  // Home, then each line cleared to its end: no flicker.
    for (const char c : FormatLiveView(snapshot, keys))
      screen += c == '\n' ? "\033[K\n" : std::string(1, c);
    *options_.view << screen << "\033[J" << std::flush;
  } else if (!options_.terminal && (progress_due || final)) {
    last_progress_s_ = now_s;
    *options_.view << FormatLiveProgressLine(snapshot) << "\n";
    // The last screen once, for the log: the map and the missing orientations are only there.
    if (final) *options_.view << "\n" << FormatLiveView(snapshot, "") << "\n";
    *options_.view << std::flush;
  }
}

LiveLoopResult LiveLoop::Run() {
  if (options_.terminal) *options_.view << "\033[2J";
  while (true) {
    const double now_s = Now();
    if (!ReadStream(now_s) || Ended(now_s)) break;
    if (now_s - last_refit_s_ >= kRefitPeriodS && session_->Refit(now_s)) last_refit_s_ = now_s;
    Show(now_s, false);
  }
  over_ = true;
  session_->Refit(Now());  // The samples of the last moments, for the last view.
  Show(Now(), true);
  return result_;
}

}  // namespace

void InstallLiveInterrupt() {
  interrupted = 0;
  struct sigaction action = {};
  action.sa_handler = OnInterrupt;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
}

LiveLoopResult RunLiveLoop(LineSource* source, LiveSession* session,
                           const LiveLoopOptions& options) {
  return LiveLoop(source, session, options).Run();
}

LiveSnapshot MakeLiveSnapshot(const LiveSession& session, const std::string& source,
                              LiveState state, const std::string& message, double elapsed_s) {
  LiveSnapshot snapshot;
  session.FillSnapshot(&snapshot);
  snapshot.source = source;
  snapshot.state = state;
  snapshot.message = message;
  snapshot.elapsed_s = elapsed_s;
  snapshot.settle_held_s = session.HeldSeconds(elapsed_s);
  return snapshot;
}

}  // namespace ironfit
