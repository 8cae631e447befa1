// `ironfit live`: calibrate while the device turns. Reads a board's stream (a serial port, standard
// input or a FIFO, a TCP socket), shows the sphere filling and the gates, finishes by itself once
// every gate has held for --settle_s, and writes what `fit` writes; --send=motioncal sends the
// calibration back to the board as MotionCal does (report/motioncal_packet.h).
#include <gflags/gflags.h>
#include <glog/logging.h>
#include <unistd.h>

#include <cstdio>
#include <ctime>
#include <iostream>
#include <memory>
#include <string>

#include "common/atomic_file.h"
#include "common/outcome.h"
#include "pipeline/live_session.h"
#include "pipeline/run_outputs.h"
#include "report/firmware_header.h"
#include "report/motioncal_packet.h"
#include "report/text_report.h"
#include "report/verdict.h"
#include "service/live_http.h"
#include "tools/command_line.h"
#include "tools/commands.h"
#include "tools/fit_flags.h"
#include "tools/live_loop.h"
#include "tools/sensor_flags.h"

DECLARE_string(port);  // serve_command.cc: one flag, the port each command talks through.
DEFINE_int32(baud, 115200, "live: the serial port's baud rate");
DEFINE_string(input, "", "live: read the stream from this file or FIFO ('-': standard input)");
DEFINE_string(connect, "", "live: read the stream from a TCP server, HOST:PORT");
DEFINE_double(settle_s, 2.0, "live: finish once every gate has held this long");
DEFINE_string(until, "", "live: finish at samples=N (sample lines read) or seconds=N");
DEFINE_string(record, "", "live: write every line received here (a file `fit` reads)");
DEFINE_string(http, "", "live: serve the live page on HOST:PORT (e.g. 127.0.0.1:8090)");
DEFINE_string(send, "", "live: send the calibration to the board at the end: motioncal");
DEFINE_double(silence_s, 5.0, "live: a port or socket silent this long is a fault");

namespace ironfit {

namespace {

struct LiveCommandSettings {
  LiveOptions session;
  OutputTemplates outputs;
  LineSourceSpec source;
  LiveLoopOptions loop;
  bool send_motioncal = false;
};

// --until=samples=N | seconds=N.
Status ParseUntil(const std::string& text, LiveLoopOptions* loop) {
  if (text.empty()) return Status::Ok();
  const std::size_t equals = text.find('=');
  const std::string what = text.substr(0, equals);
  char* end = nullptr;
  const double value =
      equals == std::string::npos ? 0.0 : std::strtod(text.c_str() + equals + 1, &end);
  if (equals == std::string::npos || end == nullptr || *end != '\0' || !(value > 0.0) ||
      !(value < 1e12) || (what != "samples" && what != "seconds")) {
    return Status::BadInput("--until=" + text + ": give samples=N or seconds=N (N > 0)");
  }
  if (what == "samples") {
    loop->until_samples = static_cast<int64_t>(value);
  } else {
    loop->until_seconds = value;
  }
  return Status::Ok();
}

// Exactly one of --port, --input, --connect.
Status SourceFromFlags(LineSourceSpec* spec) {
  const int given = !FLAGS_port.empty() + !FLAGS_input.empty() + !FLAGS_connect.empty();
  if (given != 1) {
    return Status::BadInput(
        "live reads one stream: give --port=/dev/ttyACM0 (a serial port, with --baud), "
        "--input=- (standard input, a file or a FIFO) or --connect=HOST:PORT (TCP)");
  }
  if (!FLAGS_port.empty()) {
    spec->kind = LineSourceSpec::Kind::kSerial;
    spec->path = FLAGS_port;
    spec->baud = FLAGS_baud;
    return Status::Ok();
  }
  if (!FLAGS_input.empty()) {
    spec->kind = LineSourceSpec::Kind::kInput;
    spec->path = FLAGS_input;
    return Status::Ok();
  }
  spec->kind = LineSourceSpec::Kind::kTcp;
  return ParseHostPort(FLAGS_connect, &spec->host, &spec->port);
}

Status SettingsFromFlags(LiveCommandSettings* settings) {
  Status status = FitSettingsFromFlags(&settings->session.fit, &settings->outputs);
  if (status.ok() && settings->session.fit.csv.format == SamplesFormat::kUlog) {
    status = Status::BadInput(
        "live reads line streams (MotionCal's Raw: lines, CSV): a ULog is a "
        "file, give it to `ironfit fit`");
  }
  if (status.ok() && !settings->session.fit.csv.imu_column.empty()) {
    status = Status::BadInput("live calibrates one sensor: --imu_column is for `ironfit fit`");
  }
  if (status.ok() && settings->outputs.json == "-") {
    status = Status::BadInput("live shows its view on stdout: give --json a file");
  }
  // --spacing_ut is fit's flag too, where 0 (every sample) is its default; a live stream
  // repeats a resting device's reading at the sensor's rate, so live keeps 2 µT unless told.
  settings->session.spacing_ut = FlagGiven("spacing_ut") ? FLAGS_spacing_ut : 2.0;
  settings->session.settle_s = FLAGS_settle_s;
  if (status.ok()) status = settings->session.Check();
  if (status.ok()) status = SourceFromFlags(&settings->source);
  if (status.ok()) status = ParseUntil(FLAGS_until, &settings->loop);
  if (status.ok() && !(FLAGS_silence_s > 0.0)) {
    status = Status::BadInput("--silence_s must be above 0");
  }
  settings->loop.silence_s = FLAGS_silence_s;
  settings->send_motioncal = FLAGS_send == "motioncal";
  if (status.ok() && !FLAGS_send.empty() && !settings->send_motioncal) {
    status = Status::BadInput("--send=" + FLAGS_send + ": the only packet known is motioncal");
  }
  if (status.ok() && settings->send_motioncal &&
      settings->source.kind == LineSourceSpec::Kind::kInput) {
    status = Status::BadInput("--send needs a port or a socket to send to (--port, --connect)");
  }
  return status;
}

// Whether a --http host keeps the page on this machine.
bool IsLoopback(const std::string& host) {
  return host == "localhost" || host == "::1" || host.rfind("127.", 0) == 0;
}

// The host part of --http as a URL shows it ("[::1]" for an IPv6 address).
std::string LiveHttpHost(const std::string& http) { return http.substr(0, http.rfind(':')); }

// On a terminal, after Enter or Ctrl-C with a gate failing: whether to write anyway.
bool AskToWrite(std::ostream& out) {
  out << "write the outputs anyway? [y/N] " << std::flush;
  std::string answer;
  if (!std::getline(std::cin, answer)) return false;
  return !answer.empty() && (answer[0] == 'y' || answer[0] == 'Y');
}

// What the end says on the view's stream, and whether the outputs are written.
bool ShouldWrite(const LiveLoopResult& result, const CalibrationRun& run,
                 const LiveLoopOptions& loop, std::ostream& out) {
  if (result.end == LiveEnd::kFault || result.end == LiveEnd::kBadInput) return false;
  if (run.outcome == Outcome::kCalibrated) return true;
  if (result.end != LiveEnd::kUser || !loop.terminal || !loop.keyboard) return true;
  std::string failing;
  for (const ImuCalibration& imu : run.results) {
    if (!imu.fit_ok) failing += (failing.empty() ? "" : "; ") + std::string("no calibration");
    if (!imu.verdict) continue;
    for (const GateResult& gate : imu.verdict->gates) {
      if (!gate.passed) failing += (failing.empty() ? "" : "; ") + FormatFailedGate(gate);
    }
  }
  out << "ironfit live: still failing: " << failing << "\n";
  return AskToWrite(out);
}

// The calibration back to the board, when it was asked for and there is one that passes.
void SendCalibration(LineSource* source, const CalibrationRun& run, std::ostream& out) {
  // The board corrects its own Raw: values (0.1 µT a count): a calibration of another stream's
  // unit would be stored and applied in the wrong scale.
  if (run.input.format != "motioncal") {
    out << "ironfit live: nothing sent to the board: MotionCal's packet is for a stream of "
           "MotionCal's Raw: lines, in their unit\n";
    return;
  }
  if (run.results.size() != 1 || !run.results[0].fit_ok) {
    out << "ironfit live: nothing sent to the board: there is no calibration\n";
    return;
  }
  const std::string packet = MotionCalCalibrationPacket(run.results[0].fit.calibration);
  if (packet.empty()) {
    out << "ironfit live: nothing sent to the board: MotionCal's packet cannot carry this "
           "calibration (a value beyond a float's range)\n";
    return;
  }
  const Status sent = source->Write(packet);
  out << (sent.ok() ? "ironfit live: calibration sent to " + source->name() +
                          " (MotionCal's packet, 68 bytes)\n"
                    : "ironfit live: could not send the calibration: " + sent.message() + "\n");
}

// Cut lines are bad rows to `fit` too.
std::string FitFlagsForRecord(const LiveSession& session) {
  return session.counts().bad > 0 ? "--bad_rows=skip " : "";
}

int Finish(const LiveCommandSettings& settings, const LiveLoopResult& result, LineSource* source,
           const LiveSession& session, const std::string& record) {
  std::ostream& out = *settings.loop.view;
  out << "ironfit live: " << result.message << "\n";
  Outcome outcome = Outcome::kCalibrated;
  if (!FLAGS_record.empty()) {  // What was received, whatever came of it.
    const Status recorded = WriteFileAtomically(FLAGS_record, record);
    if (!recorded.ok()) return ReportFailure(recorded);
    out << "ironfit live: recorded " << session.counts().received << " lines to " << FLAGS_record
        << "\n";
  }
  if (result.end == LiveEnd::kBadInput) return ReportFailure(Status::BadInput(result.message));
  if (result.end == LiveEnd::kFault) {
    out << "ironfit live: no outputs written"
        << (FLAGS_record.empty() ? ""
                                 : "; `ironfit fit " + FitFlagsForRecord(session) + FLAGS_record +
                                       "` fits what arrived")
        << "\n";
    return result.message.find("baud") != std::string::npos ? ExitStatus(Outcome::kBadInput)
                                                            : ExitStatus(Outcome::kUnavailable);
  }
  CalibrationRun run;
  const Status status = session.Finish(&run);
  if (!status.ok()) return ReportFailure(status);
  outcome = run.outcome;
  out << FormatTextReport(run.source, run.chain, run.results, run.input) << std::flush;
  if (!ShouldWrite(result, run, settings.loop, out)) {
    out << "ironfit live: no outputs written\n";
    return ExitStatus(Worse(outcome, Outcome::kGateFailed));
  }
  OutputPaths paths;
  Status written = ResolveOutputPaths(
      settings.outputs, FLAGS_record.empty() ? "live" : FLAGS_record, "", false, &paths);
  if (written.ok()) {
    written = WriteRunOutputs(run, paths, FormatUtcDate(std::time(nullptr)), FLAGS_compass_index);
  }
  if (!written.ok()) return ReportFailure(written);
  if (settings.send_motioncal) SendCalibration(source, run, out);
  return ExitStatus(outcome);
}

}  // namespace

int RunLiveCommand(const std::vector<std::string>& arguments) {
  if (!arguments.empty()) {
    return ReportFailure(Status::BadInput(
        "live takes no files: the samples come from --port, --input or --connect (a recording "
        "is for `ironfit fit`)"));
  }
  LiveCommandSettings settings;
  Status status = SettingsFromFlags(&settings);
  std::unique_ptr<LiveHttpServer> http;
  if (status.ok() && !FLAGS_http.empty()) {
    std::string host;
    int port = 0;
    // Port 0: any free port (the address printed says which).
    status = ParseHostPort(FLAGS_http, &host, &port, "http", /*any_port=*/true);
    if (status.ok() && !IsLoopback(host)) {
      LOG(WARNING) << "the live page is open to the network on " << host
                   << ": anyone who reaches it sees the calibration (127.0.0.1 keeps it local)";
    }
    http = std::make_unique<LiveHttpServer>();
    if (status.ok()) status = http->Start(host, port);
  }
  std::unique_ptr<LineSource> source;
  if (status.ok()) status = LineSource::Open(settings.source, &source);
  if (!status.ok()) return ReportFailure(status);
  if (http) {
    std::cerr << "ironfit live: the live page is on http://" << LiveHttpHost(FLAGS_http) << ":"
              << http->port() << "/\n"
              << std::flush;
  }
  LiveSession session(settings.session, source->name());
  std::string record;
  settings.loop.view = &std::cout;
  settings.loop.terminal = isatty(STDOUT_FILENO);
  settings.loop.stream_is_input = settings.source.kind == LineSourceSpec::Kind::kInput;
  settings.loop.keyboard =
      isatty(STDIN_FILENO) && !(settings.loop.stream_is_input && FLAGS_input == "-");
  settings.loop.record = FLAGS_record.empty() ? nullptr : &record;
  settings.loop.http = http.get();
  InstallLiveInterrupt();
  const LiveLoopResult result = RunLiveLoop(source.get(), &session, settings.loop);
  const int exit_status = Finish(settings, result, source.get(), session, record);
  if (http) http->Stop();
  return exit_status;
}

}  // namespace ironfit
