// `ironfit serve`: the calibration service (service/serve.h) with its flags.
#include <gflags/gflags.h>
#include <glog/logging.h>

#include "common/outcome.h"
#include "common/parallel_for.h"
#include "service/serve.h"
#include "tools/command_line.h"
#include "tools/commands.h"
#include "tools/sensor_flags.h"

DEFINE_string(bind, "127.0.0.1", "serve: address to listen on (loopback unless told otherwise)");
DEFINE_int32(port, 8080, "serve: TCP port (0: any free port, printed on stdout)");
DEFINE_string(db, "ironfit.db", "serve: the SQLite database of calibrations (made if missing)");
DEFINE_int32(max_connections, 64, "serve: connections served at once");
DEFINE_uint64(max_body_bytes, 16u << 20, "serve: largest request body (413 beyond)");
DEFINE_uint64(max_samples, 500000, "serve: most samples in one request (413 beyond)");
DEFINE_double(request_timeout_s, 30, "serve: socket read/write and fit-queue time limit");

namespace ironfit {

int RunServeCommand(const std::vector<std::string>& arguments) {
  if (!arguments.empty()) {
    return ReportFailure(Status::BadInput("serve takes no files (the samples come in requests)"));
  }
  // The access log is the point of a service's stderr: INFO lines on, unless asked otherwise.
  if (!FlagGiven("minloglevel")) FLAGS_minloglevel = google::GLOG_INFO;
  ServeOptions options;
  options.bind = FLAGS_bind;
  options.port = FLAGS_port;
  options.db = FLAGS_db;
  // --threads fits side by side, each on one thread: requests are small, and one core per fit
  // keeps a slow request from slowing the others.
  options.service.fit_threads = ParallelThreads();
  SetParallelThreads(1);
  options.service.max_connections = FLAGS_max_connections;
  options.service.max_body_bytes = FLAGS_max_body_bytes;
  options.service.max_samples = FLAGS_max_samples;
  options.service.request_timeout_s = FLAGS_request_timeout_s;
  Status status = GatesFromFlags(&options.service.gates);
  if (status.ok()) status = Serve(options);
  if (!status.ok()) return ReportFailure(status);
  return ExitStatus(Outcome::kCalibrated);
}

}  // namespace ironfit
