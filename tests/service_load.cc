#include "tests/service_load.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <thread>

#include "solver/synthetic.h"
#include "tests/load_connection.h"

namespace ironfit {

int LoadResult::Count(int status) const {
  return static_cast<int>(
      std::count_if(answers.begin(), answers.end(),
                    [status](const LoadAnswer& a) { return a.status == status; }));
}

double LoadResult::LatencyQuantile(double q, int status) const {
  std::vector<double> seconds;
  for (const LoadAnswer& answer : answers) {
    if (answer.status == status) seconds.push_back(answer.seconds);
  }
  if (seconds.empty()) return 0.0;
  std::sort(seconds.begin(), seconds.end());
  const std::size_t rank = static_cast<std::size_t>(std::ceil(q * seconds.size()));
  return seconds[std::min(seconds.size() - 1, rank == 0 ? 0 : rank - 1)];
}

const char* LoadQuery() { return "sensor=ak8963&asa=176,178,165"; }

std::vector<std::string> LoadBodies(int samples, int variants) {
  std::vector<std::string> bodies;
  for (int v = 0; v < variants; ++v) {
    SyntheticOptions options;
    options.samples = samples;
    options.seed = 100 + v;
    options.distortion = DistortionFromAxes({1.1, 1.0, 0.92}, {20.0, -30.0, 45.0});
    const SyntheticSamples synthetic = MakeSyntheticSamples(options);
    // Counts as the AK8963 reports them: µT / (0.15 µT/LSB · ASA factor), rounded.
    const double factor[3] = {(176 + 128) / 256.0, (178 + 128) / 256.0, (165 + 128) / 256.0};
    std::string body = "x,y,z\n";
    char row[64];
    for (const auto& field : synthetic.field_ut) {
      std::snprintf(
          row, sizeof(row), "%.0f,%.0f,%.0f\n", std::round(field.x() / (0.15 * factor[0])),
          std::round(field.y() / (0.15 * factor[1])), std::round(field.z() / (0.15 * factor[2])));
      body += row;
    }
    bodies.push_back(std::move(body));
  }
  return bodies;
}

LoadResult RunLoad(const LoadOptions& options) {
  const std::vector<std::string> bodies = LoadBodies(options.samples);
  LoadResult result;
  result.answers.resize(options.requests);
  std::vector<char> sent(options.requests, 0);
  std::atomic<int> next{0};
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::thread> clients;
  for (int c = 0; c < options.clients; ++c) {
    clients.emplace_back([&] {
      LoadConnection connection(options.port);
      for (;;) {
        if (options.stop != nullptr && options.stop->load()) return;
        const int n = next++;
        if (n >= options.requests) return;
        LoadAnswer& answer = result.answers[n];
        answer.request = n;
        answer.device = options.device_prefix + "-" + std::to_string(n % options.devices);
        const std::string path = "/v1/calibrations?device=" + answer.device + "&" + LoadQuery();
        const auto sent_at = std::chrono::steady_clock::now();
        if (!connection.Post(path, bodies[n % bodies.size()], &answer.status, &answer.body)) {
          answer.status = 0;
          answer.body.clear();
        }
        answer.seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - sent_at).count();
        sent[n] = 1;
      }
    });
  }
  for (std::thread& client : clients) client.join();
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::vector<LoadAnswer> answers;
  for (int n = 0; n < options.requests; ++n) {
    if (sent[n]) answers.push_back(std::move(result.answers[n]));
  }
  result.answers = std::move(answers);
  return result;
}

}  // namespace ironfit
