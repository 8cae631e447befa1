// Status: the outcome of an operation that the user's input can make fail.
//
// As in LevelDB's status.h, a Status is for what users trigger (a malformed file, data that
// cannot determine a calibration); programmer errors are CHECKed with glog instead. Each code
// is an outcome of a run (common/outcome.h: OutcomeOf), which alone maps it to the command
// line's exit status and the service's HTTP status (docs/cli.md).
#ifndef IRONFIT_COMMON_STATUS_H_
#define IRONFIT_COMMON_STATUS_H_

#include <string>
#include <utility>

namespace ironfit {

class Status {
 public:
  enum class Code {
    kOk,
    kBadInput,      // A malformed file, flag or request.
    kUndetermined,  // The data cannot determine the calibration asked for.
    // The service could not do its part (storage failed, shutting down): not the user's
    // input, and worth retrying. The command line never returns it.
    kUnavailable,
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

 private:
  Status(Code code, std::string message) : code_(code), message_(std::move(message)) {}

  Code code_ = Code::kOk;
  std::string message_;
};

}  // namespace ironfit

#endif  // IRONFIT_COMMON_STATUS_H_
