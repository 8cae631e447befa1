// What the store tests of both backends share (tests/calibration_store_test.cc for SQLite,
// tests/postgres_store_test.cc for PostgreSQL): a calibration with every field set, and the
// check that a read gives back every field that was stored.
#ifndef IRONFIT_TESTS_STORE_TESTING_H_
#define IRONFIT_TESTS_STORE_TESTING_H_

#include <gtest/gtest.h>

#include <string>

#include "service/calibration_store.h"

namespace ironfit {

inline StoredCalibration Calibration(const std::string& device,
                                     const std::string& verdict = "pass") {
  StoredCalibration c;
  c.device = device;
  c.verdict = verdict;
  c.parameters_json = R"({"sensor":"ak8963","method":"ellipsoid"})";
  c.calibration_json = R"({"offset_uT":[12.5,-7.25,3.0],"device":")" + device + "\"}";
  c.header = "#define MAG_OFFSET_X 12.5f\n";
  c.samples_csv = "x,y,z\n1.00,2.00,3.00\n";
  return c;
}

// Every field as stored; samples_csv only when the read asked for them (empty otherwise).
inline void ExpectSameFields(const StoredCalibration& actual, const StoredCalibration& expected,
                             bool with_samples) {
  EXPECT_EQ(actual.id, expected.id);
  EXPECT_EQ(actual.device, expected.device);
  EXPECT_EQ(actual.created_at, expected.created_at);
  EXPECT_EQ(actual.verdict, expected.verdict);
  EXPECT_EQ(actual.parameters_json, expected.parameters_json);
  EXPECT_EQ(actual.calibration_json, expected.calibration_json);
  EXPECT_EQ(actual.header, expected.header);
  EXPECT_EQ(actual.samples_bytes, expected.samples_bytes);
  EXPECT_EQ(actual.samples_stored_bytes, expected.samples_stored_bytes);
  // Compared without printing: samples run to megabytes.
  EXPECT_TRUE(actual.samples_csv == (with_samples ? expected.samples_csv : "")) << "samples";
}

}  // namespace ironfit

#endif  // IRONFIT_TESTS_STORE_TESTING_H_
