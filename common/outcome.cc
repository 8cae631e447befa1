#include "common/outcome.h"

namespace ironfit {
namespace {

// How bad each outcome is, for Worse: the order of the enum's declaration.
int Rank(Outcome outcome) { return static_cast<int>(outcome); }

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

int ExitStatus(Outcome outcome) {
  switch (outcome) {
    case Outcome::kCalibrated:
      return 0;
    case Outcome::kGateFailed:
      return 4;
    case Outcome::kUndetermined:
      return 3;
    case Outcome::kBadInput:
      return 2;
    case Outcome::kUnavailable:
      return 1;
  }
  return 2;
}

int HttpStatus(Outcome outcome) {
  switch (outcome) {
    case Outcome::kCalibrated:
    case Outcome::kGateFailed:
      return 201;
    case Outcome::kUndetermined:
      return 422;
    case Outcome::kBadInput:
      return 400;
    case Outcome::kUnavailable:
      return 503;
  }
  return 400;
}

Outcome OutcomeOfExitStatus(int exit_status) {
  for (Outcome outcome : {Outcome::kCalibrated, Outcome::kGateFailed, Outcome::kUndetermined,
                          Outcome::kBadInput, Outcome::kUnavailable}) {
    if (ExitStatus(outcome) == exit_status) return outcome;
  }
  return Outcome::kBadInput;
}

Outcome Worse(Outcome a, Outcome b) { return Rank(a) >= Rank(b) ? a : b; }

}  // namespace ironfit
