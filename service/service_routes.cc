// How `ironfit serve` answers on the wire: the routes and their handlers installed on the
// server, the refusals that need only the request line and headers, the body read within its
// limits, the JSON shape of httplib's own refusals, and the access log.
#include <glog/logging.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <exception>
#include <string>
#include <utility>

#include "pipeline/calibration_run.h"
#include "service/calibration_service.h"
#include "service/http_front.h"
#include "service/service_responses.h"

// Last: see calibration_service.h.
#include <httplib.h>

namespace ironfit {
namespace {

using Clock = std::chrono::steady_clock;

// The access log and metrics need the time a request started; httplib runs the pre-routing
// handler, the route and the logger on the connection's one thread, so a thread-local carries
// it from the first to the last.
thread_local Clock::time_point request_start;
thread_local bool request_started = false;
thread_local std::size_t request_body_bytes = 0;  // As decoded, for the access log.

}  // namespace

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

void CalibrationService::LogFrontAnswer(int status, double seconds, const std::string& remote) {
  metrics_.RecordRequest("OTHER other", status, seconds);
  char milliseconds[32];
  std::snprintf(milliseconds, sizeof(milliseconds), "%.1f", 1000.0 * seconds);
  LOG(INFO) << "access method=- path=- status=" << status << " ms=" << milliseconds
            << " remote=" << Printable(remote) << " by=front";
}

void CalibrationService::Install(httplib::Server* server) {
  // The connections, their heads and their threads are the front's (service/http_front.h):
  // httplib answers one request at a time on a stream the front gives it.
  server->set_payload_max_length(options_.max_body_bytes);

  server->set_pre_routing_handler([this](const httplib::Request& q, httplib::Response& r) {
    // From accept (or a keep-alive request's first byte), not from the end of the head.
    request_start = FrontRequestStart();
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
  server->Get(R"(/v1/devices/([^/]*)/attempts)",
              [this](const httplib::Request& q, httplib::Response& r) { GetAttempts(q, r); });
  server->Get(R"(/v1/calibrations/([^/]*))",
              [this](const httplib::Request& q, httplib::Response& r) { GetCalibration(q, r); });
  server->Get("/healthz",
              [this](const httplib::Request& q, httplib::Response& r) { GetHealth(q, r); });
  server->Get("/metrics",
              [this](const httplib::Request& q, httplib::Response& r) { GetMetrics(q, r); });

  // httplib's own refusals (404 no route, 413 body too large, 400 unreadable request) come
  // without a body; give them the same JSON shape as every other error.
  server->set_error_handler([](const httplib::Request& request, httplib::Response& response) {
    // Every refusal closes its connection: its body may be unread (refused early, too large, a
    // bad encoding), and what follows it must never be read as a next request. Stations that
    // are refused are rare; those that are answered keep their connection.
    FrontCloseAfterAnswer();
    response.set_header("Connection", "close");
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
