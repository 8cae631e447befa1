// `ironfit serve`: the calibration service (service/serve.h) with its flags.
#include <gflags/gflags.h>
#include <glog/logging.h>

#include <cerrno>
#include <cstdlib>

#include "common/outcome.h"
#include "common/parallel_for.h"
#include "service/serve.h"
#include "tools/command_line.h"
#include "tools/commands.h"
#include "tools/sensor_flags.h"

DEFINE_string(bind, "127.0.0.1", "serve: address to listen on (loopback unless told otherwise)");
// One flag, two commands: the port each talks through (a TCP port for serve, a serial device
// for live, as MotionCal and the Arduino IDE call it).
DEFINE_string(port, "",
              "serve: TCP port (default 8080; 0: any free port, printed on stdout); live: the "
              "serial device the board is on, e.g. /dev/ttyACM0");
DEFINE_string(db, "ironfit.db",
              "serve: the SQLite database of calibrations (made if missing), or a PostgreSQL "
              "URI, postgresql://user@host:port/db, for many replicas on one database");
DEFINE_int32(max_connections, 1024,
             "serve: connections open at once, idle ones included (503 with Retry-After beyond)");
DEFINE_double(head_timeout_s, 10,
              "serve: time from connecting (or a kept-alive request's first byte) to the end of "
              "the request line and headers (408 beyond)");
DEFINE_int32(max_header_count, 100, "serve: most header lines in a request (431 beyond)");
DEFINE_uint64(max_header_bytes, 32u << 10,
              "serve: largest request line and headers together (431 beyond)");
DEFINE_double(keep_alive_s, 5, "serve: an idle kept-alive connection is closed after this long");
DEFINE_uint64(max_body_bytes, 16u << 20, "serve: largest request body (413 beyond)");
DEFINE_uint64(max_samples, 500000, "serve: most samples in one request (413 beyond)");
DEFINE_int64(min_free_mb, 64, "serve: /healthz is 503 with less free space beside --db");
DEFINE_int32(retention_days, 0,
             "serve: delete calibrations and attempts older than this many days, at start and "
             "hourly (0: keep everything)");
DEFINE_bool(store_failed_samples, false,
            "serve: also store the samples of a refused POST (400, 422) with its attempt");
DEFINE_double(request_timeout_s, 30,
              "serve: time limit for a request body, each socket write, and the fit queue");

namespace ironfit {

namespace {

// --port for serve: empty is 8080, else a whole number 0..65535.
Status ParseServePort(const std::string& text, int* port) {
  if (text.empty()) {
    *port = 8080;
    return Status::Ok();
  }
  char* end = nullptr;
  errno = 0;
  const long value = std::strtol(text.c_str(), &end, 10);
  if (errno != 0 || end == text.c_str() || *end != '\0' || value < 0 || value > 65535) {
    return Status::BadInput("--port=" + text +
                            ": serve needs a TCP port, 0 to 65535 (0: any free port)");
  }
  *port = static_cast<int>(value);
  return Status::Ok();
}

}  // namespace

int RunServeCommand(const std::vector<std::string>& arguments) {
  if (!arguments.empty()) {
    return ReportFailure(Status::BadInput("serve takes no files (the samples come in requests)"));
  }
  // The access log is the point of a service's stderr: INFO lines on, unless asked otherwise.
  if (!FlagGiven("minloglevel")) FLAGS_minloglevel = google::GLOG_INFO;
  ServeOptions options;
  options.bind = FLAGS_bind;
  Status status = ParseServePort(FLAGS_port, &options.port);
  if (!status.ok()) return ReportFailure(status);
  options.db = FLAGS_db;
  options.min_free_mb = FLAGS_min_free_mb;
  options.retention_days = FLAGS_retention_days;
  options.service.store_failed_samples = FLAGS_store_failed_samples;
  // --threads fits side by side, each on one thread: requests are small, and one core per fit
  // keeps a slow request from slowing the others.
  options.service.fit_threads = ParallelThreads();
  SetParallelThreads(1);
  options.front.max_connections = FLAGS_max_connections;
  options.front.head_timeout_s = FLAGS_head_timeout_s;
  options.front.max_header_count = FLAGS_max_header_count;
  options.front.max_header_bytes = FLAGS_max_header_bytes;
  options.front.keep_alive_s = FLAGS_keep_alive_s;
  options.service.max_body_bytes = FLAGS_max_body_bytes;
  options.service.max_samples = FLAGS_max_samples;
  options.service.request_timeout_s = FLAGS_request_timeout_s;
  status = GatesFromFlags(&options.service.gates);
  if (status.ok()) status = Serve(options);
  if (!status.ok()) return ReportFailure(status);
  return ExitStatus(Outcome::kCalibrated);
}

}  // namespace ironfit
