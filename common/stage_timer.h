// Logs how long each stage of a computation took, at glog verbosity 1 (--v=1): the numbers
// that tests/fit_benchmark.sh only sees summed.
#ifndef IRONFIT_COMMON_STAGE_TIMER_H_
#define IRONFIT_COMMON_STAGE_TIMER_H_

#include <glog/logging.h>

#include <chrono>

namespace ironfit {

class StageTimer {
 public:
  explicit StageTimer(const char* scope) : scope_(scope), last_(Clock::now()) {}

  // Logs the time since the previous stage (or construction).
  void Stage(const char* name) {
    const Clock::time_point now = Clock::now();
    VLOG(1) << scope_ << ": " << name << " "
            << std::chrono::duration<double, std::milli>(now - last_).count() << " ms";
    last_ = now;
  }

 private:
  using Clock = std::chrono::steady_clock;
  const char* scope_;
  Clock::time_point last_;
};

}  // namespace ironfit

#endif  // IRONFIT_COMMON_STAGE_TIMER_H_
