// The run outcome's two mappings (common/outcome.h): exit statuses and HTTP statuses.
#include "common/outcome.h"

#include <gtest/gtest.h>

namespace ironfit {
namespace {

TEST(OutcomeTest, EachOutcomeHasItsExitAndHttpStatus) {
  EXPECT_EQ(ExitStatus(Outcome::kCalibrated), 0);
  EXPECT_EQ(ExitStatus(Outcome::kUnavailable), 1);
  EXPECT_EQ(ExitStatus(Outcome::kBadInput), 2);
  EXPECT_EQ(ExitStatus(Outcome::kUndetermined), 3);
  EXPECT_EQ(ExitStatus(Outcome::kGateFailed), 4);
  EXPECT_EQ(HttpStatus(Outcome::kCalibrated), 201);
  EXPECT_EQ(HttpStatus(Outcome::kGateFailed), 201);
  EXPECT_EQ(HttpStatus(Outcome::kUndetermined), 422);
  EXPECT_EQ(HttpStatus(Outcome::kBadInput), 400);
  EXPECT_EQ(HttpStatus(Outcome::kUnavailable), 503);
  for (int exit_status : {0, 1, 2, 3, 4}) {
    EXPECT_EQ(ExitStatus(OutcomeOfExitStatus(exit_status)), exit_status);
  }
}

TEST(OutcomeTest, StatusCodesMapToTheirOutcomes) {
  EXPECT_EQ(OutcomeOf(Status::Ok()), Outcome::kCalibrated);
  EXPECT_EQ(OutcomeOf(Status::BadInput("x")), Outcome::kBadInput);
  EXPECT_EQ(OutcomeOf(Status::Undetermined("x")), Outcome::kUndetermined);
  EXPECT_EQ(OutcomeOf(Status::Unavailable("x")), Outcome::kUnavailable);
}

TEST(OutcomeTest, WorseRanksBadInputAboveUndeterminedAboveAGateAboveSuccess) {
  EXPECT_EQ(Worse(Outcome::kCalibrated, Outcome::kGateFailed), Outcome::kGateFailed);
  EXPECT_EQ(Worse(Outcome::kUndetermined, Outcome::kGateFailed), Outcome::kUndetermined);
  EXPECT_EQ(Worse(Outcome::kUndetermined, Outcome::kBadInput), Outcome::kBadInput);
  EXPECT_EQ(Worse(Outcome::kBadInput, Outcome::kCalibrated), Outcome::kBadInput);
}

}  // namespace
}  // namespace ironfit
