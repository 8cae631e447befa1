#include "service/calibration_service.h"

#include <glog/logging.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <exception>
#include <istream>
#include <memory>
#include <nlohmann/json.hpp>
#include <streambuf>
#include <string>
#include <utility>
#include <vector>

#include "io/calibration_json.h"
#include "io/json_format.h"
#include "io/samples_csv.h"
#include "pipeline/calibration_run.h"
#include "pipeline/fit_parameters.h"
#include "report/firmware_header.h"

// Last: see calibration_service.h.
#include <httplib.h>

#ifndef IRONFIT_VERSION
#define IRONFIT_VERSION "unknown"
#endif

namespace ironfit {
namespace {

using Json = nlohmann::ordered_json;
using Clock = std::chrono::steady_clock;

constexpr const char* kJsonType = "application/json; charset=utf-8";
// Messages name the samples as the command line names a file: "request body: line 7: ...".
constexpr const char* kBodyName = "request body";
constexpr std::size_t kMaxDeviceLength = 64;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// The access log and metrics need the time a request started; httplib runs the pre-routing
// handler, the route and the logger on the connection's one thread, so a thread-local carries
// it from the first to the last.
thread_local Clock::time_point request_start;
thread_local bool request_started = false;
thread_local std::size_t request_body_bytes = 0;  // As decoded, for the access log.

void SendJson(httplib::Response& response, int status, const Json& body) {
  response.status = status;
  response.set_content(FormatJson(body), kJsonType);
}

// Every refusal has the same shape: what went wrong, and the command line's exit status for
// the same input when there is one.
void SendError(httplib::Response& response, int status, const std::string& message,
               int exit_status = 0) {
  Json body;
  body["error"] = message;
  if (exit_status != 0) body["exit_status"] = exit_status;
  SendJson(response, status, body);
}

int HttpStatusFor(const Status& status) {
  switch (status.code()) {
    case Status::Code::kOk:
      return 200;
    case Status::Code::kBadInput:
      return 400;
    case Status::Code::kUndetermined:
      return 422;
    case Status::Code::kUnavailable:
      return 503;
  }
  return 500;
}

// A serial number goes into paths, logs and the database: letters, digits and - _ . : only, so
// that it needs no escaping anywhere (not '+', which a query decodes as a space).
Status CheckDevice(const std::string& device) {
  if (device.empty()) {
    return Status::BadInput("the device parameter is missing: POST /v1/calibrations?device=SERIAL");
  }
  bool plain = device.size() <= kMaxDeviceLength;
  for (char c : device) {
    plain = plain && ((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                      c == '-' || c == '_' || c == '.' || c == ':');
  }
  if (!plain) {
    return Status::BadInput("device: a serial number is 1 to 64 letters, digits or - _ . :");
  }
  return Status::Ok();
}

// Text from a client, made safe for a one-line log: control characters and non-ASCII bytes as
// '?', and at most 200 bytes.
std::string Printable(const std::string& text) {
  std::string out;
  for (std::size_t i = 0; i < text.size() && i < 200; ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    out += c >= 0x20 && c < 0x7f ? static_cast<char>(c) : '?';
  }
  return text.size() > 200 ? out + "..." : out;
}

constexpr const char* kPostRoute = "/v1/calibrations";

// The route a path belongs to, as a template ("/v1/calibrations/{id}"), or "" for none: one
// place that knows the routes, for the early refusals and for the metrics' labels (never the raw
// path, so that clients cannot create series).
std::string RouteTemplate(const std::string& path) {
  const auto starts = [&](const char* prefix) { return path.rfind(prefix, 0) == 0; };
  const auto ends = [&](const std::string& suffix) {
    return path.size() > suffix.size() &&
           path.compare(path.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  if (path == kPostRoute || path == "/healthz" || path == "/metrics") return path;
  if (starts("/v1/calibrations/")) return "/v1/calibrations/{id}";
  if (starts("/v1/devices/") && ends("/calibrations")) return "/v1/devices/{serial}/calibrations";
  if (starts("/v1/devices/") && ends("/calibration")) return "/v1/devices/{serial}/calibration";
  return "";
}

std::string RouteOf(const httplib::Request& request) {
  std::string route = RouteTemplate(request.path);
  if (route.empty()) route = "other";
  const std::string& method = request.method;
  const bool known_method = method == "GET" || method == "POST" || method == "HEAD" ||
                            method == "PUT" || method == "DELETE" || method == "PATCH" ||
                            method == "OPTIONS";
  return (known_method ? method : std::string("OTHER")) + " " + route;
}

// A stored calibration as the API answers it: who and when first, then the calibration file
// itself (interface.md), which `ironfit apply` reads as it is.
Status StoredToJson(const StoredCalibration& stored, Json* out) {
  Json calibration = Json::parse(stored.calibration_json, nullptr, /*allow_exceptions=*/false);
  if (calibration.is_discarded() || !calibration.is_object()) {
    return Status::Unavailable("calibration " + std::to_string(stored.id) +
                               ": the stored calibration is not JSON");
  }
  *out = Json::object();
  (*out)["id"] = stored.id;
  (*out)["device"] = stored.device;
  (*out)["created_at"] = stored.created_at;
  (*out)["verdict"] = stored.verdict;
  // What the calibration was computed from, so that anyone can compute it again: the query
  // as sent and the server's gates (the samples: ?format=csv).
  Json request = Json::parse(stored.parameters_json, nullptr, /*allow_exceptions=*/false);
  if (!request.is_discarded()) (*out)["request"] = std::move(request);
  for (auto& [key, value] : calibration.items()) (*out)[key] = std::move(value);
  return Status::Ok();
}

// An istream over a string it does not own. Written here because the standard has none before
// C++23's ispanstream.
class ViewStream : public std::istream {
 public:
  explicit ViewStream(const std::string& text) : std::istream(&buffer_) {
    char* data = const_cast<char*>(text.data());  // Read only: the get area is never written.
    buffer_.View(data, data + text.size());
  }

 private:
  struct Buffer : std::streambuf {
    void View(char* begin, char* end) { setg(begin, begin, end); }
  };
  Buffer buffer_;
};

std::string LocationOf(int64_t id) { return "/v1/calibrations/" + std::to_string(id); }

}  // namespace

Status ServiceOptions::Check() const {
  if (max_body_bytes == 0) return Status::BadInput("--max_body_bytes must be positive");
  if (max_samples == 0) return Status::BadInput("--max_samples must be positive");
  if (fit_threads < 1 || fit_threads > 1024) {
    return Status::BadInput("--threads must be 1 to 1024 (0: one per core)");
  }
  if (max_connections < fit_threads || max_connections > 4096) {
    return Status::BadInput("--max_connections must be at least --threads and at most 4096");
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

void CalibrationService::PostCalibration(const httplib::Request& request, std::string body_text,
                                         httplib::Response& response) {
  // The query: the device, and the fit's flags by their names (interface.md), each once.
  std::string device;
  FitParameters parameters;
  Json query = Json::object();
  for (const auto& [name, value] : request.params) {
    if (query.contains(name)) {
      return SendError(response, 400, "parameter '" + Printable(name) + "' is given twice", 2);
    }
    query[name] = value;
    if (name == "device") {
      device = value;
      continue;
    }
    const Status status = SetFitParameter(name, value, &parameters);
    if (!status.ok()) return SendError(response, 400, status.message(), 2);
  }
  Status status = CheckDevice(device);
  if (!status.ok()) return SendError(response, 400, status.message(), 2);
  FitSettings settings;
  status = MakeFitSettings(parameters, options_.gates, &settings);
  if (!status.ok()) return SendError(response, 400, status.message(), 2);
  // One core per request: requests run side by side, and a 2,000-sample fit gains nothing from
  // threads.
  settings.calibrate.fit.num_threads = 1;

  if (!AcquireFitSlot()) {
    response.set_header("Retry-After", "1");
    return SendError(response, 503,
                     "every fit slot stayed busy for " +
                         std::to_string(static_cast<int>(options_.request_timeout_s)) +
                         " s; try again");
  }
  const auto fit_start = Clock::now();
  CalibrationRun run;
  {
    // Released however the block ends: an exception (say bad_alloc) must cost one request,
    // not a slot for good.
    const std::unique_ptr<CalibrationService, void (*)(CalibrationService*)> slot(
        this, [](CalibrationService* service) { service->ReleaseFitSlot(); });
    SampleTable table;
    // The body read in place: an istringstream would copy it.
    ViewStream body(body_text);
    status = ReadSamplesCsv(body, kBodyName, settings.csv, &table);
    if (status.ok() && table.values.size() > options_.max_samples) {
      return SendError(response, 413,
                       std::string(kBodyName) + ": " + std::to_string(table.values.size()) +
                           " samples, more than the " + std::to_string(options_.max_samples) +
                           " a request may hold (--max_samples)");
    }
    if (!status.ok()) return SendError(response, 400, status.message(), 2);
    CalibrateTable(std::move(table), settings, &run);
  }

  const double fit_seconds = SecondsSince(fit_start);
  Json calibration = CalibrationToJson(settings.chain, run.results, run.input);
  if (run.exit_status == 3 || run.exit_status == 2) {
    metrics_.RecordFit("undetermined", fit_seconds);
    std::string message;
    for (const ImuCalibration& imu : run.results) {
      if (imu.status.ok()) continue;
      // As the command line says it: "IMU 0: only 5 usable samples; ...".
      message += (message.empty() ? "" : "; ") + ("IMU " + imu.imu + ": ") + imu.status.message();
    }
    Json body;
    body["error"] = message;
    body["exit_status"] = run.exit_status;
    body["device"] = device;
    for (auto& [key, value] : calibration.items()) body[key] = std::move(value);
    return SendJson(response, run.exit_status == 2 ? 400 : 422, body);
  }
  StoredCalibration stored;
  stored.device = device;
  stored.verdict = RunVerdict(run);
  metrics_.RecordFit(stored.verdict, fit_seconds);
  Json recompute;
  recompute["query"] = query;
  recompute["gates"] = {{"max_rms_percent", options_.gates.max_rms_percent},
                        {"min_coverage", options_.gates.min_coverage},
                        {"max_direction_error_deg", options_.gates.max_direction_error_deg},
                        {"min_field_ut", options_.gates.min_field_ut},
                        {"max_field_ut", options_.gates.max_field_ut},
                        {"max_offset_ut", options_.gates.max_offset_ut}};
  recompute["ironfit_version"] = IRONFIT_VERSION;
  // The query's names were checked as UTF-8 as the command line's flags are; DumpJson writes
  // strings by the calibration file's rule and never throws.
  stored.parameters_json = DumpJson(recompute);
  stored.calibration_json = DumpJson(calibration);
  if (CheckFirmwareHeaderSensor(settings.chain).ok()) {
    std::string header;
    if (FormatFirmwareHeader("device " + device, settings.chain, run.results,
                             FormatUtcDate(std::time(nullptr)), &header)
            .ok()) {
      stored.header = std::move(header);
    }
  }
  stored.samples_csv = std::move(body_text);
  // The answer is sent only after the calibration is committed: a 201 means it is on disk.
  status = store_->Insert(&stored);
  if (!status.ok()) {
    LOG(ERROR) << "storing a calibration of device " << device << ": " << status.message();
    return SendError(response, 503, "the calibration could not be stored: " + status.message());
  }
  Json answer;
  status = StoredToJson(stored, &answer);
  if (!status.ok()) return SendError(response, 500, status.message());
  answer["exit_status"] = run.exit_status;
  response.set_header("Location", LocationOf(stored.id));
  SendJson(response, 201, answer);
}

void CalibrationService::GetLatest(const httplib::Request& request, httplib::Response& response) {
  const std::string device = request.matches[1];
  Status status = CheckDevice(device);
  if (!status.ok()) return SendError(response, 400, status.message());
  StoredCalibration stored;
  bool found = false;
  status = store_->Latest(device, /*with_samples=*/false, &stored, &found);
  if (!status.ok()) return SendError(response, HttpStatusFor(status), status.message());
  if (!found) return SendError(response, 404, "device " + device + " has no calibration");
  Json answer;
  status = StoredToJson(stored, &answer);
  if (!status.ok()) return SendError(response, 500, status.message());
  response.set_header("Content-Location", LocationOf(stored.id));
  SendJson(response, 200, answer);
}

void CalibrationService::GetHistory(const httplib::Request& request, httplib::Response& response) {
  const std::string device = request.matches[1];
  Status status = CheckDevice(device);
  if (!status.ok()) return SendError(response, 400, status.message());
  std::vector<StoredCalibration> history;
  status = store_->History(device, 0, &history);
  if (!status.ok()) return SendError(response, HttpStatusFor(status), status.message());
  if (history.empty()) return SendError(response, 404, "device " + device + " has no calibration");
  Json answer;
  answer["device"] = device;
  Json list = Json::array();
  for (const StoredCalibration& stored : history) {
    list.push_back({{"id", stored.id},
                    {"created_at", stored.created_at},
                    {"verdict", stored.verdict},
                    {"samples_bytes", stored.samples_bytes},
                    {"samples_stored_bytes", stored.samples_stored_bytes},
                    {"url", LocationOf(stored.id)}});
  }
  answer["calibrations"] = std::move(list);
  SendJson(response, 200, answer);
}

void CalibrationService::GetCalibration(const httplib::Request& request,
                                        httplib::Response& response) {
  const std::string text = request.matches[1];
  int64_t id = 0;
  bool number = !text.empty() && text.size() <= 18;
  for (char c : text) {
    number = number && c >= '0' && c <= '9';
    if (number) id = id * 10 + (c - '0');
  }
  if (!number)
    return SendError(response, 404, "no calibration has the id '" + Printable(text) + "'");
  const std::string format =
      request.has_param("format") ? request.get_param_value("format") : "json";
  if (format != "json" && format != "header" && format != "csv") {
    return SendError(response, 400,
                     "format: '" + Printable(format) + "' is not json, header or csv");
  }
  StoredCalibration stored;
  bool found = false;
  Status status = store_->Get(id, /*with_samples=*/format == "csv", &stored, &found);
  if (!status.ok()) return SendError(response, HttpStatusFor(status), status.message());
  if (!found) return SendError(response, 404, "no calibration has the id " + text);
  if (format == "header") {
    if (stored.header.empty()) {
      return SendError(response, 404,
                       "calibration " + text +
                           " has no firmware header: headers are for counts sensors (ak8963, "
                           "lis2mdl)");
    }
    response.set_content(stored.header, "text/x-c; charset=utf-8");
    return;
  }
  if (format == "csv") {
    response.set_content(stored.samples_csv, "text/csv; charset=utf-8");
    return;
  }
  Json answer;
  status = StoredToJson(stored, &answer);
  if (!status.ok()) return SendError(response, 500, status.message());
  SendJson(response, 200, answer);
}

void CalibrationService::GetHealth(const httplib::Request&, httplib::Response& response) {
  int64_t count = 0;
  const Status status = store_->Count(&count);
  if (!status.ok()) return SendError(response, 503, status.message());
  SendJson(response, 200,
           {{"status", "ok"},
            {"version", IRONFIT_VERSION},
            {"schema_version", store_->schema_version()},
            {"calibrations", count}});
}

void CalibrationService::GetMetrics(const httplib::Request&, httplib::Response& response) {
  int64_t count = 0;
  if (!store_->Count(&count).ok()) count = -1;
  response.set_content(metrics_.Format(count), "text/plain; version=0.0.4; charset=utf-8");
}

void CalibrationService::LogAccess(const httplib::Request& request,
                                   const httplib::Response& response) {
  const double seconds = request_started ? SecondsSince(request_start) : 0.0;
  if (request_started) metrics_.RequestFinished();
  request_started = false;
  metrics_.RecordRequest(RouteOf(request), response.status, seconds);
  // key=value pairs on one line: grep-able, and parsed by any log shipper.
  char milliseconds[32];
  std::snprintf(milliseconds, sizeof(milliseconds), "%.1f", 1000.0 * seconds);
  std::string line =
      "access method=" + Printable(request.method) + " path=" + Printable(request.path) +
      " status=" + std::to_string(response.status) + " ms=" + milliseconds +
      " bytes_in=" + std::to_string(request_body_bytes) +
      " bytes_out=" + std::to_string(response.body.size()) +
      " remote=" + Printable(request.remote_addr) + ":" + std::to_string(request.remote_port);
  if (request.has_param("device"))
    line += " device=" + Printable(request.get_param_value("device"));
  const std::string location = response.get_header_value("Location");
  if (!location.empty()) line += " id=" + location.substr(location.rfind('/') + 1);
  LOG(INFO) << line;
}

bool CalibrationService::RefuseEarly(const httplib::Request& request, httplib::Response& response) {
  // Before httplib reads a body: what it would otherwise wait for (a POST without a length
  // reads until the client closes, a declared length over the limit is read and dropped) or
  // mishandle (a multipart form calls a callback the route has not got).
  const std::string& method = request.method;
  const std::string& path = request.path;
  const std::string route = RouteTemplate(path);
  const bool post_route = route == kPostRoute;
  const bool get_route = !route.empty() && !post_route;
  const bool read_only = method == "GET" || method == "HEAD";
  if ((post_route && method != "POST") || (get_route && !read_only)) {
    response.set_header("Allow", post_route ? "POST" : "GET, HEAD");
    SendError(response, 405, Printable(method) + " is not allowed on " + Printable(path));
    return true;
  }
  if (!post_route && !get_route) {
    if (read_only) return false;  // httplib's 404, with the error handler's body.
    SendError(response, 404,
              "no route " + Printable(method) + " " + Printable(path) +
                  " (see README: Calibration service)");
    return true;
  }
  if (!post_route) return false;
  const std::string length = request.get_header_value("Content-Length");
  const bool chunked =
      request.get_header_value("Transfer-Encoding").find("chunked") != std::string::npos;
  if (request.get_header_value_count("Content-Length") > 1) {
    SendError(response, 400, "Content-Length is given twice");
    return true;
  }
  if (length.empty() && !chunked) {
    SendError(response, 411, "a POST needs a Content-Length (or a chunked body)");
    return true;
  }
  if (!length.empty()) {
    bool digits = length.size() <= 19;
    for (char c : length) digits = digits && c >= '0' && c <= '9';
    if (!digits) {
      SendError(response, 400, "Content-Length '" + Printable(length) + "' is not a length");
      return true;
    }
    if (std::stoull(length) > options_.max_body_bytes) {
      SendError(response, 413,
                "the request body is larger than the limit of " +
                    std::to_string(options_.max_body_bytes) + " bytes (--max_body_bytes)");
      return true;
    }
  }
  const std::string type = request.get_header_value("Content-Type");
  if (type.rfind("multipart/", 0) == 0) {
    SendError(response, 415,
              "send the samples CSV as the body (Content-Type: text/csv), not as a form upload");
    return true;
  }
  const std::string encoding = request.get_header_value("Content-Encoding");
  if (!encoding.empty() && encoding != "identity" && encoding != "gzip" && encoding != "deflate" &&
      encoding != "br") {
    SendError(response, 415,
              "Content-Encoding '" + Printable(encoding) + "': send identity, gzip, deflate or br");
    return true;
  }
  return false;
}

void CalibrationService::Install(httplib::Server* server) {
  server->new_task_queue = [connections = options_.max_connections] {
    return new httplib::ThreadPool(static_cast<std::size_t>(connections));
  };
  server->set_payload_max_length(options_.max_body_bytes);
  // httplib writes the headers and the body of an answer separately; with Nagle's algorithm
  // the body then waits for the client's delayed ACK (40 ms on Linux) on every request.
  server->set_tcp_nodelay(true);
  // One request per connection. httplib 0.11 keeps a connection open after a body it did not
  // read to the end (refused early, or a bad encoding) and parses the rest as the next request;
  // closing is the only way to drop those bytes. It also frees the thread at once instead of
  // holding it for an idle keep-alive; a reconnect on a LAN costs well under a millisecond,
  // next to a fit's milliseconds. And a connection that sends nothing is dropped after 2 s.
  server->set_keep_alive_max_count(1);
  server->set_keep_alive_timeout(2);
  const auto timeout = std::chrono::duration<double>(options_.request_timeout_s);
  const time_t seconds = static_cast<time_t>(options_.request_timeout_s);
  const time_t microseconds =
      static_cast<time_t>(1e6 * (timeout.count() - static_cast<double>(seconds)));
  server->set_read_timeout(seconds, microseconds);
  server->set_write_timeout(seconds, microseconds);

  server->set_pre_routing_handler([this](const httplib::Request& q, httplib::Response& r) {
    request_start = Clock::now();
    request_started = true;
    request_body_bytes = 0;
    metrics_.RequestStarted();
    return RefuseEarly(q, r) ? httplib::Server::HandlerResponse::Handled
                             : httplib::Server::HandlerResponse::Unhandled;
  });
  // With a content reader, not a plain handler: httplib parses a body sent as
  // application/x-www-form-urlencoded (curl --data-binary's default) into query parameters and
  // refuses it beyond 8 KB; samples are never a form. The body limit still applies.
  server->Post(kPostRoute, [this](const httplib::Request& q, httplib::Response& r,
                                  const httplib::ContentReader& read) {
    // The limits hold for the body as decoded, however it came: httplib checks only a declared
    // Content-Length, not a chunked body nor a gzip one that inflates (a "zip bomb"). And the
    // whole body must come within the request time, not just each read.
    std::string body;
    bool too_large = false, too_slow = false;
    const auto deadline =
        Clock::now() + std::chrono::duration_cast<Clock::duration>(
                           std::chrono::duration<double>(options_.request_timeout_s));
    const bool whole = read([&](const char* data, std::size_t size) {
      too_large = body.size() + size > options_.max_body_bytes;
      too_slow = Clock::now() > deadline;
      if (too_large || too_slow) return false;
      body.append(data, size);
      return true;
    });
    request_body_bytes = body.size();
    if (too_large || (!whole && r.status == 413)) {
      return SendError(r, 413,
                       "the request body is larger than the limit of " +
                           std::to_string(options_.max_body_bytes) + " bytes (--max_body_bytes)");
    }
    if (too_slow) {
      return SendError(r, 408,
                       "the request body took longer than " +
                           std::to_string(static_cast<int>(options_.request_timeout_s)) +
                           " s (--request_timeout_s)");
    }
    if (!whole) {
      return SendError(r, 400,
                       "the request body could not be read (closed early, too slow, or a bad "
                       "Content-Encoding)");
    }
    PostCalibration(q, std::move(body), r);
  });
  server->Get(R"(/v1/devices/([^/]*)/calibration)",
              [this](const httplib::Request& q, httplib::Response& r) { GetLatest(q, r); });
  server->Get(R"(/v1/devices/([^/]*)/calibrations)",
              [this](const httplib::Request& q, httplib::Response& r) { GetHistory(q, r); });
  server->Get(R"(/v1/calibrations/([^/]*))",
              [this](const httplib::Request& q, httplib::Response& r) { GetCalibration(q, r); });
  server->Get("/healthz",
              [this](const httplib::Request& q, httplib::Response& r) { GetHealth(q, r); });
  server->Get("/metrics",
              [this](const httplib::Request& q, httplib::Response& r) { GetMetrics(q, r); });

  // httplib's own refusals (404 no route, 413 body too large, 400 unreadable request) come
  // without a body; give them the same JSON shape as every other error.
  server->set_error_handler([](const httplib::Request& request, httplib::Response& response) {
    if (!response.body.empty()) return;
    std::string message;
    switch (response.status) {
      case 404:
        message = "no route " + Printable(request.method) + " " + Printable(request.path) +
                  " (see README: Calibration service)";
        break;
      case 413:
        message = "the request body is larger than the limit (--max_body_bytes)";
        break;
      default:
        message = "the request could not be read (HTTP " + std::to_string(response.status) + ")";
    }
    SendError(response, response.status, message);
  });
  // A bug must cost one request, never the service: answer 500 and log it.
  server->set_exception_handler(
      [](const httplib::Request& request, httplib::Response& response, std::exception_ptr error) {
        std::string what = "unknown exception";
        try {
          std::rethrow_exception(error);
        } catch (const std::exception& e) {
          what = e.what();
        } catch (...) {
        }
        LOG(ERROR) << "internal error on " << Printable(request.method) << " "
                   << Printable(request.path) << ": " << what;
        SendError(response, 500, "internal error: " + what);
      });
  server->set_logger(
      [this](const httplib::Request& q, const httplib::Response& r) { LogAccess(q, r); });
}

}  // namespace ironfit
