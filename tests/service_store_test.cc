// `ironfit serve` tells the truth about its store (issue 16, item 5): a database deleted,
// replaced, or whose shared memory cannot be written under the running server answers 503, never
// 201, and the server lives; /healthz says what is wrong; fits_total counts what was stored.
// And attempts are records too (item 6): a 400 or 422 is listed by its device's attempts route,
// its samples kept only with --store_failed_samples; --retention_days deletes what is older.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "service/calibration_store.h"
#include "tests/server_process.h"
#include "tests/service_load.h"
#include "tests/testing.h"

// Last: it brings in <resolv.h>, whose `_res` macro breaks Eigen's headers.
#include <httplib.h>

namespace ironfit {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

// The value of one series in /metrics text, or -1 when it is absent.
double MetricsSeries(const std::string& metrics, const std::string& series) {
  std::istringstream lines(metrics);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind(series + " ", 0) == 0) return std::stod(line.substr(series.size() + 1));
  }
  return -1;
}

class ServiceStoreTest : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::TempDir() + "/service_store_" +
           testing::UnitTest::GetInstance()->current_test_info()->name() + "." +
           std::to_string(getpid());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    // An immutable file cannot be removed: undo the test's chattr first.
    if (immutable_) std::system(("chattr -i '" + db() + "-shm' 2>/dev/null").c_str());
    if (server_.running()) {
      EXPECT_EQ(server_.Stop(), 0) << "the server did not stop cleanly";
    }
    fs::remove_all(dir_);
  }
  void Start(const std::vector<std::string>& flags = {}) {
    std::string error;
    ASSERT_TRUE(server_.Start(db(), flags, log(), &error)) << error;
    client_ = std::make_unique<httplib::Client>("127.0.0.1", server_.port());
    client_->set_read_timeout(60);
  }
  std::string db() const { return dir_ + "/calibrations.db"; }
  std::string log() const { return dir_ + "/server.log"; }
  // A POST of a good recording (or `body`) with `query`: its status, -1 without an answer.
  int Post(const std::string& device = "SN-1", const std::string& query = LoadQuery(),
           const std::string* body = nullptr) {
    static const std::string good = LoadBodies(2000, 1)[0];
    const httplib::Result reply =
        client_->Post(("/v1/calibrations?device=" + device + "&" + query).c_str(),
                      body != nullptr ? *body : good, "text/csv");
    return reply ? reply->status : -1;
  }
  Json GetJson(const std::string& path, int* status) {
    const httplib::Result reply = client_->Get(path.c_str());
    *status = reply ? reply->status : -1;
    return reply ? Json::parse(reply->body, nullptr, false) : Json();
  }
  // /healthz's status code and document.
  int Health(Json* health) {
    const httplib::Result reply = client_->Get("/healthz");
    if (!reply) return -1;
    *health = Json::parse(reply->body, nullptr, false);
    return reply->status;
  }

  std::string dir_;
  ServerProcess server_;
  std::unique_ptr<httplib::Client> client_;
  bool immutable_ = false;
};

TEST_F(ServiceStoreTest, ADeletedDatabaseAnswers503AndCountsOnlyWhatWasStored) {
  Start();
  ASSERT_EQ(Post(), 201);
  for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(db() + suffix);
  EXPECT_EQ(Post(), 503) << "stored into a deleted file";
  EXPECT_EQ(Post(), 503);
  EXPECT_EQ(client_->Get("/v1/calibrations/1")->status, 503);
  Json health;
  EXPECT_EQ(Health(&health), 503);
  EXPECT_EQ(health["status"], "deleted") << health;
  EXPECT_NE(health["error"].get<std::string>().find("deleted"), std::string::npos) << health;
  const std::string metrics = client_->Get("/metrics")->body;
  EXPECT_EQ(MetricsSeries(metrics, R"(ironfit_fits_total{verdict="pass"})"), 1) << metrics;
  EXPECT_EQ(MetricsSeries(metrics, R"(ironfit_fits_total{verdict="unstored"})"), 2) << metrics;
  EXPECT_EQ(server_.Stop(), 0);
  EXPECT_NE(Slurp(log()).find("deleted while the server had it open"), std::string::npos);
}

TEST_F(ServiceStoreTest, AReplacedDatabaseAnswers503) {
  Start();
  ASSERT_EQ(Post(), 201);
  // A restore copied over the live file: same path, another inode.
  fs::copy_file(db(), db() + ".copy");
  fs::rename(db() + ".copy", db());
  EXPECT_EQ(Post(), 503) << "stored into a file that is no longer the path's";
  Json health;
  EXPECT_EQ(Health(&health), 503);
  EXPECT_EQ(health["status"], "replaced") << health;
}

TEST_F(ServiceStoreTest, AnUnwritableSharedMemoryAnswers503AndTheServerLives) {
  Start();
  ASSERT_EQ(Post(), 201);
  // Writes through SQLite's mapping of an immutable -shm raise SIGBUS (ext4, as root).
  if (std::system(("chattr +i '" + db() + "-shm' 2>/dev/null").c_str()) != 0) {
    GTEST_SKIP() << "chattr +i does not work here (not root, or not ext4/xfs/btrfs)";
  }
  immutable_ = true;
  EXPECT_EQ(Post(), 503);
  EXPECT_EQ(Post(), 503);
  Json health;
  EXPECT_EQ(Health(&health), 503) << "the server died or says ok";
  EXPECT_EQ(health["status"], "unavailable") << health;
  std::system(("chattr -i '" + db() + "-shm'").c_str());
  immutable_ = false;
  EXPECT_EQ(server_.Stop(), 0);
  EXPECT_NE(Slurp(log()).find("shared memory could not be written (SIGBUS on its mapping"),
            std::string::npos)
      << Slurp(log());
}

TEST_F(ServiceStoreTest, HealthSaysDiskFullBelowTheFloor) {
  // More free space than any disk has: the floor stands in for a full disk.
  Start({"--min_free_mb=1000000000000"});
  Json health;
  EXPECT_EQ(Health(&health), 503);
  EXPECT_EQ(health["status"], "disk_full") << health;
  EXPECT_GE(health["free_bytes"].get<int64_t>(), 0);
}

TEST_F(ServiceStoreTest, RefusedPostsAreListedAsAttempts) {
  Start();
  const std::string flat = "x,y,z\n1,2,3\n1,2,3\n";
  ASSERT_EQ(Post("SN-A", "sensor=nope"), 400);
  ASSERT_EQ(Post("SN-A", LoadQuery(), &flat), 422);
  ASSERT_EQ(Post("SN-A"), 201);                        // Not an attempt.
  ASSERT_EQ(Post("bad device!", "sensor=nope"), 400);  // No device to list it under.
  int status = 0;
  const Json list = GetJson("/v1/devices/SN-A/attempts", &status);
  ASSERT_EQ(status, 200) << list;
  EXPECT_EQ(list["device"], "SN-A");
  const Json& attempts = list["attempts"];
  ASSERT_EQ(attempts.size(), 2u) << list;
  EXPECT_EQ(attempts[0]["status"], 400);
  EXPECT_EQ(attempts[0]["query"]["sensor"], "nope");
  EXPECT_EQ(attempts[1]["status"], 422);
  EXPECT_LT(attempts[0]["id"].get<int64_t>(), attempts[1]["id"].get<int64_t>());
  // The reason is the answer's own message, as the station got it.
  const httplib::Result again =
      client_->Post("/v1/calibrations?device=SN-B&sensor=nope", flat, "text/csv");
  ASSERT_TRUE(again);
  const Json answered = Json::parse(again->body);
  const Json b = GetJson("/v1/devices/SN-B/attempts", &status);
  ASSERT_EQ(status, 200);
  EXPECT_EQ(b["attempts"][0]["error"], answered["error"]);
  EXPECT_EQ(b["attempts"][0]["samples_kept"], false);
  EXPECT_EQ(b["attempts"][0]["samples_bytes"], static_cast<int64_t>(flat.size()));
  GetJson("/v1/devices/SN-C/attempts", &status);
  EXPECT_EQ(status, 404);
}

TEST_F(ServiceStoreTest, FailedSamplesAreStoredOnlyWithTheFlag) {
  Start({"--store_failed_samples"});
  ASSERT_EQ(Post("SN-S", "sensor=nope"), 400);
  int status = 0;
  const Json list = GetJson("/v1/devices/SN-S/attempts", &status);
  ASSERT_EQ(status, 200);
  EXPECT_EQ(list["attempts"][0]["samples_kept"], true) << list;
}

TEST_F(ServiceStoreTest, RetentionDeletesWhatIsOlderAtStart) {
  // Rows written in the past, by the store itself, before the server starts.
  {
    std::unique_ptr<CalibrationStore> store;
    ASSERT_TRUE(CalibrationStore::Open(db(), &store).ok());
    const std::string long_ago =
        CalibrationStore::FormatTime(CalibrationStore::NowMs() - 31ll * 24 * 3600 * 1000);
    for (const std::string& when : {long_ago, std::string()}) {
      StoredCalibration c;
      c.device = "SN-OLD";
      c.created_at = when;
      c.verdict = "pass";
      c.parameters_json = c.calibration_json = "{}";
      ASSERT_TRUE(store->Insert(&c).ok());
      StoredAttempt attempt;
      attempt.device = "SN-OLD";
      attempt.created_at = when;
      attempt.http_status = 400;
      attempt.reason = "r";
      attempt.query_json = "{}";
      ASSERT_TRUE(store->InsertAttempt(false, &attempt).ok());
    }
  }
  Start({"--retention_days=30"});
  int status = 0;
  GetJson("/v1/calibrations/1", &status);
  EXPECT_EQ(status, 404) << "a calibration 31 days old outlived --retention_days=30";
  GetJson("/v1/calibrations/2", &status);
  EXPECT_EQ(status, 200);
  const Json attempts = GetJson("/v1/devices/SN-OLD/attempts", &status);
  EXPECT_EQ(attempts["attempts"].size(), 1u) << attempts;
  EXPECT_EQ(server_.Stop(), 0);
  EXPECT_NE(Slurp(log()).find("retention: deleted 1 calibrations and 1 attempts"),
            std::string::npos);
}

}  // namespace
}  // namespace ironfit
