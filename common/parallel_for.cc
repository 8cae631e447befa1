#include "common/parallel_for.h"

#include <atomic>

namespace ironfit {
namespace {

int CoresOrOne() { return static_cast<int>(std::max(1u, std::thread::hardware_concurrency())); }

std::atomic<int>& Setting() {
  static std::atomic<int> threads{CoresOrOne()};
  return threads;
}

}  // namespace

int ParallelThreads() { return Setting().load(std::memory_order_relaxed); }

void SetParallelThreads(int threads) {
  Setting().store(threads > 0 ? threads : CoresOrOne(), std::memory_order_relaxed);
}

}  // namespace ironfit
