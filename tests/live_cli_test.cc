// `ironfit live` end to end, driven by the simulated board of tests/live_device.h on a
// pseudo-terminal (as a USB serial board appears), on a TCP socket and through a file: it
// finishes by itself once the gates hold, its calibration is `fit`'s on its own recording, a
// resting device fills nothing, and each fault of a real stream gets its message and exit status
// with the recording kept and no half output.
#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>

#include "report/motioncal_packet.h"
#include "tests/cli_run.h"
#include "tests/live_device.h"
#include "tests/testing.h"

namespace ironfit {
namespace {

// `ironfit live ARGUMENTS` bounded to 120 s, so that a hang fails the test instead of stalling
// the suite (the board covers the sphere in about 30 s); stdin from /dev/null unless the
// arguments redirect it (" < FILE").
CliRun RunLive(const std::string& arguments) {
  const std::string out = TempPath("live_stdout.txt");
  const std::string err = TempPath("live_stderr.txt");
  CliRun run;
  const bool own_input = arguments.find(" < ") != std::string::npos;
  run.exit_status =
      RunShell("timeout -s INT 120 " + std::string(IRONFIT_BINARY) + " live " + arguments + " >" +
               out + " 2>" + err + (own_input ? "" : " </dev/null"));
  run.out = Slurp(out);
  run.err = Slurp(err);
  return run;
}

std::unique_ptr<LiveDevice> StartDevice(const LiveDeviceOptions& options,
                                        LiveDevice::Link link = LiveDevice::Link::kPty) {
  std::string error;
  std::unique_ptr<LiveDevice> device = LiveDevice::Start(options, link, &error);
  EXPECT_NE(device, nullptr) << error;
  return device;
}

nlohmann::json ReadJson(const std::string& path) {
  return nlohmann::json::parse(Slurp(path), nullptr, /*allow_exceptions=*/false);
}

// The final progress line's counts: "live 12.3 s done: 1200 samples, 800 kept (400 dropped),
// 3 bad, ...".
struct FinalCounts {
  long samples = -1, kept = -1, dropped = -1, bad = -1, other = -1;
};
FinalCounts LastProgressCounts(const std::string& out) {
  FinalCounts counts;
  const std::regex line(
      R"((\d+) samples, (\d+) kept \((\d+) dropped\), (\d+) bad, (\d+) other lines)");
  for (auto it = std::sregex_iterator(out.begin(), out.end(), line); it != std::sregex_iterator();
       ++it) {
    counts = {std::stol((*it)[1]), std::stol((*it)[2]), std::stol((*it)[3]), std::stol((*it)[4]),
              std::stol((*it)[5])};
  }
  return counts;
}

// The device's bytes as the recording holds them: every line, CRLF made LF.
std::string AsRecorded(const std::string& sent) {
  return std::regex_replace(sent, std::regex("\r\n"), "\n");
}

Eigen::Vector3d Vector(const nlohmann::json& json) {
  return Eigen::Vector3d(json[0].get<double>(), json[1].get<double>(), json[2].get<double>());
}

TEST(LiveCliTest, FinishesByItselfOnceTheGatesHoldAndItsCalibrationIsFitsOnTheRecording) {
  LiveDeviceOptions options;
  std::unique_ptr<LiveDevice> device = StartDevice(options);
  ASSERT_NE(device, nullptr);
  const std::string record = TempPath("board.log");
  const std::string live_json = TempPath("live.json");
  const CliRun live = RunLive("--port=" + device->address() + " --record=" + record +
                              " --json=" + live_json + " --send=motioncal");
  ASSERT_EQ(live.exit_status, 0) << live.out << live.err;
  EXPECT_NE(live.out.find("every gate held: done"), std::string::npos) << live.out;
  // Not a terminal: progress lines, about one a second.
  EXPECT_NE(live.out.find("live "), std::string::npos);

  // The recording is every line the board sent up to the end, and `fit` reads it.
  const std::string recorded = Slurp(record);
  ASSERT_FALSE(recorded.empty());
  EXPECT_EQ(AsRecorded(device->SentBytes()).substr(0, recorded.size()), recorded);
  const std::string fit_json = TempPath("fit.json");
  const CliRun fit = RunIronfit("fit --format=motioncal " + record + " --json=" + fit_json, "fit");
  ASSERT_EQ(fit.exit_status, 0) << fit.out << fit.err;

  // The same calibration: live fits the kept samples, a subset of the recording's, so the two
  // estimates differ by less than the subset's own uncertainty (the variance of the difference
  // of nested least-squares estimates is the difference of their variances); 4σ per axis.
  const nlohmann::json live_fit = ReadJson(live_json)["imus"][0]["fit"];
  const nlohmann::json file_fit = ReadJson(fit_json)["imus"][0]["fit"];
  const Eigen::Vector3d live_offset = Vector(live_fit["offset_ut"]);
  const Eigen::Vector3d sigma = Vector(live_fit["offset_stddev_ut"]);
  const Eigen::Vector3d file_offset = Vector(file_fit["offset_ut"]);
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_LT(std::abs(live_offset[axis] - file_offset[axis]), 4.0 * sigma[axis]) << axis;
    // And both are the board's truth within their uncertainty.
    EXPECT_LT(std::abs(live_offset[axis] - device->truth().offset_ut[axis]), 4.0 * sigma[axis])
        << axis;
  }
  // And exactly: `fit --spacing_ut=2` keeps the recording's samples by live's rule, in order.
  const std::string spaced_json = TempPath("spaced.json");
  ASSERT_EQ(RunIronfit("fit --spacing_ut=2 --format=motioncal " + record + " --json=" + spaced_json,
                       "spaced")
                .exit_status,
            0);
  const nlohmann::json spaced = ReadJson(spaced_json)["imus"][0];
  EXPECT_EQ(spaced["fit"]["offset_ut"], live_fit["offset_ut"]);
  EXPECT_EQ(spaced["fit"]["soft_iron"], live_fit["soft_iron"]);
  EXPECT_EQ(spaced["samples"], ReadJson(live_json)["imus"][0]["samples"]);
  const double direction_deg = live_fit["direction_uncertainty_deg"]["max"].get<double>();
  EXPECT_LT(direction_deg, 0.5);

  // The board got MotionCal's packet of that calibration.
  ASSERT_TRUE(device->WaitForReceived(kMotionCalPacketBytes, 5000));
  Calibration calibration;
  calibration.offset_ut = live_offset;
  for (int row = 0; row < 3; ++row) {
    calibration.soft_iron.row(row) = Vector(live_fit["soft_iron"][row]).transpose();
  }
  calibration.radius_ut = live_fit["radius_ut"].get<double>();
  EXPECT_EQ(device->ReceivedBytes(), MotionCalCalibrationPacket(calibration));
}

TEST(LiveCliTest, ATcpStreamWithCutLinesAndTextBetweenSamplesStillFinishes) {
  LiveDeviceOptions options;
  options.seed = 2;
  options.cut_every_lines = 9;
  options.text_every_lines = 5;
  std::unique_ptr<LiveDevice> device = StartDevice(options, LiveDevice::Link::kTcp);
  ASSERT_NE(device, nullptr);
  const std::string json = TempPath("live.json");
  const CliRun live = RunLive("--connect=" + device->address() + " --json=" + json);
  ASSERT_EQ(live.exit_status, 0) << live.out << live.err;
  const FinalCounts counts = LastProgressCounts(live.out);
  EXPECT_GT(counts.bad, 0) << live.out;    // The cut lines, counted and left out.
  EXPECT_GT(counts.other, 0) << live.out;  // The board's text lines.
  EXPECT_FALSE(ReadJson(json).is_discarded());
}

TEST(LiveCliTest, ARestingDeviceFillsNeitherTheBufferNorTheCoverage) {
  LiveDeviceOptions options;
  options.rest_s = 20.0;  // All of the 10 s below.
  const std::string input = TempPath("resting.log");
  WriteFile(input, DeviceText(options, 1000));
  const CliRun live = RunLive("--input=" + input);
  // 1000 samples within the noise (0.15 µT) of one point: one or two kept, coverage 1-2 cells,
  // no calibration.
  const FinalCounts counts = LastProgressCounts(live.out);
  EXPECT_EQ(counts.samples, 1000) << live.out;
  EXPECT_LE(counts.kept, 3) << live.out;
  EXPECT_EQ(counts.dropped, counts.samples - counts.kept);
  std::smatch coverage;
  ASSERT_TRUE(std::regex_search(live.out, coverage, std::regex(R"(coverage (\d+) %)")));
  EXPECT_LE(std::stoi(coverage[1]), 2) << live.out;
  EXPECT_EQ(live.exit_status, 3) << live.out;  // Nothing to calibrate from.
}

TEST(LiveCliTest, StandardInputsEndIsTheEndOfTheSamplesAndTheyAreFitted) {
  LiveDeviceOptions options;
  const std::string input = TempPath("board.log");
  WriteFile(input, DeviceText(options, 3000));  // 30 s of turning: one whole tour.
  const std::string json = TempPath("live.json");
  const CliRun live = RunLive("--input=- --json=" + json + " < " + input);
  EXPECT_EQ(live.exit_status, 0) << live.out << live.err;
  EXPECT_NE(live.out.find("the input ended"), std::string::npos) << live.out;
  EXPECT_EQ(LastProgressCounts(live.out).samples, 3000);
  EXPECT_FALSE(ReadJson(json).is_discarded());
}

TEST(LiveCliTest, CsvRowsOfAChipsCountsAreReadAsFitReadsThem) {
  const std::string input = TempPath("counts.csv");
  ASSERT_EQ(RunIronfit("synth --samples=3000 --sensor=ak8963 --output=" + input).exit_status, 0);
  const std::string live_json = TempPath("live.json");
  const std::string fit_json = TempPath("fit.json");
  const CliRun live = RunLive("--sensor=ak8963 --input=" + input + " --json=" + live_json);
  ASSERT_EQ(live.exit_status, 0) << live.out << live.err;
  EXPECT_EQ(LastProgressCounts(live.out).other, 1);  // The header line x,y,z.
  ASSERT_EQ(RunIronfit("fit --sensor=ak8963 " + input + " --json=" + fit_json, "fit").exit_status,
            0);
  // The kept samples are a subset of the file's: within 4σ of the subset's own uncertainty.
  const nlohmann::json live_fit = ReadJson(live_json)["imus"][0]["fit"];
  const nlohmann::json file_fit = ReadJson(fit_json)["imus"][0]["fit"];
  const Eigen::Vector3d difference = Vector(live_fit["offset_ut"]) - Vector(file_fit["offset_ut"]);
  const Eigen::Vector3d sigma = Vector(live_fit["offset_stddev_ut"]);
  for (int axis = 0; axis < 3; ++axis) EXPECT_LT(std::abs(difference[axis]), 4 * sigma[axis]);
  // Counts beyond the AK8963's 16-bit output are bad lines, as they are bad rows to fit.
  const std::string wrong = TempPath("wrong.csv");
  WriteFile(wrong, "x,y,z\n40000,1,2\n");
  const CliRun refused = RunLive("--sensor=ak8963 --input=" + wrong);
  EXPECT_EQ(LastProgressCounts(refused.out).bad, 1) << refused.out;
}

TEST(LiveCliTest, ADeviceUnpluggedMidStreamKeepsTheRecordingAndWritesNoOutput) {
  LiveDeviceOptions options;
  options.unplug_after_lines = 300;
  std::unique_ptr<LiveDevice> device = StartDevice(options);
  ASSERT_NE(device, nullptr);
  const std::string record = TempPath("board.log");
  const std::string json = TempPath("live.json");
  const CliRun live =
      RunLive("--port=" + device->address() + " --record=" + record + " --json=" + json);
  EXPECT_EQ(live.exit_status, 1) << live.out << live.err;
  EXPECT_NE(live.out.find("the device is gone"), std::string::npos) << live.out;
  EXPECT_NE(live.out.find("no outputs written"), std::string::npos) << live.out;
  EXPECT_FALSE(std::ifstream(json).good());
  // What arrived before the unplug is recorded: the lines the kernel delivered before the
  // hang-up (it drops what was still unread then).
  const std::string recorded = Slurp(record);
  EXPECT_EQ(AsRecorded(device->SentBytes()).substr(0, recorded.size()), recorded);
  EXPECT_GT(std::count(recorded.begin(), recorded.end(), '\n'), 200);
}

TEST(LiveCliTest, AWrongBaudRateIsNamedAsSuch) {
  LiveDeviceOptions options;
  options.binary_noise = true;
  std::unique_ptr<LiveDevice> device = StartDevice(options);
  ASSERT_NE(device, nullptr);
  const std::string json = TempPath("live.json");
  const CliRun live = RunLive("--port=" + device->address() + " --json=" + json);
  EXPECT_EQ(live.exit_status, 2) << live.out << live.err;
  EXPECT_NE(live.out.find("is the baud rate right"), std::string::npos) << live.out;
  EXPECT_FALSE(std::ifstream(json).good());
}

TEST(LiveCliTest, AStreamThatStopsSendingIsAFaultAfterSilenceS) {
  LiveDeviceOptions options;
  options.silent_after_lines = 200;
  std::unique_ptr<LiveDevice> device = StartDevice(options);
  ASSERT_NE(device, nullptr);
  const std::string record = TempPath("board.log");
  const std::string json = TempPath("live.json");
  const CliRun live = RunLive("--silence_s=1 --port=" + device->address() + " --record=" + record +
                              " --json=" + json);
  EXPECT_EQ(live.exit_status, 1) << live.out << live.err;
  EXPECT_NE(live.out.find("nothing arrived from " + device->address() + " for 1 s"),
            std::string::npos)
      << live.out;
  EXPECT_FALSE(std::ifstream(json).good());
  EXPECT_EQ(Slurp(record), AsRecorded(device->SentBytes()));
}

TEST(LiveCliTest, CtrlCWithoutATerminalWritesTheOutputsAndExits4WhenAGateFails) {
  LiveDeviceOptions options;
  std::unique_ptr<LiveDevice> device = StartDevice(options);
  ASSERT_NE(device, nullptr);
  const std::string json = TempPath("live.json");
  const std::string out = TempPath("live_stdout.txt");
  // Eight seconds of turning cover about a third of the sphere: the coverage gate fails.
  const int status = RunShell(std::string(IRONFIT_BINARY) + " live --port=" + device->address() +
                              " --json=" + json + " >" + out + " 2>&1 </dev/null & pid=$!; " +
                              "sleep 8; kill -INT $pid; wait $pid");
  const std::string text = Slurp(out);
  EXPECT_EQ(status, 4) << text;
  EXPECT_NE(text.find("stopped by Ctrl-C"), std::string::npos) << text;
  EXPECT_NE(text.find("min_coverage"), std::string::npos) << text;
  EXPECT_FALSE(ReadJson(json).is_discarded());
}

// A tmux server of the test's own: its socket in the test process's temporary directory (not
// TempPath: a socket's path has at most 107 bytes).
class Tmux {
 public:
  Tmux() : socket_(testing::TempDir() + "tmux.sock") {}
  ~Tmux() { RunShell(Command("kill-server") + " 2>/dev/null"); }
  std::string Command(const std::string& arguments) const {
    return "tmux -S " + socket_ + " " + arguments;
  }
  std::string Capture() const {
    const std::string pane = TempPath("pane.txt");
    RunShell(Command("capture-pane -p -t live") + " >" + pane);
    return Slurp(pane);
  }
  // Captures until `text` is on the screen, up to timeout_s; the last capture.
  std::string WaitFor(const std::string& text, double timeout_s) const {
    std::string screen;
    for (double waited_s = 0; waited_s < timeout_s; waited_s += 0.2) {
      screen = Capture();
      if (screen.find(text) != std::string::npos) break;
      usleep(200000);
    }
    return screen;
  }

 private:
  std::string socket_;
};

TEST(LiveTerminalTest, TheViewRedrawsTheSphereAndGatesAndEnterAsksBeforeWriting) {
  if (!HaveCommand("tmux")) IRONFIT_SKIP_OR_FAIL_IN_CI("tmux is not installed");
  LiveDeviceOptions options;
  std::unique_ptr<LiveDevice> device = StartDevice(options);
  ASSERT_NE(device, nullptr);
  const std::string json = TempPath("live.json");
  const std::string status = TempPath("status.txt");
  Tmux tmux;
  ASSERT_EQ(
      RunShell(tmux.Command("new-session -d -s live -x 120 -y 60 \"" + std::string(IRONFIT_BINARY) +
                            " live --port=" + device->address() + " --json=" + json +
                            "; echo exit=\\$? >" + status + "; sleep 60\"")),
      0);
  // The whole screen: counts, the coverage map, the fit and its gates, the keys.
  const std::string first = tmux.WaitFor("max_rms_percent", 30);
  for (const char* part : {"ironfit live", "samples", "coverage", "z \\ lon°", "+Z", "-Z",
                           "missing", "fit       rms", "min_coverage", "Enter or Ctrl-C: stop"}) {
    EXPECT_NE(first.find(part), std::string::npos) << part << " not on\n" << first;
  }
  usleep(600000);  // Three refreshes later the counts have moved on.
  const std::string later = tmux.Capture();
  EXPECT_NE(first.substr(0, first.find("coverage")), later.substr(0, later.find("coverage")));
  // Enter while a gate fails: the failing gates, and a question before anything is written.
  RunShell(tmux.Command("send-keys -t live Enter"));
  const std::string asked = tmux.WaitFor("write the outputs anyway? [y/N]", 10);
  EXPECT_NE(asked.find("still failing:"), std::string::npos) << asked;
  EXPECT_FALSE(std::ifstream(json).good());
  RunShell(tmux.Command("send-keys -t live y Enter"));
  for (int waited = 0; waited < 50 && Slurp(status).empty(); ++waited) usleep(100000);
  EXPECT_EQ(Slurp(status), "exit=4\n") << tmux.Capture();
  EXPECT_FALSE(ReadJson(json).is_discarded());
}

TEST(LiveCliTest, FlagsThatCannotWorkAreRefusedBeforeAnyStream) {
  const CliRun none = RunIronfit("live");
  EXPECT_EQ(none.exit_status, 2);
  EXPECT_NE(none.err.find("--port=/dev/ttyACM0"), std::string::npos) << none.err;
  const CliRun two = RunIronfit("live --input=- --connect=127.0.0.1:1");
  EXPECT_EQ(two.exit_status, 2);
  const CliRun send = RunIronfit("live --input=- --send=motioncal");
  EXPECT_EQ(send.exit_status, 2);
  EXPECT_NE(send.err.find("--send needs a port"), std::string::npos) << send.err;
  const CliRun until = RunIronfit("live --input=- --until=minutes=3");
  EXPECT_EQ(until.exit_status, 2);
  EXPECT_NE(until.err.find("samples=N or seconds=N"), std::string::npos) << until.err;
  const CliRun missing = RunIronfit("live --port=/dev/no-such-board");
  EXPECT_EQ(missing.exit_status, 2) << missing.err;
  EXPECT_NE(missing.err.find("/dev/no-such-board"), std::string::npos) << missing.err;
}

}  // namespace
}  // namespace ironfit
