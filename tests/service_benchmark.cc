// Throughput and latency of `ironfit serve` for 2,000-sample calibrations: runs the bounded load
// of service_load.h against a server that is already listening, and prints requests per second
// and the p50/p99 latency. tests/service_benchmark.sh starts the server and calls this.
//   service_benchmark PORT [REQUESTS=2000] [CLIENTS=8] [SAMPLES=2000]
#include <cstdio>
#include <cstdlib>

#include "tests/service_load.h"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: service_benchmark PORT [REQUESTS] [CLIENTS] [SAMPLES]\n");
    return 2;
  }
  ironfit::LoadOptions options;
  options.port = std::atoi(argv[1]);
  if (argc > 2) options.requests = std::atoi(argv[2]);
  if (argc > 3) options.clients = std::atoi(argv[3]);
  if (argc > 4) options.samples = std::atoi(argv[4]);
  options.device_prefix = "bench";
  const ironfit::LoadResult result = ironfit::RunLoad(options);
  const int created = result.Count(201);
  std::printf(
      "%d requests of %d samples from %d clients: %d answered 201, %zu other\n"
      "%.1f requests/s over %.2f s; latency p50 %.1f ms, p99 %.1f ms, max %.1f ms\n",
      options.requests, options.samples, options.clients, created, result.answers.size() - created,
      created / result.seconds, result.seconds, 1000 * result.LatencyQuantile(0.5),
      1000 * result.LatencyQuantile(0.99), 1000 * result.LatencyQuantile(1.0));
  return created == options.requests ? 0 : 1;
}
