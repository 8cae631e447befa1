// Runs the calibration service until SIGTERM or SIGINT: opens the database, binds, serves, and
// on the signal stops accepting, closes every connection that is idle or still sending its
// request head (or a small body the front reads itself), lets every request in flight finish (each
// stored calibration is committed before its 201), and closes the database.
#ifndef IRONFIT_SERVICE_SERVE_H_
#define IRONFIT_SERVICE_SERVE_H_

#include <cstdint>
#include <string>

#include "common/status.h"
#include "service/calibration_service.h"
#include "service/http_front.h"

namespace ironfit {

struct ServeOptions {
  std::string bind = "127.0.0.1";  // Loopback: a station on another host needs --bind.
  int port = 8080;                 // 0: any free port (printed on stdout).
  std::string db = "ironfit.db";
  // /healthz answers 503 "disk_full" below this much free space beside the database.
  int64_t min_free_mb = 64;
  // Calibrations and attempts older than this many days are deleted at start and then every
  // hour; 0 keeps everything.
  int retention_days = 0;
  ServiceOptions service;
  FrontOptions front;  // Connections, request heads, keep-alive (service/http_front.h).

  Status Check() const;
};

// Returns when the service has stopped: Ok after a signal, BadInput when it cannot start (the
// database cannot be opened, the address cannot be bound). Prints one line on stdout once it
// listens: "ironfit serve: listening on http://HOST:PORT ...".
Status Serve(const ServeOptions& options);

}  // namespace ironfit

#endif  // IRONFIT_SERVICE_SERVE_H_
