// The page `ironfit live --http` serves: one self-contained HTML document (inline style and
// script, system fonts, nothing fetched from elsewhere) that follows the live session's
// snapshots through server-sent events and redraws them.
#ifndef IRONFIT_REPORT_LIVE_PAGE_H_
#define IRONFIT_REPORT_LIVE_PAGE_H_

#include <string>

namespace ironfit {

// The page, titled TITLE (escaped; e.g. "ironfit live: /dev/ttyACM0"). Its script opens an
// EventSource on "events" (relative to the page, so it works behind any path prefix) and on
// each message, one snapshot as report/live_snapshot.h makes it, redraws: the state and its
// message, the settle progress, the sample counts, the coverage map (zones as rows, +Z at the
// top, empty cells marked), the missing orientations, the fit, every gate, and the calibrated
// points in three projections with the fitted circle. Before the first message it says
// "waiting for samples"; when the stream fails, "disconnected" (the last numbers stay).
std::string LivePageHtml(const std::string& title);

}  // namespace ironfit

#endif  // IRONFIT_REPORT_LIVE_PAGE_H_
