// Runs a loop over [0, n) in contiguous ranges on several threads.
//
// Hand-written because none of the project's libraries offers a parallel loop to its users
// (Ceres keeps its thread pool internal, and OpenMP is not among the dependencies); the
// per-sample passes over a million samples are worth two cores.
#ifndef IRONFIT_COMMON_PARALLEL_FOR_H_
#define IRONFIT_COMMON_PARALLEL_FOR_H_

#include <algorithm>
#include <cstddef>
#include <thread>
#include <vector>

namespace ironfit {

// The one thread setting of the process: how many threads every parallel loop (reading,
// conversion, the solver's passes, Ceres) may use. By default one per core; the command line's
// --threads and the service set it once at start.
int ParallelThreads();
// 0 (or less) restores the default, one per core.
void SetParallelThreads(int threads);

// Calls body(thread_index, begin, end) for `threads` disjoint ranges covering [0, n); ranges
// below min_per_thread items are not worth a thread, so small n runs on the caller's thread.
template <typename Body>
void ParallelFor(std::size_t n, int threads, Body body, std::size_t min_per_thread = 50000) {
  const std::size_t workers =
      std::max<std::size_t>(1, std::min<std::size_t>(threads, n / min_per_thread));
  if (workers == 1) {
    body(0, std::size_t{0}, n);
    return;
  }
  std::vector<std::thread> pool;
  const std::size_t step = (n + workers - 1) / workers;
  for (std::size_t t = 1; t < workers; ++t) {
    const std::size_t begin = std::min(n, t * step);
    const std::size_t end = std::min(n, begin + step);
    pool.emplace_back([&body, t, begin, end] { body(static_cast<int>(t), begin, end); });
  }
  body(0, std::size_t{0}, std::min(n, step));
  for (std::thread& thread : pool) thread.join();
}

// The number of ranges ParallelFor will use, to size per-thread accumulators.
inline int ParallelForThreads(std::size_t n, int threads, std::size_t min_per_thread = 50000) {
  return static_cast<int>(
      std::max<std::size_t>(1, std::min<std::size_t>(threads, n / min_per_thread)));
}

}  // namespace ironfit

#endif  // IRONFIT_COMMON_PARALLEL_FOR_H_
