// Two `ironfit serve` replicas on one PostgreSQL (service/postgres_store.h), as processes: the
// same devices posted through both at once, one killed with SIGKILL mid-load, and then every
// calibration any client was answered 201 is found through the other, with unique ids and each
// device's history in order. And a server that goes away is 503, never a crash, until it is
// back. And nginx in front of two replicas. Run by tests/postgres_test.sh, skipped without its
// server.
#include <gtest/gtest.h>
#include <httplib.h>
#include <signal.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "tests/postgres_testing.h"
#include "tests/server_process.h"
#include "tests/service_load.h"

namespace ironfit {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

class PostgresReplicasTest : public testing::Test {
 protected:
  void SetUp() override {
    IRONFIT_SKIP_WITHOUT_POSTGRES();
    database_ = std::make_unique<TestDatabase>();
    dir_ = (fs::temp_directory_path() / ("postgres_replicas_" + std::to_string(getpid()))).string();
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!dir_.empty()) fs::remove_all(dir_);
  }
  void Start(ServerProcess* server, const std::string& name) {
    std::string error;
    ASSERT_TRUE(server->Start(database_->uri(), {}, dir_ + "/" + name + ".log", &error)) << error;
  }

  std::unique_ptr<TestDatabase> database_;
  std::string dir_;
};

Json Parse(const std::string& text) { return Json::parse(text, nullptr, false); }

TEST_F(PostgresReplicasTest, EveryAnsweredCalibrationSurvivesAKilledReplica) {
  ServerProcess killed, survivor;
  Start(&killed, "killed");
  Start(&survivor, "survivor");
  ASSERT_TRUE(killed.running() && survivor.running());
  // The same 20 devices through both replicas at once.
  std::atomic<bool> stop_killed{false};
  LoadOptions options;
  options.requests = 600;
  options.clients = 3;
  options.samples = 500;
  options.devices = 20;
  options.device_prefix = "fleet";
  LoadOptions through_killed = options;
  through_killed.port = killed.port();
  through_killed.stop = &stop_killed;
  LoadOptions through_survivor = options;
  through_survivor.port = survivor.port();
  through_survivor.requests = 300;
  LoadResult killed_load, survivor_load;
  std::thread first([&] { killed_load = RunLoad(through_killed); });
  std::thread second([&] { survivor_load = RunLoad(through_survivor); });
  // Killed once it has answered some: its stored count is watched through the survivor.
  httplib::Client client("127.0.0.1", survivor.port());
  for (int waited = 0; waited < 400; ++waited) {
    const httplib::Result health = client.Get("/healthz");
    if (health && Parse(health->body).value("calibrations", 0) >= 150) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
  }
  killed.Kill();
  stop_killed = true;
  first.join();
  second.join();
  const int killed_201 = killed_load.Count(201);
  EXPECT_GT(killed_201, 0);
  EXPECT_LT(killed_201, 600) << "the replica was killed after its load ended";
  EXPECT_EQ(survivor_load.Count(201), 300) << "the survivor failed requests";
  std::cout << "[ replicas ] killed replica answered 201 " << killed_201 << " times, survivor "
            << survivor_load.Count(201) << "\n";

  // Every 201 from either is stored as answered and found through the survivor.
  std::map<std::string, std::set<int64_t>> answered;
  for (const LoadResult* load : {&killed_load, &survivor_load}) {
    for (const LoadAnswer& answer : load->answers) {
      if (answer.status != 201) continue;
      Json posted = Parse(answer.body);
      posted.erase("exit_status");
      const int64_t id = posted["id"];
      EXPECT_TRUE(answered[answer.device].insert(id).second) << "id " << id << " given twice";
      const httplib::Result stored = client.Get(("/v1/calibrations/" + std::to_string(id)).c_str());
      ASSERT_TRUE(stored);
      ASSERT_EQ(stored->status, 200) << "answered 201 but lost: " << answer.body.substr(0, 200);
      EXPECT_EQ(Parse(stored->body), posted);
    }
  }
  // Each device's history: in id and time order, holding every 201; its latest is the last.
  for (const auto& [device, ids] : answered) {
    const httplib::Result history = client.Get(("/v1/devices/" + device + "/calibrations").c_str());
    ASSERT_TRUE(history);
    ASSERT_EQ(history->status, 200);
    std::set<int64_t> listed;
    int64_t previous_id = 0;
    std::string previous_time;
    const Json listing = Parse(history->body);
    for (const Json& entry : listing["calibrations"]) {
      const int64_t id = entry["id"];
      const std::string time = entry["created_at"];
      EXPECT_GT(id, previous_id) << device;
      EXPECT_LE(previous_time, time) << device << " id " << id;
      previous_id = id;
      previous_time = time;
      listed.insert(id);
    }
    for (int64_t id : ids) EXPECT_EQ(listed.count(id), 1u) << device << " id " << id;
    const httplib::Result latest = client.Get(("/v1/devices/" + device + "/calibration").c_str());
    ASSERT_TRUE(latest);
    EXPECT_EQ(Parse(latest->body)["id"], previous_id) << device;
  }
  EXPECT_EQ(survivor.Stop(), 0);
}

// A database server that stops: POSTs and /healthz are 503 (the replica lives), and once it
// is back the next POST is 201 without a restart of ours. Needs the script's pg_ctl command.
TEST_F(PostgresReplicasTest, AStoppedServerIsUnavailableUntilItIsBack) {
  const char* control = std::getenv("IRONFIT_TEST_POSTGRES_CTL");
  if (control == nullptr) GTEST_SKIP() << "IRONFIT_TEST_POSTGRES_CTL is not set";
  ServerProcess server;
  Start(&server, "server");
  httplib::Client client("127.0.0.1", server.port());
  const std::string body = LoadBodies(300, 1)[0];
  const std::string post = std::string("/v1/calibrations?device=SN-DOWN&") + LoadQuery();
  httplib::Result answer = client.Post(post.c_str(), body, "text/csv");
  ASSERT_TRUE(answer);
  ASSERT_EQ(answer->status, 201) << answer->body;
  ASSERT_EQ(std::system((std::string(control) + " stop -m fast >/dev/null").c_str()), 0);
  answer = client.Post(post.c_str(), body, "text/csv");
  ASSERT_TRUE(answer);
  EXPECT_EQ(answer->status, 503) << answer->body;
  const httplib::Result health = client.Get("/healthz");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 503) << health->body;
  ASSERT_EQ(std::system((std::string(control) + " start -w >/dev/null").c_str()), 0);
  answer = client.Post(post.c_str(), body, "text/csv");
  ASSERT_TRUE(answer);
  EXPECT_EQ(answer->status, 201) << answer->body;
  const httplib::Result history = client.Get("/v1/devices/SN-DOWN/calibrations");
  ASSERT_TRUE(history);
  EXPECT_EQ(Parse(history->body)["calibrations"].size(), 2u);
  EXPECT_TRUE(server.running());
  EXPECT_EQ(server.Stop(), 0);
}

// Through nginx with packaging/nginx-replicas.conf, in front of two replicas the script started
// on one database: every request answered, each 201 found through the balancer, and both
// replicas took a share.
TEST(PostgresBalancerTest, BalancedThroughNginx) {
  const char* balancer = std::getenv("IRONFIT_TEST_BALANCER_PORT");
  const char* replicas = std::getenv("IRONFIT_TEST_REPLICA_PORTS");
  if (balancer == nullptr || replicas == nullptr) {
    GTEST_SKIP() << "IRONFIT_TEST_BALANCER_PORT is not set: tests/postgres_test.sh starts nginx";
  }
  LoadOptions options;
  options.port = std::atoi(balancer);
  options.requests = 200;
  options.clients = 4;
  options.samples = 500;
  options.devices = 10;
  options.device_prefix = "balanced";
  const LoadResult load = RunLoad(options);
  EXPECT_EQ(load.Count(201), options.requests);
  for (const LoadAnswer& answer : load.answers) {
    if (answer.status != 201) ADD_FAILURE() << answer.status << ": " << answer.body.substr(0, 300);
  }
  httplib::Client client("127.0.0.1", options.port);
  std::set<int64_t> ids;
  for (const LoadAnswer& answer : load.answers) {
    if (answer.status != 201) continue;
    const int64_t id = Parse(answer.body)["id"];
    EXPECT_TRUE(ids.insert(id).second) << "id " << id << " given twice";
    const httplib::Result stored = client.Get(("/v1/calibrations/" + std::to_string(id)).c_str());
    ASSERT_TRUE(stored);
    EXPECT_EQ(stored->status, 200) << id;
  }
  // Each replica's own count of its 201s (/metrics): both served.
  std::istringstream ports(replicas);
  int total = 0;
  for (int port = 0; ports >> port;) {
    httplib::Client replica("127.0.0.1", port);
    const httplib::Result metrics = replica.Get("/metrics");
    ASSERT_TRUE(metrics);
    const std::string series =
        "ironfit_http_requests_total{route=\"POST /v1/calibrations\",status=\"201\"} ";
    const std::size_t at = metrics->body.find(series);
    ASSERT_NE(at, std::string::npos) << "replica on " << port << " answered no POST";
    const int served = std::atoi(metrics->body.c_str() + at + series.size());
    EXPECT_GT(served, 0) << "replica on " << port;
    total += served;
  }
  EXPECT_EQ(total, options.requests);
}

}  // namespace
}  // namespace ironfit
