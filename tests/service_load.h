// A bounded load on `ironfit serve`: `clients` threads, each with its own keep-alive
// connection, POST `requests` calibrations of `samples` synthetic AK8963 samples in all, and
// every answer is kept. Used by service_test.cc (zero errors, everything stored, and the kill -9
// test) and by service_benchmark (throughput and latency).
#ifndef IRONFIT_TESTS_SERVICE_LOAD_H_
#define IRONFIT_TESTS_SERVICE_LOAD_H_

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

namespace ironfit {

struct LoadOptions {
  int port = 0;
  int requests = 2000;
  int clients = 8;
  int samples = 2000;
  // Each request's device is PREFIX-<n>; devices repeat every `devices` requests, so that
  // histories hold several calibrations.
  std::string device_prefix = "load";
  int devices = 500;
  // Set from another thread to end the load early (the kill tests).
  const std::atomic<bool>* stop = nullptr;
};

struct LoadAnswer {
  int request = 0;  // 0 .. requests-1
  std::string device;
  int status = 0;        // HTTP status; 0 when the connection failed (no answer).
  std::string body;      // The answer's body.
  double seconds = 0.0;  // From sending to the whole answer.
};

struct LoadResult {
  std::vector<LoadAnswer> answers;  // In order of request number; those not sent are absent.
  double seconds = 0.0;             // Wall time of the whole load.

  int Count(int status) const;
  // The latency quantile q (0..1) over the answers with this status, by nearest rank.
  double LatencyQuantile(double q, int status = 201) const;
};

// The CSV bodies the load sends: `variants` different recordings (seeds), each `samples` rows
// of AK8963 counts (ASA 176,178,165) from a distorted sphere with noise.
std::vector<std::string> LoadBodies(int samples, int variants = 16);
// The query that goes with them.
const char* LoadQuery();

LoadResult RunLoad(const LoadOptions& options);

}  // namespace ironfit

#endif  // IRONFIT_TESTS_SERVICE_LOAD_H_
