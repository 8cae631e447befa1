#include "report/live_snapshot.h"

#include <cmath>

namespace ironfit {

namespace {

// JSON has no NaN or infinity: a value that is not finite is null.
nlohmann::json Number(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

nlohmann::json Vector(const Eigen::Vector3d& v) {
  return nlohmann::json::array({Number(v.x()), Number(v.y()), Number(v.z())});
}

}  // namespace

const char* LiveStateName(LiveState state) {
  switch (state) {
    case LiveState::kWaiting:
      return "waiting";
    case LiveState::kCollecting:
      return "collecting";
    case LiveState::kSettling:
      return "settling";
    case LiveState::kDone:
      return "done";
    case LiveState::kStopped:
      return "stopped";
    case LiveState::kFault:
      return "fault";
  }
  return "unknown";
}

nlohmann::json LiveSnapshotJson(const LiveSnapshot& snapshot) {
  nlohmann::json json;
  json["source"] = snapshot.source;
  json["format"] = snapshot.format;
  json["state"] = LiveStateName(snapshot.state);
  json["message"] = snapshot.message;
  json["elapsed_s"] = Number(snapshot.elapsed_s);
  const LiveCounts& counts = snapshot.counts;
  json["lines"] = {{"received", counts.received}, {"samples", counts.samples},
                   {"kept", counts.kept},         {"dropped_close", counts.dropped_close},
                   {"other", counts.other},       {"bad", counts.bad}};
  json["spacing_ut"] = Number(snapshot.spacing_ut);
  json["coverage"] = {{"fraction", Number(snapshot.coverage_fraction)}, {"cells", snapshot.cells}};
  json["missing"] = snapshot.missing;
  if (snapshot.has_fit) {
    nlohmann::json soft_iron = nlohmann::json::array();
    for (int row = 0; row < 3; ++row) {
      soft_iron.push_back(Vector(snapshot.soft_iron.row(row).transpose()));
    }
    json["fit"] = {{"rms_percent", Number(snapshot.rms_percent)},
                   {"direction_uncertainty_deg", Number(snapshot.direction_uncertainty_deg)},
                   {"field_ut", Number(snapshot.field_ut)},
                   {"offset_ut", Vector(snapshot.offset_ut)},
                   {"soft_iron", soft_iron}};
  } else {
    json["fit"] = nullptr;
  }
  json["no_fit_reason"] = snapshot.no_fit_reason;
  json["gates"] = nlohmann::json::array();
  for (const GateResult& gate : snapshot.gates) {
    json["gates"].push_back({{"gate", gate.gate},
                             {"value", Number(gate.value)},
                             {"limit", Number(gate.limit)},
                             {"passed", gate.passed}});
  }
  json["settle"] = {{"held_s", Number(snapshot.settle_held_s)},
                    {"needed_s", Number(snapshot.settle_needed_s)}};
  json["points_ut"] = nlohmann::json::array();
  for (const Eigen::Vector3d& point : snapshot.points_ut)
    json["points_ut"].push_back(Vector(point));
  return json;
}

std::string LiveSnapshotText(const LiveSnapshot& snapshot) {
  return LiveSnapshotJson(snapshot).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace ironfit
