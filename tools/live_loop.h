// The loop of `ironfit live` (live_command.cc): reads the stream, feeds the live session, refits,
// redraws the view (a terminal screen five times a second, else a progress line a second),
// publishes the page's snapshot, and ends when the gates have settled, at --until, on Enter or
// Ctrl-C, or at a fault of the stream.
#ifndef IRONFIT_TOOLS_LIVE_LOOP_H_
#define IRONFIT_TOOLS_LIVE_LOOP_H_

#include <cstdint>
#include <ostream>
#include <string>

#include "io/line_source.h"
#include "pipeline/live_session.h"
#include "service/live_http.h"

namespace ironfit {

struct LiveLoopOptions {
  int64_t until_samples = 0;     // --until=samples=N: sample lines read; 0: off.
  double until_seconds = 0;      // --until=seconds=N; 0: off.
  double silence_s = 5.0;        // A port or socket that sends nothing this long is a fault.
  bool stream_is_input = false;  // --input: its end is the end of the samples, not a fault.
  bool terminal = false;         // `view` is a terminal: redraw a screen; else progress lines.
  bool keyboard = false;         // Enter on standard input stops.
  std::ostream* view = nullptr;
  std::string* record = nullptr;  // Every line received, with "\n", when --record is given.
  LiveHttpServer* http = nullptr;
};

enum class LiveEnd {
  kSettled,   // Every gate held for --settle_s.
  kUntil,     // --until was reached.
  kInputEnd,  // --input ended.
  kUser,      // Enter or Ctrl-C.
  kFault,     // The stream failed: unplugged, closed, silent, noise.
  kBadInput,  // The samples contradict the flags (the session's status).
};

struct LiveLoopResult {
  LiveEnd end = LiveEnd::kUser;
  std::string message;  // What ended it, in words.
  double elapsed_s = 0.0;
};

// Ctrl-C sets a flag the loop polls (the first time; the second ends the process as usual).
void InstallLiveInterrupt();

LiveLoopResult RunLiveLoop(LineSource* source, LiveSession* session,
                           const LiveLoopOptions& options);

// The snapshot of the session now, for the view and the page.
LiveSnapshot MakeLiveSnapshot(const LiveSession& session, const std::string& source,
                              LiveState state, const std::string& message, double elapsed_s);

}  // namespace ironfit

#endif  // IRONFIT_TOOLS_LIVE_LOOP_H_
