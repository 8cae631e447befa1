#include "service/service_metrics.h"

#include <cstdio>

namespace ironfit {
namespace {

// Label values are route templates and verdicts chosen by the service, but escape them as the
// format requires anyway: a backslash, a double quote and a newline.
std::string LabelValue(const std::string& value) {
  std::string out;
  for (char c : value) {
    if (c == '\\' || c == '"') out += '\\';
    out += c == '\n' ? std::string("\\n") : std::string(1, c);
  }
  return out;
}

std::string Number(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.17g", value);
  return buffer;
}

// A bucket's bound as written in kBuckets: "0.0025", not the double's 17 digits.
std::string Bound(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%g", value);
  return buffer;
}

}  // namespace

void ServiceMetrics::Histogram::Add(double seconds) {
  for (std::size_t i = 0; i < kBuckets.size(); ++i) {
    if (seconds <= kBuckets[i]) {
      ++counts[i];
      break;
    }
  }
  ++count;
  sum += seconds;
}

void ServiceMetrics::RecordRequest(const std::string& route, int status, double seconds) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++requests_[{route, status}];
  request_seconds_[route].Add(seconds);
}

void ServiceMetrics::RecordFit(const std::string& verdict, double seconds) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++fits_[verdict];
  fit_seconds_.Add(seconds);
}

void ServiceMetrics::RequestStarted() {
  std::lock_guard<std::mutex> lock(mutex_);
  ++in_flight_;
}

void ServiceMetrics::RequestFinished() {
  std::lock_guard<std::mutex> lock(mutex_);
  --in_flight_;
}

void ServiceMetrics::FormatHistogram(const std::string& name, const std::string& labels,
                                     const Histogram& histogram, std::string* out) {
  const std::string separator = labels.empty() ? "" : ",";
  uint64_t cumulative = 0;
  for (std::size_t i = 0; i < kBuckets.size(); ++i) {
    cumulative += histogram.counts[i];
    *out += name + "_bucket{" + labels + separator + "le=\"" + Bound(kBuckets[i]) + "\"} " +
            std::to_string(cumulative) + "\n";
  }
  *out += name + "_bucket{" + labels + separator + "le=\"+Inf\"} " +
          std::to_string(histogram.count) + "\n";
  const std::string braces = labels.empty() ? "" : "{" + labels + "}";
  *out += name + "_sum" + braces + " " + Number(histogram.sum) + "\n";
  *out += name + "_count" + braces + " " + std::to_string(histogram.count) + "\n";
}

std::string ServiceMetrics::Format(int64_t stored_calibrations) const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::string out;
  out += "# HELP ironfit_http_requests_total HTTP requests answered, by route and status.\n";
  out += "# TYPE ironfit_http_requests_total counter\n";
  for (const auto& [key, count] : requests_) {
    out += "ironfit_http_requests_total{route=\"" + LabelValue(key.first) + "\",status=\"" +
           std::to_string(key.second) + "\"} " + std::to_string(count) + "\n";
  }
  out +=
      "# HELP ironfit_http_request_duration_seconds Time from accept (for a kept-alive "
      "connection's later requests, from their first byte) to the response, by route.\n";
  out += "# TYPE ironfit_http_request_duration_seconds histogram\n";
  for (const auto& [route, histogram] : request_seconds_) {
    FormatHistogram("ironfit_http_request_duration_seconds", "route=\"" + LabelValue(route) + "\"",
                    histogram, &out);
  }
  out += "# HELP ironfit_http_requests_in_flight Requests being handled now.\n";
  out += "# TYPE ironfit_http_requests_in_flight gauge\n";
  out += "ironfit_http_requests_in_flight " + std::to_string(in_flight_) + "\n";
  if (open_connections_) {
    out +=
        "# HELP ironfit_http_connections_open Connections open now: idle, sending a request "
        "head, or being answered.\n";
    out += "# TYPE ironfit_http_connections_open gauge\n";
    out += "ironfit_http_connections_open " + std::to_string(open_connections_()) + "\n";
  }
  out +=
      "# HELP ironfit_fits_total Calibrations computed, by verdict: pass and fail count the "
      "stored ones, unstored those the store refused (answered 503), undetermined those the "
      "data could not determine.\n";
  out += "# TYPE ironfit_fits_total counter\n";
  // Every verdict appears from the start, so that a rate() over it never lacks a series.
  for (const char* verdict : {"pass", "fail", "unstored", "undetermined"}) {
    const auto found = fits_.find(verdict);
    out += std::string("ironfit_fits_total{verdict=\"") + verdict + "\"} " +
           std::to_string(found == fits_.end() ? 0 : found->second) + "\n";
  }
  out += "# HELP ironfit_fit_duration_seconds Time to read and calibrate a request's samples.\n";
  out += "# TYPE ironfit_fit_duration_seconds histogram\n";
  FormatHistogram("ironfit_fit_duration_seconds", "", fit_seconds_, &out);
  out += "# HELP ironfit_stored_calibrations Calibrations in the database.\n";
  out += "# TYPE ironfit_stored_calibrations gauge\n";
  out += "ironfit_stored_calibrations " + std::to_string(stored_calibrations) + "\n";
  return out;
}

}  // namespace ironfit
