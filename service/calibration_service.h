// The routes of `ironfit serve` (docs/cli.md, README "Calibration service"):
//   POST /v1/calibrations?device=SERIAL&sensor=...   body: samples CSV  -> 201 calibration
//   GET  /v1/devices/SERIAL/calibration    the latest     GET /v1/devices/SERIAL/calibrations
//   GET  /v1/calibrations/ID[?format=json|header|csv|html|parm|params]
//   GET  /v1/devices/SERIAL/attempts       its refused POSTs (400, 422), stored as attempts
//   GET  /healthz    GET /metrics
// A request goes through the same parameters, reader, calibration and quality gates as
// `ironfit fit` (pipeline/fit_parameters.h, pipeline/calibration_run.h) and its outputs are
// made by the same function (pipeline/run_outputs.h), so a mistake gets the command line's
// message, with the HTTP status of the same outcome (common/outcome.h): bad input 400,
// undetermined 422 (not stored), a failed gate 201 with verdict "fail".
#ifndef IRONFIT_SERVICE_CALIBRATION_SERVICE_H_
#define IRONFIT_SERVICE_CALIBRATION_SERVICE_H_

#include <condition_variable>
#include <cstddef>
#include <mutex>
#include <string>

#include "common/status.h"
#include "service/calibration_store.h"
#include "service/service_metrics.h"
#include "solver/quality_gates.h"

// httplib.h is not included here: it brings in <resolv.h>, whose `_res` macro breaks Eigen's
// headers in any file that includes Eigen after it. Files that need it include it last.
namespace httplib {
class Server;
struct Request;
struct Response;
}  // namespace httplib

namespace ironfit {

struct CalibrationRun;
struct FitSettings;

struct ServiceOptions {
  // 16 MiB holds ~600,000 samples of CSV; a handheld turn is a few thousand.
  std::size_t max_body_bytes = 16u << 20;
  std::size_t max_samples = 500000;
  // Calibrations computed at once: CPU-bound, so one per core, each fit on ParallelThreads()
  // threads (`ironfit serve` sets 1). Requests beyond this wait for a slot (at most
  // request_timeout_s) instead of slowing every fit down.
  int fit_threads = 2;
  // A request's body must come within this long, and the wait for a fit slot gives up after it
  // (the front's limits on connections and heads: service/http_front.h).
  double request_timeout_s = 30.0;
  // A refused POST (400, 422) is stored as an attempt; its samples too only when this is set
  // (they may be large, and are mostly a station's mistake).
  bool store_failed_samples = false;
  QualityGates gates;  // The line's policy: set by the server, not by a station.

  Status Check() const;
};

class CalibrationService {
 public:
  CalibrationService(CalibrationStore* store, const ServiceOptions& options);

  // Routes, limits, error and exception handlers and the access log, on `server`.
  void Install(httplib::Server* server);

  // What the front answered by itself (408, 431, 503), in the access log and the metrics.
  void LogFrontAnswer(int status, double seconds, const std::string& remote);

  const ServiceMetrics& metrics() const { return metrics_; }
  ServiceMetrics& metrics() { return metrics_; }

 private:
  // Answers the POST (AnswerPost), then stores a 400 or 422 as an attempt (RecordAttempt).
  void PostCalibration(const httplib::Request& request, std::string body,
                       httplib::Response& response);
  // Moves from `body` only when it stores a calibration.
  void AnswerPost(const httplib::Request& request, std::string& body, httplib::Response& response);
  void RecordAttempt(const httplib::Request& request, std::string& body,
                     const httplib::Response& response);
  void GetAttempts(const httplib::Request& request, httplib::Response& response);
  // Reads the body and calibrates it in a fit slot; false when it answered a refusal.
  // *fit_seconds: from the slot's start to the end, without the wait for it (the metric's
  // ironfit_fit_duration_seconds; the wait shows in the request's duration).
  bool Calibrate(const std::string& body_text, const FitSettings& settings, CalibrationRun* run,
                 httplib::Response& response, double* fit_seconds);
  void GetLatest(const httplib::Request& request, httplib::Response& response);
  void GetHistory(const httplib::Request& request, httplib::Response& response);
  void GetCalibration(const httplib::Request& request, httplib::Response& response);
  void GetHealth(const httplib::Request& request, httplib::Response& response);
  void GetMetrics(const httplib::Request& request, httplib::Response& response);
  void LogAccess(const httplib::Request& request, const httplib::Response& response);
  // Answers what can be refused from the request line and headers alone; true if it did.
  bool RefuseEarly(const httplib::Request& request, httplib::Response& response);

  // At most options_.fit_threads calibrations at once; false after request_timeout_s.
  bool AcquireFitSlot();
  void ReleaseFitSlot();

  CalibrationStore* store_;
  ServiceOptions options_;
  ServiceMetrics metrics_;
  std::mutex slots_mutex_;
  std::condition_variable slots_free_;
  int slots_in_use_ = 0;
};

}  // namespace ironfit

#endif  // IRONFIT_SERVICE_CALIBRATION_SERVICE_H_
