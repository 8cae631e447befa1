#include "report/live_view.h"

#include <cstdio>

#include "report/svg_draw.h"
#include "report/text_table.h"
#include "report/verdict.h"

namespace ironfit {

namespace {

// The rows of the view about the fit: the numbers, then one row per gate.
std::string FitLines(const LiveSnapshot& snapshot) {
  if (!snapshot.has_fit) return "fit       none yet: " + snapshot.no_fit_reason + "\n";
  char line[256];
  std::snprintf(line, sizeof(line),
                "fit       rms %.2f %%   direction uncertainty %.2f° (1σ)   field %.1f µT   "
                "offset %.1f %.1f %.1f µT\n",
                snapshot.rms_percent, snapshot.direction_uncertainty_deg, snapshot.field_ut,
                snapshot.offset_ut.x(), snapshot.offset_ut.y(), snapshot.offset_ut.z());
  TextTable gates;
  gates.AddRow({"gate", "value", "limit", ""});
  for (const GateResult& gate : snapshot.gates) {
    gates.AddRow({gate.gate, FormatGateValue(gate.gate, gate.value),
                  FormatGateValue(gate.gate, gate.limit), gate.passed ? "pass" : "FAIL"});
  }
  return line + gates.Render("          ");
}

std::string SettleLine(const LiveSnapshot& snapshot) {
  char line[160];
  if (snapshot.state == LiveState::kSettling || snapshot.state == LiveState::kDone) {
    std::snprintf(line, sizeof(line), "settle    every gate has held %.1f of %.1f s\n",
                  snapshot.settle_held_s, snapshot.settle_needed_s);
  } else {
    std::snprintf(line, sizeof(line), "settle    waiting for every gate to pass (then %.1f s)\n",
                  snapshot.settle_needed_s);
  }
  return line;
}

}  // namespace

std::string FormatCoverageMap(const std::array<int, kCoverageCells>& cells) {
  std::string map = "          z \\ lon°";
  char cell_text[16];
  for (int sector = 0; sector < kCoverageSectors; ++sector) {
    std::snprintf(cell_text, sizeof(cell_text), "%4d", sector * 360 / kCoverageSectors);
    map += cell_text;
  }
  map += "\n";
  for (int zone = kCoverageZones - 1; zone >= 0; --zone) {
    const double z_centre = -1.0 + (zone + 0.5) * 2.0 / kCoverageZones;
    std::snprintf(cell_text, sizeof(cell_text), "%+5.1f", z_centre);
    map += std::string("          ") +
           (zone == kCoverageZones - 1 ? "+Z"
            : zone == 0                ? "-Z"
                                       : "  ") +
           cell_text + "    ";
    for (int sector = 0; sector < kCoverageSectors; ++sector) {
      const int count = cells[zone * kCoverageSectors + sector];
      map += std::string("   ") + (count >= 3 ? '#' : count > 0 ? '+' : '.');
    }
    map += "\n";
  }
  return map;
}

std::string FormatLiveView(const LiveSnapshot& snapshot, const std::string& keys) {
  const LiveCounts& counts = snapshot.counts;
  char line[320];
  std::string view;
  std::snprintf(line, sizeof(line), "ironfit live   %s%s%s   %.1f s   %s\n",
                snapshot.source.c_str(), snapshot.format.empty() ? "" : " · ",
                snapshot.format.c_str(), snapshot.elapsed_s, LiveStateName(snapshot.state));
  view += line;
  if (!snapshot.message.empty()) view += "          " + snapshot.message + "\n";
  std::snprintf(line, sizeof(line),
                "samples   %lld received, %lld kept, %lld dropped (within %.1f µT of one kept); "
                "%lld other lines, %lld bad\n",
                static_cast<long long>(counts.samples), static_cast<long long>(counts.kept),
                static_cast<long long>(counts.dropped_close), snapshot.spacing_ut,
                static_cast<long long>(counts.other), static_cast<long long>(counts.bad));
  view += line;
  std::snprintf(line, sizeof(line),
                "coverage  %.0f %% of 100 equal-area cells   (# 3 or more kept, + 1-2, . empty)\n",
                100.0 * snapshot.coverage_fraction);
  view += line;
  view += FormatCoverageMap(snapshot.cells);
  if (snapshot.missing.empty()) {
    view += "missing   nothing: every part of the sphere has samples\n";
  } else {
    // Each on lines of at most 100 columns, the view's width: continuations indented by two.
    for (std::size_t k = 0; k < snapshot.missing.size(); ++k) {
      const std::vector<std::string> parts = svg::Wrap(snapshot.missing[k], 88);
      for (std::size_t line = 0; line < parts.size(); ++line) {
        view += (line > 0 ? "            "
                 : k == 0 ? "missing   "
                          : "          ") +
                parts[line] + "\n";
      }
    }
  }
  view += FitLines(snapshot);
  view += SettleLine(snapshot);
  view += keys + "\n";
  return view;
}

std::string FormatLiveProgressLine(const LiveSnapshot& snapshot) {
  const LiveCounts& counts = snapshot.counts;
  char line[320];
  std::snprintf(
      line, sizeof(line),
      "live %.1f s %s: %lld samples, %lld kept (%lld dropped), %lld bad, %lld other lines, "
      "coverage %.0f %%",
      snapshot.elapsed_s, LiveStateName(snapshot.state), static_cast<long long>(counts.samples),
      static_cast<long long>(counts.kept), static_cast<long long>(counts.dropped_close),
      static_cast<long long>(counts.bad), static_cast<long long>(counts.other),
      100.0 * snapshot.coverage_fraction);
  std::string text = line;
  if (!snapshot.has_fit) return text + ", no fit yet";
  std::snprintf(line, sizeof(line), ", rms %.2f %%, direction %.2f°", snapshot.rms_percent,
                snapshot.direction_uncertainty_deg);
  text += line;
  std::string failed;
  for (const GateResult& gate : snapshot.gates) {
    if (!gate.passed) failed += (failed.empty() ? "" : "; ") + FormatFailedGate(gate);
  }
  return text + (failed.empty() ? ", every gate passes" : ", fails: " + failed);
}

}  // namespace ironfit
