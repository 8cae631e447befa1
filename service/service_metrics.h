// What `GET /metrics` reports, in the Prometheus text exposition format (version 0.0.4):
// requests by route and status, request latency and fit time as histograms, fits by verdict,
// requests in flight. Written by hand: Debian 12 has no Prometheus client library for C++, and
// the format is a few lines of text per series.
#ifndef IRONFIT_SERVICE_SERVICE_METRICS_H_
#define IRONFIT_SERVICE_SERVICE_METRICS_H_

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <utility>

namespace ironfit {

class ServiceMetrics {
 public:
  // route: a route template ("POST /v1/calibrations"), never a raw path, so that the number of
  // series stays bounded whatever clients send.
  void RecordRequest(const std::string& route, int status, double seconds);
  // verdict: "pass" or "fail" (stored), "unstored" (the store refused it), or "undetermined"
  // (the data could not determine a calibration).
  void RecordFit(const std::string& verdict, double seconds);
  void RequestStarted();
  void RequestFinished();
  // Where the connections-open gauge is read (the front's count); none: no gauge.
  void set_open_connections(std::function<int()> source) {
    std::lock_guard<std::mutex> lock(mutex_);
    open_connections_ = std::move(source);
  }

  // The exposition text; stored_calibrations is the store's count, read by the caller.
  std::string Format(int64_t stored_calibrations) const;

 private:
  // Upper bounds in seconds: a 2,000-sample fit takes a few ms, a million samples ~1 s.
  static constexpr std::array<double, 12> kBuckets = {0.001, 0.0025, 0.005, 0.01, 0.025, 0.05,
                                                      0.1,   0.25,   0.5,   1.0,  2.5,   10.0};
  struct Histogram {
    std::array<uint64_t, kBuckets.size()> counts{};  // Per bucket, not cumulative.
    uint64_t count = 0;
    double sum = 0.0;
    void Add(double seconds);
  };
  static void FormatHistogram(const std::string& name, const std::string& labels,
                              const Histogram& histogram, std::string* out);

  mutable std::mutex mutex_;
  std::map<std::pair<std::string, int>, uint64_t> requests_;  // (route, status) -> count
  std::map<std::string, Histogram> request_seconds_;          // route -> latency
  std::map<std::string, uint64_t> fits_;                      // verdict -> count
  Histogram fit_seconds_;
  int64_t in_flight_ = 0;
  std::function<int()> open_connections_;
};

}  // namespace ironfit

#endif  // IRONFIT_SERVICE_SERVICE_METRICS_H_
