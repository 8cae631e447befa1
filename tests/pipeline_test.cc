// The command line and the service go through one pipeline (pipeline/): the same samples and
// flags give the same calibration file and firmware header from `ironfit fit` and from
// `ironfit serve`, and the same outcome gets the exit status and the HTTP status that
// common/outcome.h maps it to.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "common/outcome.h"
#include "tests/cli_run.h"
#include "tests/server_process.h"
#include "tests/service_load.h"

// Last: it brings in <resolv.h>, whose `_res` macro breaks Eigen's headers.
#include <httplib.h>

namespace ironfit {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

// A server on a fresh database, with `flags`, in a directory of its own.
class Server {
 public:
  Server(const std::string& name, const std::vector<std::string>& flags)
      : dir_(testing::TempDir() + "/pipeline_" + name + "." + std::to_string(getpid())) {
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::string error;
    started_ = process_.Start(dir_ + "/calibrations.db", flags, dir_ + "/server.log", &error);
    EXPECT_TRUE(started_) << error;
    client_ = std::make_unique<httplib::Client>("127.0.0.1", process_.port());
    client_->set_read_timeout(60);
  }
  ~Server() {
    if (process_.running()) {
      EXPECT_EQ(process_.Stop(), 0) << "the server did not stop cleanly";
    }
    fs::remove_all(dir_);
  }
  bool started() const { return started_; }
  const std::string& dir() const { return dir_; }
  httplib::Result Post(const std::string& query, const std::string& body) {
    return client_->Post(("/v1/calibrations?" + query).c_str(), body, "text/csv");
  }
  httplib::Result Get(const std::string& path) { return client_->Get(path.c_str()); }

 private:
  std::string dir_;
  ServerProcess process_;
  bool started_ = false;
  std::unique_ptr<httplib::Client> client_;
};

Json Parse(const std::string& text) {
  Json json = Json::parse(text, nullptr, /*allow_exceptions=*/false);
  EXPECT_FALSE(json.is_discarded()) << "not JSON: " << text.substr(0, 400);
  return json;
}

// The header without the lines that name where and when it was made: the command line names
// the file, the service the device, and each its own second.
std::string WithoutSourceAndDate(const std::string& header, const std::string& source) {
  std::istringstream in(header);
  std::string line, kept;
  while (std::getline(in, line)) {
    if (line.find(source) != std::string::npos || line.find(" UTC") != std::string::npos) continue;
    kept += line + "\n";
  }
  return kept;
}

// On one thread each (the server fits on one; --threads=1 for the command line), the same
// samples give the same numbers to the last bit: one function made both outputs.
TEST(PipelineTest, FitAndServeWriteTheSameCalibrationAndHeader) {
  Server server("artefacts", {});
  ASSERT_TRUE(server.started());
  const std::string body = LoadBodies(2000, 1)[0];
  const httplib::Result reply = server.Post("device=SN-P1&" + std::string(LoadQuery()), body);
  ASSERT_TRUE(reply);
  ASSERT_EQ(reply->status, 201) << reply->body;
  const Json answer = Parse(reply->body);
  const httplib::Result served_header = server.Get(
      "/v1/calibrations/" + std::to_string(answer["id"].get<int64_t>()) + "?format=header");
  ASSERT_TRUE(served_header);
  ASSERT_EQ(served_header->status, 200) << served_header->body;

  const std::string samples = server.dir() + "/samples.csv";
  WriteFile(samples, body);
  const CliRun fit =
      RunIronfit("fit --threads=1 --sensor=ak8963 --asa=176,178,165 --json=" + server.dir() +
                     "/cli.json --header=" + server.dir() + "/cli.h " + samples,
                 "pipeline_fit");
  ASSERT_EQ(fit.exit_status, 0) << fit.err;
  const Json cli = Parse(Slurp(server.dir() + "/cli.json"));
  ASSERT_TRUE(cli.is_object());
  for (const auto& [key, value] : cli.items()) {
    ASSERT_TRUE(answer.contains(key)) << key;
    if (key != "input") {
      EXPECT_EQ(answer[key], value) << key;
      continue;
    }
    // Where the samples came from: the file, or the request body; the rest as read.
    EXPECT_EQ(value["source"], samples);
    EXPECT_EQ(answer[key]["source"], "request body");
    Json cli_input = value, served_input = answer[key];
    cli_input.erase("source");
    served_input.erase("source");
    EXPECT_EQ(served_input, cli_input);
  }
  const std::string cli_header = WithoutSourceAndDate(Slurp(server.dir() + "/cli.h"), samples);
  EXPECT_NE(cli_header.find("ironfit_calibrate"), std::string::npos) << cli_header;
  EXPECT_EQ(WithoutSourceAndDate(served_header->body, "device SN-P1"), cli_header);
}

struct OutcomeCase {
  std::string name;
  std::string body;
  std::string query;      // After device=SN&.
  std::string cli_flags;  // The same settings as flags of fit.
  int exit_status;        // What fit exits with.
};

// Each outcome's exit status on the command line, and on the service the HTTP status that
// common/outcome.h maps it to with the same exit_status in the answer.
TEST(PipelineTest, EachOutcomeGetsOneExitStatusAndOneHttpStatus) {
  // The gates are the server's policy: this one fails the good recording's offset.
  Server strict("strict", {"--max_offset_ut=1"});
  Server plain("plain", {});
  ASSERT_TRUE(strict.started() && plain.started());
  const std::string plane = plain.dir() + "/plane.csv";
  ASSERT_EQ(RunIronfit("synth --coverage=plane --output=" + plane, "pipeline_synth").exit_status,
            0);
  const std::string good = LoadBodies(2000, 1)[0];
  const std::vector<OutcomeCase> cases = {
      {"calibrated", good, LoadQuery(), "--sensor=ak8963 --asa=176,178,165", 0},
      {"gate fails", good, LoadQuery(), "--sensor=ak8963 --asa=176,178,165 --max_offset_ut=1", 4},
      {"undetermined", Slurp(plane), "", "", 3},
      {"bad parameter", good, "sensor=nope", "--sensor=nope", 2},
      {"bad samples", "x,y,z\n1,2,oops\n", "", "", 2},
  };
  for (const OutcomeCase& c : cases) {
    const std::string samples = plain.dir() + "/case.csv";
    WriteFile(samples, c.body);
    const CliRun fit = RunIronfit("fit " + c.cli_flags + " " + samples, "pipeline_outcome");
    EXPECT_EQ(fit.exit_status, c.exit_status) << c.name << "\n" << fit.err;
    Server& server = c.exit_status == 4 ? strict : plain;
    const httplib::Result reply =
        server.Post("device=SN" + (c.query.empty() ? "" : "&" + c.query), c.body);
    ASSERT_TRUE(reply) << c.name;
    EXPECT_EQ(reply->status, HttpStatus(OutcomeOfExitStatus(fit.exit_status))) << c.name << "\n"
                                                                               << reply->body;
    EXPECT_EQ(Parse(reply->body)["exit_status"], fit.exit_status) << c.name << "\n" << reply->body;
  }
}

}  // namespace
}  // namespace ironfit
