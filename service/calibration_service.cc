// POST /v1/calibrations: a request body calibrated as `ironfit fit` calibrates a file, stored,
// and answered (the other routes: calibration_reads.cc; limits and logs: service_routes.cc).
#include "service/calibration_service.h"

#include <glog/logging.h>

#include <chrono>
#include <ctime>
#include <memory>
#include <string>
#include <utility>

#include "common/outcome.h"
#include "io/json_format.h"
#include "io/samples_reader.h"
#include "pipeline/calibration_run.h"
#include "pipeline/fit_parameters.h"
#include "pipeline/run_outputs.h"
#include "report/firmware_header.h"
#include "service/service_responses.h"

// Last: see calibration_service.h.
#include <httplib.h>

#ifndef IRONFIT_VERSION
#define IRONFIT_VERSION "unknown"
#endif

namespace ironfit {
namespace {

// The query: the device, and the fit's flags by their names (docs/cli.md), each once.
Status ParseQuery(const httplib::Request& request, std::string* device, FitParameters* parameters,
                  Json* query) {
  *query = Json::object();
  for (const auto& [name, value] : request.params) {
    if (query->contains(name)) {
      return Status::BadInput("parameter '" + Printable(name) + "' is given twice");
    }
    (*query)[name] = value;
    if (name == "device") {
      *device = value;
      continue;
    }
    const Status status = SetFitParameter(name, value, parameters);
    if (!status.ok()) return status;
  }
  return CheckDevice(*device);
}

// What the calibration was computed from, so that anyone can compute it again: the query as
// sent and the server's gates.
std::string RecomputeJson(const Json& query, const QualityGates& gates) {
  Json recompute;
  recompute["query"] = query;
  Json& gates_json = recompute["gates"];
  for (const QualityGateName& gate : QualityGateNames()) gates_json[gate.name] = gates.*gate.limit;
  recompute["ironfit_version"] = IRONFIT_VERSION;
  // The query's names were checked as UTF-8 as the command line's flags are; DumpJson writes
  // strings by the calibration file's rule and never throws.
  return DumpJson(recompute);
}

// A run that could not determine a calibration: the command line's message and exit status,
// with the calibration file's document (which says what each IMU lacked). Not stored.
void SendUndetermined(httplib::Response& response, const std::string& device,
                      const CalibrationRun& run, Json calibration) {
  std::string message;
  for (const ImuCalibration& imu : run.results) {
    if (imu.status.ok()) continue;
    // As the command line says it: "IMU 0: only 5 usable samples; ...".
    message += (message.empty() ? "" : "; ") + ("IMU " + imu.imu + ": ") + imu.status.message();
  }
  Json body;
  body["error"] = message;
  body["exit_status"] = ExitStatus(run.outcome);
  body["device"] = device;
  for (auto& [key, value] : calibration.items()) body[key] = std::move(value);
  SendJson(response, HttpStatus(run.outcome), body);
}

}  // namespace

Status ServiceOptions::Check() const {
  if (max_body_bytes == 0) return Status::BadInput("--max_body_bytes must be positive");
  if (max_samples == 0) return Status::BadInput("--max_samples must be positive");
  if (fit_threads < 1 || fit_threads > 1024) {
    return Status::BadInput("--threads must be 1 to 1024 (0: one per core)");
  }
  if (!(request_timeout_s > 0.0 && request_timeout_s <= 3600.0)) {
    return Status::BadInput("--request_timeout_s must be more than 0 and at most 3600 seconds");
  }
  return gates.Check();
}

CalibrationService::CalibrationService(CalibrationStore* store, const ServiceOptions& options)
    : store_(store), options_(options) {
  CHECK(store_ != nullptr);
  CHECK(options_.Check().ok()) << options_.Check().message();
}

bool CalibrationService::AcquireFitSlot() {
  std::unique_lock<std::mutex> lock(slots_mutex_);
  const bool free =
      slots_free_.wait_for(lock, std::chrono::duration<double>(options_.request_timeout_s),
                           [this] { return slots_in_use_ < options_.fit_threads; });
  if (free) ++slots_in_use_;
  return free;
}

void CalibrationService::ReleaseFitSlot() {
  {
    std::lock_guard<std::mutex> lock(slots_mutex_);
    --slots_in_use_;
  }
  slots_free_.notify_one();
}

bool CalibrationService::Calibrate(const std::string& body_text, const FitSettings& settings,
                                   CalibrationRun* run, httplib::Response& response,
                                   double* fit_seconds) {
  if (!AcquireFitSlot()) {
    response.set_header("Retry-After", "1");
    SendError(response, HttpStatus(Outcome::kUnavailable),
              "every fit slot stayed busy for " +
                  std::to_string(static_cast<int>(options_.request_timeout_s)) + " s; try again");
    return false;
  }
  // Released however the block ends: an exception (say bad_alloc) must cost one request, not a
  // slot for good.
  const std::unique_ptr<CalibrationService, void (*)(CalibrationService*)> slot(
      this, [](CalibrationService* service) { service->ReleaseFitSlot(); });
  const auto fit_start = std::chrono::steady_clock::now();
  SampleTable table;
  // The body read in place, in any format `fit` reads.
  const Status status = ReadSamplesBytes(body_text, kBodyName, settings.csv, &table);
  if (status.ok() && table.values.size() > options_.max_samples) {
    SendError(response, 413,
              std::string(kBodyName) + ": " + std::to_string(table.values.size()) +
                  " samples, more than the " + std::to_string(options_.max_samples) +
                  " a request may hold (--max_samples)");
    return false;
  }
  if (!status.ok()) {
    SendRefusal(response, status);
    return false;
  }
  const Status calibrated = CalibrateTable(std::move(table), settings, run);
  *fit_seconds = SecondsSince(fit_start);
  if (!calibrated.ok()) SendRefusal(response, calibrated);
  return calibrated.ok();
}

void CalibrationService::PostCalibration(const httplib::Request& request, std::string body,
                                         httplib::Response& response) {
  AnswerPost(request, body, response);
  if (response.status == 400 || response.status == 422) RecordAttempt(request, body, response);
}

void CalibrationService::RecordAttempt(const httplib::Request& request, std::string& body,
                                       const httplib::Response& response) {
  StoredAttempt attempt;
  attempt.device = request.get_param_value("device");
  // Listed by device: a request without a well-formed one cannot be asked for, so is not kept.
  if (!CheckDevice(attempt.device).ok()) return;
  attempt.http_status = response.status;
  const Json answer = Json::parse(response.body, nullptr, /*allow_exceptions=*/false);
  attempt.reason = answer.is_object() && answer.contains("error") && answer["error"].is_string()
                       ? answer["error"].get<std::string>()
                       : "HTTP " + std::to_string(response.status);
  // The query as sent, as a calibration's request keeps it; echoed text by the one UTF-8 rule.
  Json query = Json::object();
  for (const auto& [name, value] : request.params) {
    const std::string key = Printable(name);
    if (!query.contains(key)) query[key] = Printable(value);
  }
  attempt.query_json = DumpJson(query);
  attempt.samples_csv = std::move(body);
  const Status status = store_->InsertAttempt(options_.store_failed_samples, &attempt);
  if (!status.ok()) {
    LOG(WARNING) << "storing a refused request of device " << attempt.device << ": "
                 << status.message();
  }
}

void CalibrationService::AnswerPost(const httplib::Request& request, std::string& body_text,
                                    httplib::Response& response) {
  std::string device;
  FitParameters parameters;
  Json query;
  FitSettings settings;
  Status status = ParseQuery(request, &device, &parameters, &query);
  if (status.ok()) status = MakeFitSettings(parameters, options_.gates, &settings);
  if (!status.ok()) return SendRefusal(response, status);

  CalibrationRun run;
  double fit_seconds = 0.0;
  if (!Calibrate(body_text, settings, &run, response, &fit_seconds)) return;
  // The outputs of `ironfit fit`, made by the same function: the calibration file, and the
  // firmware header of a counts sensor.
  OutputRequest outputs_request;
  outputs_request.header = CheckFirmwareHeaderSensor(settings.chain).ok();
  outputs_request.source = "device " + device;
  outputs_request.date = FormatUtcDate(std::time(nullptr));
  RunOutputs outputs;
  FormatRunOutputs(run, outputs_request, &outputs).ok();  // The header may fail.
  if (run.outcome == Outcome::kUndetermined || run.outcome == Outcome::kBadInput) {
    metrics_.RecordFit("undetermined", fit_seconds);
    return SendUndetermined(response, device, run, std::move(outputs.calibration));
  }
  StoredCalibration stored;
  stored.device = device;
  stored.verdict = RunVerdict(run);
  stored.parameters_json = RecomputeJson(query, options_.gates);
  stored.calibration_json = DumpJson(outputs.calibration);
  stored.header = std::move(outputs.header);
  stored.samples_csv = std::move(body_text);
  // The answer is sent only after the calibration is committed: a 201 means it is on disk.
  status = store_->Insert(&stored);
  // Counted by what was stored, not what was attempted: a fit whose row failed is "unstored".
  metrics_.RecordFit(status.ok() ? stored.verdict : "unstored", fit_seconds);
  if (!status.ok()) {
    LOG(ERROR) << "storing a calibration of device " << device << ": " << status.message();
    return SendError(response, HttpStatus(Outcome::kUnavailable),
                     "the calibration could not be stored: " + status.message());
  }
  Json answer;
  StoredToJson(stored, std::move(outputs.calibration), &answer);
  answer["exit_status"] = ExitStatus(run.outcome);
  response.set_header("Location", LocationOf(stored.id));
  SendJson(response, HttpStatus(run.outcome), answer);
}

}  // namespace ironfit
