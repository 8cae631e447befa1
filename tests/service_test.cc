// `ironfit serve` end to end (issue 6): the real binary on a free loopback port, spoken to over
// HTTP. Each route's happy path; the answer is the calibration file `ironfit fit --json` writes
// for the same samples; every row of the command line's bad-input table that a request can
// express, with the command line's message; the limits; a bounded load from 8 clients with
// zero errors and everything stored; SIGTERM during load (nothing in flight lost) and kill -9
// during load (nothing stored lost or corrupted, SQLite integrity check).
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>
#include <zlib.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "pipeline/fit_parameters.h"
#include "service/calibration_store.h"
#include "service/service_responses.h"
#include "solver/synthetic.h"
#include "tests/bad_input_cases.h"
#include "tests/cli_run.h"
#include "tests/raw_http.h"
#include "tests/server_process.h"
#include "tests/service_load.h"

// Last: it brings in <resolv.h>, whose `_res` macro breaks Eigen's headers.
#include <httplib.h>

namespace ironfit {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

// A directory of its own per test and process.
std::string ScratchDir(const std::string& name) {
  const std::string dir = testing::TempDir() + "/service_" + name + "." + std::to_string(getpid());
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// A query value percent-encoded, as httplib's client encodes one.
std::string QueryValue(const std::string& text) {
  return httplib::detail::encode_query_param(text);
}

Json ParseJson(const std::string& text) {
  Json json = Json::parse(text, nullptr, /*allow_exceptions=*/false);
  EXPECT_FALSE(json.is_discarded()) << "not JSON: " << text.substr(0, 400);
  return json;
}

// Two JSON values equal up to `relative` in every number (the service fits on one thread, the
// command line on two; sums may round differently in the last bits).
void ExpectJsonNear(const Json& a, const Json& b, const std::string& where,
                    double relative = 1e-9) {
  if (a.is_number() && b.is_number()) {
    const double x = a.get<double>(), y = b.get<double>();
    EXPECT_LE(std::abs(x - y), relative * std::max(1.0, std::max(std::abs(x), std::abs(y))))
        << where << ": " << x << " vs " << y;
    return;
  }
  ASSERT_EQ(a.type(), b.type()) << where << ": " << a.dump() << " vs " << b.dump();
  if (a.is_object()) {
    ASSERT_EQ(a.size(), b.size()) << where << ": " << a.dump() << " vs " << b.dump();
    for (auto it = a.begin(); it != a.end(); ++it) {
      ASSERT_TRUE(b.contains(it.key())) << where << "." << it.key();
      ExpectJsonNear(it.value(), b[it.key()], where + "." + it.key(), relative);
    }
  } else if (a.is_array()) {
    ASSERT_EQ(a.size(), b.size()) << where;
    for (std::size_t i = 0; i < a.size(); ++i) {
      ExpectJsonNear(a[i], b[i], where + "[" + std::to_string(i) + "]", relative);
    }
  } else {
    EXPECT_EQ(a, b) << where;
  }
}

std::string Gzip(const std::string& text) {
  z_stream stream = {};
  deflateInit2(&stream, 9, Z_DEFLATED, 15 + 16, 9, Z_DEFAULT_STRATEGY);
  std::string out(deflateBound(&stream, text.size()), '\0');
  stream.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(text.data()));
  stream.avail_in = static_cast<uInt>(text.size());
  stream.next_out = reinterpret_cast<Bytef*>(out.data());
  stream.avail_out = static_cast<uInt>(out.size());
  deflate(&stream, Z_FINISH);
  out.resize(stream.total_out);
  deflateEnd(&stream);
  return out;
}

// A server on a fresh database for one test.
class ServiceTest : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = ScratchDir(testing::UnitTest::GetInstance()->current_test_info()->name());
    StartServer({});
  }
  void TearDown() override {
    if (server_.running()) {
      EXPECT_EQ(server_.Stop(), 0) << "the server did not stop cleanly";
    }
    fs::remove_all(dir_);
  }
  int64_t RestartAndCountStored(const LoadResult& load);
  void StartServer(const std::vector<std::string>& flags) {
    std::string error;
    ASSERT_TRUE(server_.Start(db(), flags, dir_ + "/server.log", &error)) << error;
    client_ = std::make_unique<httplib::Client>("127.0.0.1", server_.port());
    client_->set_read_timeout(60);
  }
  std::string db() const { return dir_ + "/calibrations.db"; }

  httplib::Result Post(const std::string& query, const std::string& body) {
    return client_->Post(("/v1/calibrations?" + query).c_str(), body, "text/csv");
  }
  httplib::Result Get(const std::string& path) { return client_->Get(path.c_str()); }

  std::string dir_;
  ServerProcess server_;
  std::unique_ptr<httplib::Client> client_;
};

// The samples of a good AK8963 recording, and the query that reads them.
const std::string& GoodBody() {
  static const std::string body = LoadBodies(2000, 1)[0];
  return body;
}

TEST_F(ServiceTest, PostAnswersWhatFitJsonWritesAndStoresIt) {
  const httplib::Result reply = Post("device=SN-0001&" + std::string(LoadQuery()), GoodBody());
  ASSERT_TRUE(reply);
  ASSERT_EQ(reply->status, 201) << reply->body;
  const Json answer = ParseJson(reply->body);
  EXPECT_GE(answer["id"].get<int64_t>(), 1);
  EXPECT_EQ(reply->get_header_value("Location"),
            "/v1/calibrations/" + std::to_string(answer["id"].get<int64_t>()));
  EXPECT_EQ(answer["device"], "SN-0001");
  EXPECT_TRUE(std::regex_match(answer["created_at"].get<std::string>(),
                               std::regex(R"(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\.\d{3}Z)")))
      << answer["created_at"];
  EXPECT_EQ(answer["verdict"], "pass");
  EXPECT_EQ(answer["exit_status"], 0);

  // The same samples and flags through `ironfit fit --json`.
  WriteFile(dir_ + "/samples.csv", GoodBody());
  const CliRun fit = RunIronfit(
      "fit --sensor=ak8963 --asa=176,178,165 --json=" + dir_ + "/cli.json " + dir_ + "/samples.csv",
      "service_fit");
  ASSERT_EQ(fit.exit_status, 0) << fit.err;
  const Json cli = ParseJson(Slurp(dir_ + "/cli.json"));
  EXPECT_EQ(answer["format"], cli["format"]);
  ExpectJsonNear(answer["sensor"], cli["sensor"], "sensor");
  ExpectJsonNear(answer["imus"], cli["imus"], "imus");
  EXPECT_EQ(answer["input"]["source"], "request body");

  // The answer is a calibration file: `ironfit apply` takes it as it is.
  WriteFile(dir_ + "/served.json", reply->body);
  const CliRun apply = RunIronfit("apply --calibration=" + dir_ + "/served.json --output=" + dir_ +
                                      "/applied.csv " + dir_ + "/samples.csv",
                                  "service_apply");
  EXPECT_EQ(apply.exit_status, 0) << apply.err;
}

TEST_F(ServiceTest, APostWithALocationAndAnAccelerometerAnswersAsFitDoes) {
  const std::string samples = dir_ + "/aligned.csv";
  ASSERT_EQ(RunIronfit("synth --accel --misalignment_deg=1,2,-1 --samples=2000 --output=" + samples,
                       "service_synth")
                .exit_status,
            0);
  const std::string flags = "location=45.07,7.69,240&date=2026-06-01&accel_columns=ax,ay,az";
  const httplib::Result reply = Post("device=SN-0002&" + flags, Slurp(samples));
  ASSERT_TRUE(reply);
  ASSERT_EQ(reply->status, 201) << reply->body;
  const Json answer = ParseJson(reply->body);
  const CliRun fit = RunIronfit(
      "fit --location=45.07,7.69,240 --date=2026-06-01 "
      "--accel_columns=ax,ay,az --json=" +
          dir_ + "/aligned.json " + samples,
      "service_fit_aligned");
  ASSERT_EQ(fit.exit_status, 0) << fit.err;
  const Json cli = ParseJson(Slurp(dir_ + "/aligned.json"));
  ASSERT_TRUE(answer["imus"][0].contains("alignment")) << reply->body;
  EXPECT_EQ(answer["imus"][0]["field_model"]["model"], "WMM2025");
  ExpectJsonNear(answer["imus"], cli["imus"], "imus");
}

TEST_F(ServiceTest, GetRoutesAnswerWhatWasStored) {
  const std::string query = "device=SN-7&" + std::string(LoadQuery());
  const httplib::Result first = Post(query, GoodBody());
  const httplib::Result second = Post(query, LoadBodies(2000, 2)[1]);
  ASSERT_TRUE(first && second);
  ASSERT_EQ(first->status, 201);
  ASSERT_EQ(second->status, 201);
  Json posted = ParseJson(second->body);
  const int64_t id = posted["id"];
  posted.erase("exit_status");  // Said to the station; not part of the stored record.

  const httplib::Result latest = Get("/v1/devices/SN-7/calibration");
  ASSERT_TRUE(latest);
  ASSERT_EQ(latest->status, 200);
  EXPECT_EQ(ParseJson(latest->body), posted);

  const httplib::Result one = Get("/v1/calibrations/" + std::to_string(id));
  ASSERT_TRUE(one);
  ASSERT_EQ(one->status, 200);
  EXPECT_EQ(ParseJson(one->body), posted);

  const httplib::Result history = Get("/v1/devices/SN-7/calibrations");
  ASSERT_TRUE(history);
  ASSERT_EQ(history->status, 200);
  const Json list = ParseJson(history->body)["calibrations"];
  ASSERT_EQ(list.size(), 2u);
  EXPECT_EQ(list[0]["id"], ParseJson(first->body)["id"]);
  EXPECT_EQ(list[1]["id"], id);
  EXPECT_EQ(list[1]["verdict"], "pass");
  EXPECT_EQ(list[1]["url"], "/v1/calibrations/" + std::to_string(id));
  // The samples are stored, compressed: the exact body comes back.
  EXPECT_EQ(list[1]["samples_bytes"], LoadBodies(2000, 2)[1].size());
  EXPECT_LT(list[1]["samples_stored_bytes"].get<int64_t>(),
            list[1]["samples_bytes"].get<int64_t>());
  const httplib::Result csv = Get("/v1/calibrations/" + std::to_string(id) + "?format=csv");
  ASSERT_TRUE(csv);
  EXPECT_EQ(csv->body, LoadBodies(2000, 2)[1]);

  // Computed again from what was stored — the samples and the query — it is the same.
  const Json& request = posted["request"];
  EXPECT_EQ(request["query"]["device"], "SN-7");
  EXPECT_EQ(request["gates"]["max_rms_percent"], 3.0);
  std::string again_query;
  for (const auto& [name, value] : request["query"].items()) {
    again_query += (again_query.empty() ? "" : "&") + name + "=" +
                   QueryValue(name == "device" ? "SN-7-again" : value.get<std::string>());
  }
  const httplib::Result again = Post(again_query, csv->body);
  ASSERT_TRUE(again);
  ASSERT_EQ(again->status, 201);
  EXPECT_EQ(ParseJson(again->body)["imus"], posted["imus"]);

  // The firmware header, as `ironfit fit --header` writes it for a counts sensor.
  const httplib::Result header = Get("/v1/calibrations/" + std::to_string(id) + "?format=header");
  ASSERT_TRUE(header);
  ASSERT_EQ(header->status, 200) << header->body;
  EXPECT_NE(header->body.find("IRONFIT_NUM_IMUS"), std::string::npos) << header->body;
  EXPECT_EQ(header->get_header_value("Content-Type").rfind("text/x-c", 0), 0u);

  // What is not there is 404, with a message; a bad format is 400.
  for (const std::string path :
       {"/v1/devices/SN-8/calibration", "/v1/devices/SN-8/calibrations", "/v1/calibrations/999999",
        "/v1/calibrations/abc", "/v1/nothing", "/"}) {
    const httplib::Result missing = Get(path);
    ASSERT_TRUE(missing) << path;
    EXPECT_EQ(missing->status, 404) << path;
    EXPECT_TRUE(ParseJson(missing->body).contains("error")) << path << ": " << missing->body;
  }
  const httplib::Result format = Get("/v1/calibrations/" + std::to_string(id) + "?format=xml");
  ASSERT_TRUE(format);
  EXPECT_EQ(format->status, 400);
  // A generic sensor's calibration has the float header, which takes µT.
  const httplib::Result generic = Post(
      "device=SN-9", "x,y,z\n" + [] {
        std::string rows;
        for (const auto& s : MakeSyntheticSamples(SyntheticOptions()).field_ut) {
          rows += std::to_string(s.x()) + "," + std::to_string(s.y()) + "," +
                  std::to_string(s.z()) + "\n";
        }
        return rows;
      }());
  ASSERT_TRUE(generic);
  ASSERT_EQ(generic->status, 201) << generic->body;
  const httplib::Result float_header =
      Get(generic->get_header_value("Location") + "?format=header");
  ASSERT_TRUE(float_header);
  EXPECT_EQ(float_header->status, 200);
  EXPECT_NE(float_header->body.find("const float field_ut[3]"), std::string::npos)
      << float_header->body;
}

// `text` with every spelling of the samples' name and every date as one placeholder: what
// `fit` names by the file's path and the run's time, the service names "device SERIAL" and
// "request body" and dates by the calibration's time.
std::string Normalized(std::string text, const std::vector<std::string>& names) {
  for (const std::string& name : names) {
    for (std::size_t at = text.find(name); at != std::string::npos; at = text.find(name, at)) {
      text.replace(at, name.size(), "SOURCE");
    }
  }
  return std::regex_replace(text, std::regex(R"(\d{4}-\d\d-\d\d \d\d:\d\d:\d\d UTC)"), "DATE");
}

// The "NAME VALUE" lines of a .parm and the tab-separated ones of a .params, comments left out.
std::map<std::string, double> ParameterValues(const std::string& text) {
  std::map<std::string, double> values;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    std::vector<std::string> words;
    for (std::string word; fields >> word;) words.push_back(word);
    if (words.size() == 2) values[words[0]] = std::stod(words[1]);  // .parm
    if (words.size() == 5) values[words[2]] = std::stod(words[3]);  // .params
  }
  return values;
}

// ?format=html|parm|params: what `fit --report`, `--ardupilot` and `--px4` write for the stored
// samples and query, made again by the service (service/stored_outputs.h).
TEST_F(ServiceTest, AStoredCalibrationAsTheReportAndTheAutopilotFiles) {
  const httplib::Result posted = Post("device=SN-R&" + std::string(LoadQuery()), GoodBody());
  ASSERT_TRUE(posted);
  ASSERT_EQ(posted->status, 201) << posted->body;
  const Json stored = ParseJson(posted->body);
  const std::string id = std::to_string(stored["id"].get<int64_t>());
  const std::string location = posted->get_header_value("Location");
  // The command line on one thread, as the service fits: the same numbers to the last bit.
  const std::string samples = dir_ + "/samples.csv";
  WriteFile(samples, GoodBody());
  const CliRun fit = RunIronfit(
      "fit --threads=1 --sensor=ak8963 --asa=176,178,165 --report=" + dir_ +
          "/cli.html --ardupilot=" + dir_ + "/cli.parm --px4=" + dir_ + "/cli.params " + samples,
      "service_outputs");
  ASSERT_EQ(fit.exit_status, 0) << fit.err;
  const std::vector<std::string> names = {samples, "device SN-R", "request body"};
  const std::pair<const char*, const char*> formats[] = {
      {"html", "cli.html"}, {"parm", "cli.parm"}, {"params", "cli.params"}};
  for (const auto& [format, cli_file] : formats) {
    const httplib::Result reply = Get(location + "?format=" + format);
    ASSERT_TRUE(reply) << format;
    ASSERT_EQ(reply->status, 200) << format << ": " << reply->body;
    EXPECT_EQ(Normalized(reply->body, names), Normalized(Slurp(dir_ + "/" + cli_file), names))
        << format;
    // Dated by the calibration, not by the request.
    const std::string created = stored["created_at"];
    EXPECT_NE(reply->body.find(created.substr(0, 10) + " " + created.substr(11, 8) + " UTC"),
              std::string::npos)
        << format;
    const std::string disposition = reply->get_header_value("Content-Disposition");
    EXPECT_EQ(disposition, std::string(format == std::string("html") ? "inline" : "attachment") +
                               "; filename=\"calibration-" + id + "." + format + "\"");
  }
  EXPECT_EQ(Get(location + "?format=html")->get_header_value("Content-Type"),
            "text/html; charset=utf-8");
  EXPECT_EQ(Get(location + "?format=parm")->get_header_value("Content-Type"),
            "text/plain; charset=utf-8");
  EXPECT_EQ(Get(location + "?format=header")->get_header_value("Content-Disposition"),
            "attachment; filename=\"calibration-" + id + ".h\"");

  // The parameters hold the stored calibration's offset, in each autopilot's unit and sign
  // (docs/firmware.md: ArduPilot OFS = −10·b mG, PX4 OFF = 0.01·b gauss), to the rounding
  // they are printed with: 6 decimals in a .parm, 9 significant digits in a .params.
  const Json offset_ut = stored["imus"][0]["fit"]["offset_ut"];
  const std::map<std::string, double> parm = ParameterValues(Get(location + "?format=parm")->body);
  const std::map<std::string, double> params =
      ParameterValues(Get(location + "?format=params")->body);
  const char* axes[] = {"X", "Y", "Z"};
  for (int i = 0; i < 3; ++i) {
    const double b = offset_ut[i].get<double>();
    ASSERT_TRUE(parm.count(std::string("COMPASS_OFS_") + axes[i])) << i;
    EXPECT_NEAR(parm.at(std::string("COMPASS_OFS_") + axes[i]), -10.0 * b, 1e-6);
    const std::string px4_name = std::string("CAL_MAG0_") + axes[i] + "OFF";
    ASSERT_TRUE(params.count(px4_name)) << px4_name;
    EXPECT_NEAR(params.at(px4_name), 0.01 * b, 1e-8 * 0.01 * std::abs(b));
  }
  // compass_index as `fit --compass_index`; only for the autopilot files.
  const httplib::Result second = Get(location + "?format=parm&compass_index=2");
  ASSERT_TRUE(second);
  ASSERT_EQ(second->status, 200) << second->body;
  EXPECT_EQ(ParameterValues(second->body).count("COMPASS_OFS2_X"), 1u) << second->body;
  for (const std::string query : {"?format=parm&compass_index=4", "?format=html&compass_index=1",
                                  "?format=params&compass_index=x"}) {
    const httplib::Result refused = Get(location + query);
    ASSERT_TRUE(refused) << query;
    EXPECT_EQ(refused->status, 400) << query;
    EXPECT_TRUE(ParseJson(refused->body).contains("error")) << query << ": " << refused->body;
  }
}

// A calibration that passes ironfit's gates but that ArduPilot would reject (an offset of
// 250 µT, 2500 mG, beyond COMPASS_OFFS_MAX's 1800): 422 with the command line's reason; PX4,
// which only warns of a large offset, takes it.
TEST_F(ServiceTest, AnAutopilotsRefusalIsA422WithItsReason) {
  SyntheticOptions options;
  options.offset_ut = Eigen::Vector3d(250.0, 0.0, 0.0);
  std::string body = "x,y,z\n";
  for (const auto& s : MakeSyntheticSamples(options).field_ut) {
    body +=
        std::to_string(s.x()) + "," + std::to_string(s.y()) + "," + std::to_string(s.z()) + "\n";
  }
  const httplib::Result posted = Post("device=SN-BIG", body);
  ASSERT_TRUE(posted);
  ASSERT_EQ(posted->status, 201) << posted->body;
  const std::string location = posted->get_header_value("Location");
  const httplib::Result parm = Get(location + "?format=parm");
  ASSERT_TRUE(parm);
  EXPECT_EQ(parm->status, 422);
  EXPECT_EQ(parm->get_header_value("Content-Type"), "application/json; charset=utf-8");
  const std::string error = ParseJson(parm->body)["error"];
  // The value as ArduPilot would get it, −10·b mG, printed to 6 significant digits.
  const std::string would_be = "COMPASS_OFS_X would be ";
  const std::size_t at = error.find(would_be);
  ASSERT_NE(at, std::string::npos) << error;
  const double offset_x_ut = ParseJson(posted->body)["imus"][0]["fit"]["offset_ut"][0];
  EXPECT_NEAR(std::stod(error.substr(at + would_be.size())), -10.0 * offset_x_ut,
              1e-5 * 10.0 * std::abs(offset_x_ut))
      << error;
  EXPECT_NE(error.find("|OFS| < 1800 mG"), std::string::npos) << error;
  const httplib::Result params = Get(location + "?format=params");
  ASSERT_TRUE(params);
  EXPECT_EQ(params->status, 200) << params->body;
}

// A stored row whose calibration this ironfit does not compute again from its samples (as after
// an upgrade that fits differently) gets no report or autopilot file describing other numbers:
// 409, while ?format=json still answers the stored calibration; a row whose query cannot be
// read back is a 500 naming the calibration.
TEST_F(ServiceTest, AnOutputIsNeverMadeFromNumbersOtherThanTheStoredOnes) {
  const httplib::Result posted = Post("device=SN-U&" + std::string(LoadQuery()), GoodBody());
  ASSERT_TRUE(posted);
  ASSERT_EQ(posted->status, 201) << posted->body;
  ASSERT_EQ(server_.Stop(), 0);
  int64_t changed_id = 0, unreadable_id = 0;
  {
    std::unique_ptr<CalibrationStore> store;
    ASSERT_TRUE(CalibrationStore::Open(db(), &store).ok());
    StoredCalibration row;
    bool found = false;
    ASSERT_TRUE(store->Get(1, /*with_samples=*/true, &row, &found).ok() && found);
    // The same samples and query, the offset's first digit changed.
    StoredCalibration changed = row;
    changed.id = 0;
    const std::string key = "\"offset_ut\":";
    const std::size_t at = changed.calibration_json.find(key);
    ASSERT_NE(at, std::string::npos);
    char& digit = changed.calibration_json[changed.calibration_json.find_first_of("0123456789",
                                                                                  at + key.size())];
    digit = digit == '9' ? '1' : digit + 1;
    ASSERT_TRUE(store->Insert(&changed).ok());
    changed_id = changed.id;
    StoredCalibration unreadable = row;
    unreadable.id = 0;
    unreadable.parameters_json = "{\"query\": {\"sensor\": \"no-such-chip\"}, \"gates\": {}}";
    ASSERT_TRUE(store->Insert(&unreadable).ok());
    unreadable_id = unreadable.id;
  }
  StartServer({});
  for (const std::string format : {"html", "parm", "params"}) {
    const httplib::Result reply =
        Get("/v1/calibrations/" + std::to_string(changed_id) + "?format=" + format);
    ASSERT_TRUE(reply) << format;
    EXPECT_EQ(reply->status, 409) << format << ": " << reply->body;
    const std::string error = ParseJson(reply->body)["error"];
    EXPECT_NE(error.find("differs from the stored calibration"), std::string::npos) << error;
    // The untouched row still answers.
    const httplib::Result good = Get("/v1/calibrations/1?format=" + format);
    ASSERT_TRUE(good) << format;
    EXPECT_EQ(good->status, 200) << format << ": " << good->body;
  }
  const httplib::Result json = Get("/v1/calibrations/" + std::to_string(changed_id));
  ASSERT_TRUE(json);
  EXPECT_EQ(json->status, 200);
  const httplib::Result unreadable =
      Get("/v1/calibrations/" + std::to_string(unreadable_id) + "?format=html");
  ASSERT_TRUE(unreadable);
  EXPECT_EQ(unreadable->status, 500) << unreadable->body;
  EXPECT_NE(ParseJson(unreadable->body)["error"].get<std::string>().find(
                "calibration " + std::to_string(unreadable_id) + ": "),
            std::string::npos)
      << unreadable->body;
}

// The value of one series in Prometheus text, or -1 when absent.
double Series(const std::string& metrics, const std::string& series) {
  std::istringstream lines(metrics);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind(series + " ", 0) == 0) return std::stod(line.substr(series.size() + 1));
  }
  return -1;
}

TEST_F(ServiceTest, HealthAndMetricsCountWhatHappened) {
  const std::string query = "device=SN-1&" + std::string(LoadQuery());
  ASSERT_EQ(Post(query, GoodBody())->status, 201);
  ASSERT_EQ(Post(query, GoodBody())->status, 201);
  ASSERT_EQ(Post(query, "x,y,z\n1,2,3\n")->status, 422);
  ASSERT_EQ(Post("device=SN-1&sensor=nope", GoodBody())->status, 400);
  ASSERT_EQ(Get("/v1/devices/SN-1/calibration")->status, 200);

  const httplib::Result health = Get("/healthz");
  ASSERT_TRUE(health);
  ASSERT_EQ(health->status, 200);
  const Json healthz = ParseJson(health->body);
  EXPECT_EQ(healthz["status"], "ok");
  EXPECT_EQ(healthz["calibrations"], 2);
  EXPECT_EQ(healthz["schema_version"], CalibrationStore::CurrentSchemaVersion());

  // A request is counted once its answer is written (httplib's logger runs after it), and each
  // of these requests came on a connection of its own: wait until the counts have caught up.
  std::string text;
  const std::string latency_count =
      R"(ironfit_http_request_duration_seconds_count{route="GET /v1/devices/{serial}/calibration"})";
  const std::string post_count =
      R"(ironfit_http_request_duration_seconds_count{route="POST /v1/calibrations"})";
  for (int tries = 0;
       tries < 100 && (Series(text, latency_count) != 1 || Series(text, post_count) != 4 ||
                       Series(text, "ironfit_http_requests_in_flight") != 1);
       ++tries) {
    if (tries > 0) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    const httplib::Result metrics = Get("/metrics");
    ASSERT_TRUE(metrics);
    ASSERT_EQ(metrics->status, 200);
    text = metrics->body;
  }
  EXPECT_EQ(
      Series(text, R"(ironfit_http_requests_total{route="POST /v1/calibrations",status="201"})"),
      2);
  EXPECT_EQ(
      Series(text, R"(ironfit_http_requests_total{route="POST /v1/calibrations",status="422"})"),
      1);
  EXPECT_EQ(
      Series(text, R"(ironfit_http_requests_total{route="POST /v1/calibrations",status="400"})"),
      1);
  EXPECT_EQ(
      Series(
          text,
          R"(ironfit_http_requests_total{route="GET /v1/devices/{serial}/calibration",status="200"})"),
      1);
  EXPECT_EQ(Series(text, R"(ironfit_fits_total{verdict="pass"})"), 2);
  EXPECT_EQ(Series(text, R"(ironfit_fits_total{verdict="undetermined"})"), 1);
  EXPECT_EQ(
      Series(text, R"(ironfit_http_request_duration_seconds_count{route="POST /v1/calibrations"})"),
      4);
  EXPECT_EQ(
      Series(
          text,
          R"(ironfit_http_request_duration_seconds_bucket{route="POST /v1/calibrations",le="+Inf"})"),
      4);
  EXPECT_EQ(Series(text, "ironfit_fit_duration_seconds_count"), 3);
  EXPECT_EQ(Series(text, "ironfit_stored_calibrations"), 2);
  // /metrics itself is in flight while it answers.
  EXPECT_EQ(Series(text, "ironfit_http_requests_in_flight"), 1);

  // The access log: one line per request, with its status and the stored id.
  EXPECT_EQ(server_.Stop(), 0);
  const std::string log = Slurp(dir_ + "/server.log");
  EXPECT_NE(log.find("access method=POST path=/v1/calibrations status=201"), std::string::npos)
      << log;
  EXPECT_NE(log.find("device=SN-1 id=1"), std::string::npos) << log;
  EXPECT_NE(log.find("status=422"), std::string::npos) << log;
}

TEST_F(ServiceTest, AGateFailureIsStoredWithVerdictFail) {
  // A 100 µT field is outside the default gate's 20..70 µT: a magnet near the station.
  SyntheticOptions options;
  options.samples = 2000;
  options.field_ut = 100.0;
  std::string body = "x,y,z\n";
  for (const auto& s : MakeSyntheticSamples(options).field_ut) {
    body +=
        std::to_string(s.x()) + "," + std::to_string(s.y()) + "," + std::to_string(s.z()) + "\n";
  }
  const httplib::Result reply = Post("device=SN-2", body);
  ASSERT_TRUE(reply);
  ASSERT_EQ(reply->status, 201) << reply->body;
  const Json answer = ParseJson(reply->body);
  EXPECT_EQ(answer["verdict"], "fail");
  EXPECT_EQ(answer["exit_status"], 4);
  const Json& failed = answer["imus"][0]["failed_gates"];
  ASSERT_EQ(failed.size(), 1u) << failed;
  EXPECT_EQ(failed[0]["gate"], "max_field_ut");
  const httplib::Result history = Get("/v1/devices/SN-2/calibrations");
  ASSERT_TRUE(history);
  EXPECT_EQ(ParseJson(history->body)["calibrations"][0]["verdict"], "fail");
}

TEST_F(ServiceTest, RefusesWhatItCannotServe) {
  const std::string good_query = LoadQuery();
  struct Refusal {
    std::string query;
    int status;
    std::string words;
  };
  const std::vector<Refusal> refusals = {
      {good_query, 400, "the device parameter is missing"},
      {"device=&" + good_query, 400, "the device parameter is missing"},
      {"device=a%2Fb&" + good_query, 400, "a serial number is 1 to 64 letters"},
      {"device=" + std::string(65, 'x') + "&" + good_query, 400, "a serial number is 1 to 64"},
      {"device=SN&colour=red", 400, "unknown parameter 'colour'"},
      {"device=SN&truth=/etc/passwd", 400, "unknown parameter 'truth'"},
      {"device=SN&sensor=ak8963&sensor=lis2mdl", 400, "parameter 'sensor' is given twice"},
      {"device=SN&model=banana", 400, "--model: 'banana' is not full, diagonal, sphere or auto"},
      {"device=SN&field_ut=48uT", 400, "--field_ut: '48uT' is not a valid double"},
  };
  for (const Refusal& refusal : refusals) {
    const httplib::Result reply = Post(refusal.query, GoodBody());
    ASSERT_TRUE(reply) << refusal.query;
    EXPECT_EQ(reply->status, refusal.status) << refusal.query << ": " << reply->body;
    const std::string error = ParseJson(reply->body).value("error", "");
    EXPECT_NE(error.find(refusal.words), std::string::npos) << refusal.query << ": " << error;
  }
  // Nothing was stored, and the service still answers.
  const httplib::Result health = Get("/healthz");
  ASSERT_TRUE(health);
  EXPECT_EQ(ParseJson(health->body)["calibrations"], 0);
}

TEST_F(ServiceTest, LimitsAnswer413) {
  ASSERT_EQ(server_.Stop(), 0);
  StartServer({"--max_body_bytes=100000", "--max_samples=1000"});
  const std::string query = "device=SN-3&" + std::string(LoadQuery());
  // 2,000 rows of counts are ~35 KB: within the body limit, over the sample limit.
  const httplib::Result samples = Post(query, GoodBody());
  ASSERT_TRUE(samples);
  EXPECT_EQ(samples->status, 413);
  EXPECT_NE(ParseJson(samples->body).value("error", "").find("2000 samples, more than the 1000"),
            std::string::npos)
      << samples->body;
  // Over the body limit (~12 bytes a row).
  const httplib::Result body = Post(query, LoadBodies(20000, 1)[0]);
  ASSERT_TRUE(body);
  EXPECT_EQ(body->status, 413);
  EXPECT_NE(ParseJson(body->body).value("error", "").find("--max_body_bytes"), std::string::npos)
      << body->body;
  // A smaller request is still served.
  const httplib::Result small = Post(query, LoadBodies(900, 1)[0]);
  ASSERT_TRUE(small);
  EXPECT_EQ(small->status, 201) << small->body;
}

// Every row of the command line's bad-input table that a request can carry — samples and the
// flags of fit, nothing that names a file — sent to the service: the status the exit status
// maps to (2 -> 400, 3 -> 422, 0 and 4 -> 201) and the command line's very words, with the file
// named "request body".
TEST_F(ServiceTest, TheCommandLinesBadInputTable) {
  int sent = 0;
  std::vector<std::string> not_applicable;
  for (const BadInputCase& c : BadInputCases()) {
    std::istringstream words(c.args);
    std::vector<std::string> args;
    for (std::string word; words >> word;) args.push_back(word);
    // A row about the file's name or path has no request to be.
    bool applicable = c.stdin_from.empty() && c.input && !c.aux && c.input_name == "samples.csv" &&
                      !args.empty() && args[0] == "fit" && args.back() == "{in}";
    // --json={out}: the answer is the calibration file.
    const auto json_out = std::find(args.begin(), args.end(), "--json={out}");
    const bool answer_is_output = json_out != args.end();
    if (answer_is_output) args.erase(json_out);
    std::string query = "device=row-" + std::to_string(sent);
    for (std::size_t k = 1; applicable && k + 1 < args.size(); ++k) {
      const std::size_t equals = args[k].find('=');
      const std::string name = args[k].substr(2, equals == std::string::npos ? 0 : equals - 2);
      const auto& names = FitParameterNames();
      applicable = args[k].rfind("--", 0) == 0 && equals != std::string::npos &&
                   std::find(names.begin(), names.end(), name) != names.end() &&
                   args[k].find('{') == std::string::npos;
      if (applicable) query += "&" + name + "=" + QueryValue(args[k].substr(equals + 1));
    }
    if (!applicable) {
      not_applicable.push_back(c.name);
      continue;
    }
    ++sent;
    const httplib::Result reply = Post(query, c.input());
    ASSERT_TRUE(reply) << c.name << ": no answer; the service died?";
    const int expected_status = c.exit_status == 2 ? 400 : c.exit_status == 3 ? 422 : 201;
    EXPECT_EQ(reply->status, expected_status) << c.name << " (" << c.args << "): " << reply->body;
    const Json answer = ParseJson(reply->body);
    if (c.exit_status == 2 || c.exit_status == 3) {
      const std::string error = answer.value("error", "");
      for (const std::string& fragment : c.fragments) {
        const std::string words = ReplaceAll(fragment, "{in}", "request body");
        EXPECT_NE(error.find(words), std::string::npos)
            << c.name << ": missing '" << words << "' in: " << error;
      }
    } else {
      EXPECT_EQ(answer.value("exit_status", -1), c.exit_status) << c.name << ": " << reply->body;
      // The row's own check of the calibration file (the same numbers as the plain file).
      if (answer_is_output && c.check) {
        CaseRun outcome;
        outcome.exit_status = c.exit_status;
        outcome.dir = dir_;
        WriteFile(dir_ + "/out", reply->body);
        SCOPED_TRACE(c.name);
        c.check(outcome);
      }
    }
  }
  std::string skipped;
  for (const std::string& name : not_applicable) skipped += " " + name;
  std::cout << "[ table    ] " << sent << " rows sent to the service; not applicable (files, "
            << "outputs, other commands):" << skipped << "\n";
  EXPECT_GT(sent, 50) << "the table's request rows went missing";
  const httplib::Result health = Get("/healthz");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200);
}

// The database file opens, SQLite's full integrity check finds it sound, and *count (if asked)
// is how many calibrations it holds.
void ExpectSoundDatabase(const std::string& db, int64_t* count) {
  std::unique_ptr<CalibrationStore> store;
  ASSERT_TRUE(CalibrationStore::Open(db, &store).ok());
  if (count != nullptr) {
    ASSERT_TRUE(store->Count(count).ok());
  }
  std::string integrity;
  ASSERT_TRUE(store->IntegrityCheck(&integrity).ok());
  EXPECT_EQ(integrity, "ok");
}

// Each request got its calibration or no connection at all: none was cut off with an error.
void ExpectCalibratedOrNotConnected(const LoadResult& load) {
  for (const LoadAnswer& answer : load.answers) {
    EXPECT_TRUE(answer.status == 201 || answer.status == 0)
        << "request " << answer.request << ": " << answer.status << " " << answer.body;
  }
}

// What a client library would not send, but a broken or hostile client does: each is answered
// at once with its own status, nothing of it is stored, and the service goes on.
TEST_F(ServiceTest, HostileRequestsAreRefusedAndNothingIsStored) {
  ASSERT_EQ(server_.Stop(), 0);
  StartServer({"--max_body_bytes=100000", "--request_timeout_s=3"});
  const int port = server_.port();
  const std::string post = "POST /v1/calibrations?device=SN-H&" + std::string(LoadQuery()) +
                           " HTTP/1.1\r\nHost: x\r\nContent-Type: text/csv\r\n";
  // Bigger than the limit once decoded: chunked, or a small gzip that inflates.
  const std::string big = LoadBodies(20000, 1)[0];
  std::string chunked;
  for (std::size_t at = 0; at < big.size(); at += 8192) {
    const std::string piece = big.substr(at, 8192);
    char size[16];
    std::snprintf(size, sizeof(size), "%zx\r\n", piece.size());
    chunked += size + piece + "\r\n";
  }
  chunked += "0\r\n\r\n";
  const std::string bomb = Gzip(std::string(50u << 20, '7'));
  struct Hostile {
    std::string name, bytes;
    int status;
  };
  const std::vector<Hostile> hostile = {
      {"chunked over the limit", post + "Transfer-Encoding: chunked\r\n\r\n" + chunked, 413},
      {"gzip bomb",
       post + "Content-Encoding: gzip\r\nContent-Length: " + std::to_string(bomb.size()) +
           "\r\n\r\n" + bomb,
       413},
      {"declared length over the limit, body never sent", post + "Content-Length: 200000\r\n\r\n",
       413},
      {"no length", post + "\r\n", 411},
      {"length twice", post + "Content-Length: 5\r\nContent-Length: 6\r\n\r\nx,y,z\n", 400},
      {"length not a number", post + "Content-Length: -5\r\n\r\n", 400},
      {"multipart form",
       ReplaceAll(post, "text/csv", "multipart/form-data; boundary=b") +
           "Content-Length: 4\r\n\r\n--b\n",
       415},
      {"unknown encoding", post + "Content-Encoding: zstd\r\nContent-Length: 6\r\n\r\nx,y,z\n",
       415},
      {"bad gzip", post + "Content-Encoding: gzip\r\nContent-Length: 6\r\n\r\nx,y,z\n", 400},
      {"PUT on a GET route", "PUT /healthz HTTP/1.1\r\nHost: x\r\n\r\n", 405},
      {"GET on the POST route", "GET /v1/calibrations HTTP/1.1\r\nHost: x\r\n\r\n", 405},
      {"DELETE nowhere", "DELETE /nothing HTTP/1.1\r\nHost: x\r\n\r\n", 404},
  };
  for (const Hostile& h : hostile) {
    const auto start = std::chrono::steady_clock::now();
    const std::vector<int> codes = StatusCodes(RawExchange(port, h.bytes));
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    ASSERT_FALSE(codes.empty()) << h.name << ": no answer";
    EXPECT_EQ(codes[0], h.status) << h.name;
    EXPECT_LT(seconds, 2.5) << h.name << ": answered only after " << seconds << " s";
  }
  // A request hidden in a body that the server refused to read is not run: one answer only.
  const std::string hidden = "GET /v1/devices/SMUGGLED/calibration HTTP/1.1\r\nHost: x\r\n\r\n";
  const std::vector<int> codes =
      StatusCodes(RawExchange(port, post + "Content-Encoding: gzip\r\nContent-Length: " +
                                        std::to_string(hidden.size()) + "\r\n\r\n" + hidden));
  EXPECT_EQ(codes, std::vector<int>{400});
  // A body that trickles in is cut at the request time (3 s here), not served for ever.
  {
    const auto start = std::chrono::steady_clock::now();
    const int fd = Connect(port);
    ASSERT_GE(fd, 0);
    const std::string head = post + "Content-Length: 90000\r\n\r\nx,y,z\n";
    send(fd, head.data(), head.size(), MSG_NOSIGNAL);
    std::string answer;
    char buffer[4096];
    for (int k = 0; k < 100 && answer.empty(); ++k) {
      send(fd, "1,2,3\n", 6, MSG_NOSIGNAL);
      pollfd wait = {fd, POLLIN, 0};
      if (poll(&wait, 1, 200) > 0) {
        const ssize_t n = recv(fd, buffer, sizeof(buffer), 0);
        if (n > 0) answer.assign(buffer, static_cast<std::size_t>(n));
        if (n <= 0) break;
      }
    }
    close(fd);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_EQ(StatusCodes(answer), std::vector<int>{408}) << answer;
    EXPECT_LT(seconds, 6.0);
  }
  // Text that is not UTF-8 in a column name is refused as the command line refuses it, here
  // with the column asked for in UTF-8 ("é") and the header in Latin-1.
  std::string latin1 = "\xe9,y,z\n" + LoadBodies(2000, 1)[0].substr(6);
  const httplib::Result named =
      Post("device=SN-L&sensor=ak8963&asa=176,178,165&columns=%C3%A9,y,z", latin1);
  ASSERT_TRUE(named);
  EXPECT_EQ(named->status, 400) << named->body;
  EXPECT_NE(named->body.find("request body:1: column name '\\\\xe9' (column 1) is not UTF-8 text"),
            std::string::npos)
      << named->body;
  const httplib::Result health = Get("/healthz");
  ASSERT_TRUE(health);
  EXPECT_EQ(ParseJson(health->body)["calibrations"], 0) << "a refused request was stored";
}

TEST_F(ServiceTest, ASecondServerOnTheSamePortIsRefused) {
  ServerProcess second;
  std::string error;
  const std::string port = "--port=" + std::to_string(server_.port());
  // Start() passes --port=0 first; a later --port wins.
  EXPECT_FALSE(second.Start(dir_ + "/second.db", {port}, dir_ + "/second.log", &error));
  EXPECT_EQ(second.Wait(10), 2);
  EXPECT_NE(Slurp(dir_ + "/second.log")
                .find("cannot listen on 127.0.0.1:" + std::to_string(server_.port())),
            std::string::npos)
      << Slurp(dir_ + "/second.log");
}

// A SIGTERM as soon as the server says it listens (a supervisor's quick stop) stops it:
// httplib ignores a stop that comes before its accept loop has begun, so the service sends the
// stop once the loop runs (before, a test's stop right after SetUp once waited 30 s in vain).
TEST_F(ServiceTest, ASigtermRightAfterTheStartStopsTheServer) {
  for (int start = 0; start < 20; ++start) {
    if (start > 0) StartServer({});
    ASSERT_EQ(server_.Stop(10.0), 0) << "start " << start;
  }
}

TEST_F(ServiceTest, ASecondSigtermStopsAtOnce) {
  // A client that sends half a request keeps the first stop waiting for it: its head whole, and
  // part of a body larger than the front reads before a handler takes the request (32 KiB).
  const int fd = Connect(server_.port());
  ASSERT_GE(fd, 0);
  const std::string head =
      "POST /v1/calibrations?device=SN-S HTTP/1.1\r\nContent-Length: 100000\r\n\r\nx";
  send(fd, head.data(), head.size(), MSG_NOSIGNAL);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  server_.Signal(SIGTERM);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const auto start = std::chrono::steady_clock::now();
  server_.Signal(SIGTERM);
  EXPECT_EQ(server_.Wait(10), 128 + SIGTERM);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 2.0);
  close(fd);
}

// The bounded load of the issue: 2,000 requests of 2,000 samples from 8 clients at once (500
// under AddressSanitizer, where they took 100 of CI's 1,800 s: the same 8 clients, paths and
// checks, a quarter of the count).
TEST_F(ServiceTest, LoadOfTwoThousandRequestsFromEightClients) {
  LoadOptions options;
  options.port = server_.port();
  if (kUnderAddressSanitizer) options.requests = 500;
  const int requests = options.requests;
  const LoadResult load = RunLoad(options);
  ASSERT_EQ(load.answers.size(), static_cast<std::size_t>(requests));
  EXPECT_EQ(load.Count(201), requests) << "errors under load";
  std::cout << "[ load     ] " << load.answers.size() << " requests in " << load.seconds
            << " s: " << load.answers.size() / load.seconds << " requests/s, p50 "
            << 1000 * load.LatencyQuantile(0.5) << " ms, p99 " << 1000 * load.LatencyQuantile(0.99)
            << " ms\n";
  // Every answer is stored and comes back as it was answered.
  std::set<int64_t> ids;
  for (const LoadAnswer& answer : load.answers) {
    Json posted = ParseJson(answer.body);
    const int64_t id = posted["id"];
    EXPECT_TRUE(ids.insert(id).second) << "id " << id << " given twice";
    const httplib::Result stored = Get("/v1/calibrations/" + std::to_string(id));
    ASSERT_TRUE(stored);
    ASSERT_EQ(stored->status, 200);
    posted.erase("exit_status");
    EXPECT_EQ(ParseJson(stored->body), posted) << "calibration " << id;
  }
  // 500 devices, four calibrations each (one under AddressSanitizer).
  const httplib::Result history = Get("/v1/devices/load-7/calibrations");
  ASSERT_TRUE(history);
  EXPECT_EQ(ParseJson(history->body)["calibrations"].size(),
            static_cast<std::size_t>(requests / options.devices));
  ASSERT_EQ(server_.Stop(), 0);
  int64_t count = 0;
  ExpectSoundDatabase(db(), &count);
  EXPECT_EQ(count, requests);
}

// Stops the server with `stop` once `after` calibrations were answered, during the load; the
// load then ends by itself (the clients' connections fail and the stop flag ends them).
LoadResult LoadInterruptedBy(int port, int after, const std::function<void()>& stop) {
  std::atomic<bool> stopped{false};
  LoadOptions options;
  options.port = port;
  options.stop = &stopped;
  LoadResult load;
  std::thread clients([&] { load = RunLoad(options); });
  // The store's count is what we watch: it grows as calibrations are committed.
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  httplib::Client watcher("127.0.0.1", port);
  for (int waited = 0; waited < 600; ++waited) {
    const httplib::Result health = watcher.Get("/healthz");
    if (health && health->status == 200 &&
        Json::parse(health->body, nullptr, false).value("calibrations", 0) >= after) {
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  stop();
  stopped = true;
  clients.join();
  return load;
}

// After the stop: every calibration answered 201 is stored as it was answered, every stored
// row reads back whole, and SQLite finds the file sound.
void ExpectEveryAnsweredCalibrationStored(const LoadResult& load, httplib::Client* client,
                                          int64_t* stored_count) {
  for (const LoadAnswer& answer : load.answers) {
    if (answer.status != 201) continue;
    Json posted = Json::parse(answer.body);
    posted.erase("exit_status");
    const httplib::Result stored =
        client->Get(("/v1/calibrations/" + std::to_string(posted["id"].get<int64_t>())).c_str());
    ASSERT_TRUE(stored);
    ASSERT_EQ(stored->status, 200) << "answered 201 but lost: " << answer.body.substr(0, 200);
    EXPECT_EQ(Json::parse(stored->body), posted);
  }
  const httplib::Result health = client->Get("/healthz");
  ASSERT_TRUE(health);
  *stored_count = Json::parse(health->body)["calibrations"];
  const std::vector<std::string> bodies = LoadBodies(2000);
  const std::set<std::string> sent(bodies.begin(), bodies.end());
  for (int64_t id = 1; id <= *stored_count; ++id) {
    const httplib::Result stored =
        client->Get(("/v1/calibrations/" + std::to_string(id) + "?format=csv").c_str());
    ASSERT_TRUE(stored);
    ASSERT_EQ(stored->status, 200) << "stored row " << id << " does not read back";
    EXPECT_EQ(sent.count(stored->body), 1u) << "row " << id << " holds samples never sent";
  }
}

// After a load that was interrupted: every answer a 201 or no connection at all; then a
// restarted server on the same database holds every answered calibration. Returns how many
// calibrations are stored.
int64_t ServiceTest::RestartAndCountStored(const LoadResult& load) {
  ExpectCalibratedOrNotConnected(load);
  StartServer({});
  int64_t stored = 0;
  ExpectEveryAnsweredCalibrationStored(load, client_.get(), &stored);
  return stored;
}

TEST_F(ServiceTest, KillNineDuringLoadLosesNoStoredCalibration) {
  const LoadResult load = LoadInterruptedBy(server_.port(), 300, [this] { server_.Kill(); });
  const int answered = load.Count(201);
  std::cout << "[ kill -9  ] after " << answered << " answered 201 (" << load.answers.size()
            << " sent)\n";
  // Killed once 300 were committed; some of those may not have reached their client.
  EXPECT_GT(answered, 0);
  // Restart on the same file: SQLite recovers from its write-ahead log.
  const int64_t stored = RestartAndCountStored(load);
  // A request killed after its commit but before its answer is stored and unanswered: so at
  // least, and at most the requests sent.
  EXPECT_GE(stored, answered);
  EXPECT_GE(stored, 300);
  EXPECT_LE(stored, static_cast<int64_t>(load.answers.size()));
  ASSERT_EQ(server_.Stop(), 0);
  ExpectSoundDatabase(db(), nullptr);
}

TEST_F(ServiceTest, SigtermFinishesTheRequestsInFlight) {
  int exit_status = -1;
  const LoadResult load =
      LoadInterruptedBy(server_.port(), 200, [&] { exit_status = server_.Stop(); });
  EXPECT_EQ(exit_status, 0);
  const int answered = load.Count(201);
  EXPECT_GE(answered, 200);
  const int64_t stored = RestartAndCountStored(load);
  // Nothing committed without its answer: a graceful stop answers what it stored.
  EXPECT_EQ(stored, answered);
}

// Echoed client text follows the program's one UTF-8 rule: valid text as sent, control and
// invalid bytes as \xNN (no line breaks in a log line), at most 200 bytes.
TEST(ServicePrintableTest, ShowsClientTextByTheOneUtf8Rule) {
  EXPECT_EQ(Printable("m\xc3\xa9x"), "m\xc3\xa9x");
  EXPECT_EQ(Printable("a\nb\xed\xa0\x80"), "a\\x0ab\\xed\\xa0\\x80");
  EXPECT_EQ(Printable(std::string(300, 'x')), std::string(200, 'x') + "...");
}

}  // namespace
}  // namespace ironfit
