// What `ironfit live` shows while the device turns: on a terminal, a whole screen redrawn
// several times a second (FormatLiveView); when standard output is a file or a pipe, one
// progress line a second (FormatLiveProgressLine). Both from a LiveSnapshot.
#ifndef IRONFIT_REPORT_LIVE_VIEW_H_
#define IRONFIT_REPORT_LIVE_VIEW_H_

#include <string>

#include "report/live_snapshot.h"

namespace ironfit {

// The screen, lines ending in "\n", no escape sequences (the caller positions the cursor): the
// counts, the equal-area coverage map with its empty cells marked, the missing orientations in
// words, the fit's rms, direction uncertainty, field and offset, every gate with its value and
// limit, and how long the gates have held. `keys` is the last line ("Enter or Ctrl-C: stop").
std::string FormatLiveView(const LiveSnapshot& snapshot, const std::string& keys);

// "live 12.4 s: 1234 lines, 800 kept (400 dropped), coverage 83 %, rms 0.81 %, direction
// 0.22°, gates: max_rms_percent fails ..." on one line, without "\n".
std::string FormatLiveProgressLine(const LiveSnapshot& snapshot);

// The coverage map alone: zones as rows from +Z (top) to −Z, sectors as columns from 0° of
// longitude (+X) towards +Y; '#' a cell with 3 or more kept samples, '+' 1 or 2, '.' empty.
std::string FormatCoverageMap(const std::array<int, kCoverageCells>& cells);

}  // namespace ironfit

#endif  // IRONFIT_REPORT_LIVE_VIEW_H_
