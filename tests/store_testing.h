// What the store tests of both backends share (tests/calibration_store_test.cc for SQLite,
// tests/postgres_store_test.cc for PostgreSQL): a calibration with every field set, samples as a
// station sends them, and the parts of the store's contract (service/calibration_store.h) that
// both must keep, each a function of an open, empty store that the two suites call.
#ifndef IRONFIT_TESTS_STORE_TESTING_H_
#define IRONFIT_TESTS_STORE_TESTING_H_

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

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

// Samples as a station sends them: a slow rotation through the field, two decimals.
inline std::string RealisticCsv(int lines) {
  std::ostringstream csv;
  csv << "x,y,z\n";
  for (int i = 0; i < lines; ++i) {
    const double azimuth = 0.013 * i;
    const double elevation = 1.4 * std::sin(0.0021 * i);
    // A deterministic wobble stands in for the sensor's noise.
    const double noise = 0.37 * std::sin(12.9898 * i) * std::cos(78.233 * i);
    char line[80];
    std::snprintf(line, sizeof(line), "%.2f,%.2f,%.2f\n",
                  12.5 + 48.0 * std::cos(elevation) * std::cos(azimuth) + noise,
                  -7.25 + 45.5 * std::cos(elevation) * std::sin(azimuth) - noise,
                  3.0 + 41.0 * std::sin(elevation) + 0.5 * noise);
    csv << line;
  }
  return csv.str();
}

// Every field comes back by id, as latest and in the history, samples too (binary bytes, NULs
// and 200 KB of them, or none); what was never stored is not found.
inline void ExpectRoundTripsEveryField(CalibrationStore* store) {
  StoredCalibration big = Calibration("SN-0001 'quoted'; DROP TABLE calibrations; --");
  big.created_at = "2026-12-14T23:17:00.123Z";
  big.verdict = "fail";
  big.header = "// µT\n#define MAG_SOFT_IRON {{1.0f, 0.0f}}\n";
  static const char kBinary[] = "x,y,z\n\0\0binary\xff\x01\n";
  big.samples_csv = std::string(kBinary, sizeof(kBinary) - 1) + RealisticCsv(12000);
  ASSERT_EQ(big.samples_csv.find('\0'), 6u);
  ASSERT_GT(big.samples_csv.size(), 200u * 1000u);
  ASSERT_TRUE(store->Insert(&big).ok());
  EXPECT_GT(big.id, 0);
  EXPECT_EQ(big.created_at, "2026-12-14T23:17:00.123Z");
  EXPECT_EQ(big.samples_bytes, static_cast<int64_t>(big.samples_csv.size()));
  EXPECT_GT(big.samples_stored_bytes, 0);

  StoredCalibration empty = Calibration("SN-0002");
  empty.header.clear();
  empty.samples_csv.clear();
  ASSERT_TRUE(store->Insert(&empty).ok());
  EXPECT_GT(empty.id, big.id);
  EXPECT_EQ(empty.samples_bytes, 0);

  for (const StoredCalibration* expected : {&big, &empty}) {
    for (bool with_samples : {true, false}) {
      StoredCalibration out;
      bool found = false;
      ASSERT_TRUE(store->Get(expected->id, with_samples, &out, &found).ok());
      ASSERT_TRUE(found);
      ExpectSameFields(out, *expected, with_samples);
      found = false;
      ASSERT_TRUE(store->Latest(expected->device, with_samples, &out, &found).ok());
      ASSERT_TRUE(found);
      ExpectSameFields(out, *expected, with_samples);
    }
    std::vector<StoredCalibration> history;
    ASSERT_TRUE(store->History(expected->device, 0, &history).ok());
    ASSERT_EQ(history.size(), 1u);
    ExpectSameFields(history[0], *expected, false);
  }
  StoredCalibration out;
  bool found = true;
  ASSERT_TRUE(store->Get(empty.id + 1000, true, &out, &found).ok());
  EXPECT_FALSE(found);
  found = true;
  ASSERT_TRUE(store->Latest("NOPE", true, &out, &found).ok());
  EXPECT_FALSE(found);
}

// Ids grow and created_at is filled (ISO 8601, milliseconds); a device's history is oldest
// first, its LIMIT keeps the newest, its rows carry sizes but no samples; latest is the last.
inline void ExpectHistoryIsOldestFirstAndKeepsTheNewest(CalibrationStore* store) {
  const std::regex iso8601(R"(^\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\.\d{3}Z$)");
  std::vector<int64_t> a_ids;
  for (int i = 0; i < 5; ++i) {
    StoredCalibration a = Calibration("A");
    ASSERT_TRUE(store->Insert(&a).ok());
    EXPECT_TRUE(std::regex_match(a.created_at, iso8601)) << a.created_at;
    if (!a_ids.empty()) {
      EXPECT_GT(a.id, a_ids.back());
    }
    a_ids.push_back(a.id);
    StoredCalibration b = Calibration("B");
    ASSERT_TRUE(store->Insert(&b).ok());
    EXPECT_GT(b.id, a.id);
  }
  const auto ids = [&](std::size_t limit) {
    std::vector<StoredCalibration> history;
    EXPECT_TRUE(store->History("A", limit, &history).ok());
    std::vector<int64_t> out;
    for (const StoredCalibration& c : history) {
      EXPECT_EQ(c.device, "A");
      EXPECT_TRUE(c.samples_csv.empty());
      EXPECT_GT(c.samples_bytes, 0);
      EXPECT_GT(c.samples_stored_bytes, 0);
      out.push_back(c.id);
    }
    return out;
  };
  EXPECT_EQ(ids(0), a_ids);
  EXPECT_EQ(ids(2), std::vector<int64_t>(a_ids.end() - 2, a_ids.end()));
  EXPECT_EQ(ids(1), std::vector<int64_t>{a_ids.back()});
  EXPECT_EQ(ids(100), a_ids);

  StoredCalibration latest;
  bool found = false;
  ASSERT_TRUE(store->Latest("A", false, &latest, &found).ok());
  ASSERT_TRUE(found);
  EXPECT_EQ(latest.id, a_ids.back());
  int64_t count = 0;
  ASSERT_TRUE(store->Count(&count).ok());
  EXPECT_EQ(count, 10);
}

// A verdict other than pass or fail is BadInput, names it, and stores nothing.
inline void ExpectUnknownVerdictRefused(CalibrationStore* store) {
  StoredCalibration c = Calibration("SN-1", "maybe");
  const Status status = store->Insert(&c);
  EXPECT_EQ(status.code(), Status::Code::kBadInput);
  EXPECT_NE(status.message().find("maybe"), std::string::npos) << status.message();
  int64_t count = -1;
  ASSERT_TRUE(store->Count(&count).ok());
  EXPECT_EQ(count, 0);
}

// Two attempts of SN-A, the first without its samples and the second with them: listed oldest
// first, each with its size, and the LIMIT keeping the newest. The caller checks the rows.
inline void ExpectAttemptsKeepTheirSamplesOnlyWhenAsked(CalibrationStore* store) {
  const std::string samples = RealisticCsv(100);
  for (bool keep : {false, true}) {
    StoredAttempt attempt;
    attempt.device = "SN-A";
    attempt.http_status = keep ? 422 : 400;
    attempt.reason = keep ? "undetermined" : "bad flag";
    attempt.query_json = R"({"device":"SN-A","sensor":"nope"})";
    attempt.samples_csv = samples;
    ASSERT_TRUE(store->InsertAttempt(keep, &attempt).ok());
    EXPECT_GT(attempt.id, 0);
    EXPECT_FALSE(attempt.created_at.empty());
  }
  std::vector<StoredAttempt> attempts;
  ASSERT_TRUE(store->Attempts("SN-A", 0, &attempts).ok());
  ASSERT_EQ(attempts.size(), 2u);
  EXPECT_EQ(attempts[0].http_status, 400);  // Oldest first.
  EXPECT_EQ(attempts[0].reason, "bad flag");
  EXPECT_FALSE(attempts[0].samples_kept);
  EXPECT_TRUE(attempts[1].samples_kept);
  EXPECT_EQ(attempts[0].samples_bytes, static_cast<int64_t>(samples.size()));
  ASSERT_TRUE(store->Attempts("SN-A", 1, &attempts).ok());
  ASSERT_EQ(attempts.size(), 1u);
  EXPECT_EQ(attempts[0].http_status, 422);  // The newest kept by the limit.
}

// Prune deletes the calibrations and attempts created before its cutoff, not those at it, and
// a deleted id is never given again, even after deleting the newest.
inline void ExpectPruneDeletesOnlyWhatIsOlderAndIdsAreNotReused(CalibrationStore* store) {
  const std::string cutoff = "2026-06-01T00:00:00.000Z";
  for (const char* when : {"2026-05-31T23:59:59.999Z", "2026-06-01T00:00:00.000Z", ""}) {
    StoredCalibration c = Calibration("SN-P");
    c.created_at = when;
    ASSERT_TRUE(store->Insert(&c).ok());
    StoredAttempt attempt;
    attempt.device = "SN-P";
    attempt.created_at = when;
    attempt.http_status = 400;
    attempt.reason = "r";
    attempt.query_json = "{}";
    ASSERT_TRUE(store->InsertAttempt(false, &attempt).ok());
  }
  int64_t calibrations = -1, attempts = -1;
  ASSERT_TRUE(store->Prune(cutoff, &calibrations, &attempts).ok());
  EXPECT_EQ(calibrations, 1);
  EXPECT_EQ(attempts, 1);
  std::vector<StoredCalibration> history;
  ASSERT_TRUE(store->History("SN-P", 0, &history).ok());
  ASSERT_EQ(history.size(), 2u);
  EXPECT_EQ(history[0].id, 2);
  std::vector<StoredAttempt> left;
  ASSERT_TRUE(store->Attempts("SN-P", 0, &left).ok());
  EXPECT_EQ(left.size(), 2u);
  ASSERT_TRUE(store->Prune("9999-01-01T00:00:00.000Z", &calibrations, &attempts).ok());
  EXPECT_EQ(calibrations, 2);
  EXPECT_EQ(attempts, 2);
  StoredCalibration next = Calibration("SN-P");
  ASSERT_TRUE(store->Insert(&next).ok());
  EXPECT_EQ(next.id, 4);
  EXPECT_EQ(CalibrationStore::FormatTime(0), "1970-01-01T00:00:00.000Z");
}

}  // namespace ironfit

#endif  // IRONFIT_TESTS_STORE_TESTING_H_
