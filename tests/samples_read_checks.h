// The two checks the samples readers' tests make of a text: that it reads, and the message of a
// read that must fail with kBadInput. Each test file passes its reader (CSV, MotionCal, ...).
#ifndef IRONFIT_TESTS_SAMPLES_READ_CHECKS_H_
#define IRONFIT_TESTS_SAMPLES_READ_CHECKS_H_

#include <gtest/gtest.h>

#include <string>

#include "common/status.h"
#include "io/samples_csv.h"

namespace ironfit {

using SamplesReader = Status (*)(const std::string& text, SampleTable* table,
                                 SamplesCsvOptions options);

inline SampleTable ReadOkWith(SamplesReader read, const std::string& text,
                              SamplesCsvOptions options) {
  SampleTable table;
  const Status status = read(text, &table, options);
  EXPECT_TRUE(status.ok()) << status.message();
  return table;
}

inline std::string ReadErrorWith(SamplesReader read, const std::string& text,
                                 SamplesCsvOptions options) {
  SampleTable table;
  const Status status = read(text, &table, options);
  EXPECT_EQ(status.code(), Status::Code::kBadInput) << "read succeeded: " << text;
  return status.message();
}

}  // namespace ironfit

#endif  // IRONFIT_TESTS_SAMPLES_READ_CHECKS_H_
