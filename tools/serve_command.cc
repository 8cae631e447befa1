#include "tools/serve_command.h"

#include <gflags/gflags.h>
#include <glog/logging.h>

#include <thread>

#include "service/serve.h"
#include "tools/command_line.h"
#include "tools/fit_command.h"

DEFINE_string(bind, "127.0.0.1", "serve: address to listen on (loopback unless told otherwise)");
DEFINE_int32(port, 8080, "serve: TCP port (0: any free port, printed on stdout)");
DEFINE_string(db, "ironfit.db", "serve: the SQLite database of calibrations (made if missing)");
DEFINE_int32(threads, 0, "serve: calibrations computed at once (0: one per core)");
DEFINE_int32(max_connections, 64, "serve: connections served at once");
DEFINE_uint64(max_body_bytes, 16u << 20, "serve: largest request body (413 beyond)");
DEFINE_uint64(max_samples, 500000, "serve: most samples in one request (413 beyond)");
DEFINE_double(request_timeout_s, 30, "serve: socket read/write and fit-queue time limit");

namespace ironfit {

const char* ServeUsage() {
  return "  --bind=127.0.0.1     address to listen on (loopback by default)\n"
         "  --port=8080          TCP port (0: any free port, printed on stdout)\n"
         "  --db=ironfit.db      SQLite database of calibrations (WAL; made if missing)\n"
         "  --threads=N          calibrations computed at once (default: one per core)\n"
         "  --max_connections=64 --max_body_bytes=16777216 --max_samples=500000\n"
         "  --request_timeout_s=30  limits (413 beyond the body and sample limits)\n"
         "  the quality gates of fit apply to every request (a failing one: verdict fail)\n"
         "  routes: POST /v1/calibrations?device=SERIAL&<fit flags>  (body: samples CSV)\n"
         "          GET /v1/devices/SERIAL/calibration[s], /v1/calibrations/ID[?format=header]\n"
         "          GET /healthz, /metrics; the access log goes to stderr (glog)\n";
}

int RunServeCommand(const std::vector<std::string>& arguments) {
  if (!arguments.empty()) {
    return ReportFailure(Status::BadInput("serve takes no files (the samples come in requests)"));
  }
  // The access log is the point of a service's stderr: INFO lines on, unless asked otherwise.
  if (gflags::GetCommandLineFlagInfoOrDie("minloglevel").is_default) {
    FLAGS_minloglevel = google::GLOG_INFO;
  }
  ServeOptions options;
  options.bind = FLAGS_bind;
  options.port = FLAGS_port;
  options.db = FLAGS_db;
  const unsigned cores = std::thread::hardware_concurrency();
  options.service.fit_threads = FLAGS_threads > 0 ? FLAGS_threads : (cores > 0 ? cores : 1);
  if (FLAGS_threads < 0) return ReportFailure(Status::BadInput("--threads must be 0 or more"));
  options.service.max_connections = FLAGS_max_connections;
  options.service.max_body_bytes = FLAGS_max_body_bytes;
  options.service.max_samples = FLAGS_max_samples;
  options.service.request_timeout_s = FLAGS_request_timeout_s;
  Status status = GatesFromFlags(&options.service.gates);
  if (!status.ok()) return ReportFailure(status);
  status = Serve(options);
  if (!status.ok()) return ReportFailure(status);
  return 0;
}

}  // namespace ironfit
