#include "common/outcome.h"

namespace ironfit {
namespace {

// Each outcome's exit status and HTTP status, in the order of the enum (which is also how bad
// each is, for Worse).
struct OutcomeStatuses {
  Outcome outcome;
  int exit_status;
  int http_status;
};
constexpr OutcomeStatuses kStatuses[] = {
    {Outcome::kCalibrated, 0, 201},   {Outcome::kGateFailed, 4, 201},
    {Outcome::kUndetermined, 3, 422}, {Outcome::kBadInput, 2, 400},
    {Outcome::kUnavailable, 1, 503},
};

const OutcomeStatuses& StatusesOf(Outcome outcome) { return kStatuses[static_cast<int>(outcome)]; }

}  // namespace

Outcome OutcomeOf(const Status& status) {
  switch (status.code()) {
    case Status::Code::kOk:
      return Outcome::kCalibrated;
    case Status::Code::kBadInput:
      return Outcome::kBadInput;
    case Status::Code::kUndetermined:
      return Outcome::kUndetermined;
    case Status::Code::kUnavailable:
      return Outcome::kUnavailable;
  }
  return Outcome::kBadInput;
}

int ExitStatus(Outcome outcome) { return StatusesOf(outcome).exit_status; }

int HttpStatus(Outcome outcome) { return StatusesOf(outcome).http_status; }

Outcome OutcomeOfExitStatus(int exit_status) {
  for (const OutcomeStatuses& entry : kStatuses) {
    if (entry.exit_status == exit_status) return entry.outcome;
  }
  return Outcome::kBadInput;
}

Outcome Worse(Outcome a, Outcome b) { return static_cast<int>(a) >= static_cast<int>(b) ? a : b; }

}  // namespace ironfit
