// Status: the outcome of an operation that the user's input can make fail.
//
// As in LevelDB's status.h, a Status is for what users trigger (a malformed file, data that
// cannot determine a calibration); programmer errors are CHECKed with glog instead. Each code
// maps onto one of the exit statuses of the command line (interface.md).
#ifndef IRONFIT_COMMON_STATUS_H_
#define IRONFIT_COMMON_STATUS_H_

#include <string>
#include <utility>

namespace ironfit {

class Status {
 public:
  enum class Code {
    kOk = 0,
    kBadInput = 2,      // Malformed file or flag: exit 2.
    kUndetermined = 3,  // The data cannot determine the calibration asked for: exit 3.
    // The service could not do its part (storage failed, shutting down): not the user's
    // input, and worth retrying. The command line never returns it.
    kUnavailable = 1,
  };

  Status() = default;
  static Status Ok() { return Status(); }
  static Status BadInput(std::string message) {
    return Status(Code::kBadInput, std::move(message));
  }
  static Status Undetermined(std::string message) {
    return Status(Code::kUndetermined, std::move(message));
  }

  static Status Unavailable(std::string message) {
    return Status(Code::kUnavailable, std::move(message));
  }

  bool ok() const { return code_ == Code::kOk; }
  Code code() const { return code_; }
  const std::string& message() const { return message_; }
  // The process exit status this outcome calls for.
  int exit_status() const { return static_cast<int>(code_); }

 private:
  Status(Code code, std::string message) : code_(code), message_(std::move(message)) {}

  Code code_ = Code::kOk;
  std::string message_;
};

// Exit 4: a calibration was made but fails a quality gate (solver/quality_gates.h).
inline constexpr int kGateFailedExitStatus = 4;

// The worse of two exit statuses, for a run of several IMUs or files: bad input (2), then data
// that cannot determine a calibration (3), then a calibration that fails a gate (4), then 0.
inline int WorseExitStatus(int a, int b) {
  const auto rank = [](int status) {
    switch (status) {
      case 0:
        return 0;
      case kGateFailedExitStatus:
        return 1;
      case 3:
        return 2;
      default:
        return 3;
    }
  };
  return rank(a) >= rank(b) ? a : b;
}

}  // namespace ironfit

#endif  // IRONFIT_COMMON_STATUS_H_
