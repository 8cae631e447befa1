#include "service/serve.h"

#include <glog/logging.h>
#include <pthread.h>
#include <signal.h>
#include <sys/socket.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <ctime>
#include <iostream>
#include <memory>
#include <mutex>
#include <thread>

#include "service/calibration_store.h"

// Last: see calibration_service.h.
#include <httplib.h>

namespace ironfit {
namespace {

// --retention_days: deletes what is older, once at start and then every hour, on a thread of
// its own, until destroyed. Each pass is one transaction, during which POSTs wait.
class Retention {
 public:
  Retention(CalibrationStore* store, int days) : store_(store), days_(days) {
    if (days_ <= 0) return;
    PruneOnce();
    thread_ = std::thread([this] {
      std::unique_lock<std::mutex> lock(mutex_);
      while (!stop_.load()) {
        wake_.wait_for(lock, std::chrono::hours(1), [this] { return stop_.load(); });
        if (!stop_.load()) PruneOnce();
      }
    });
  }
  ~Retention() {
    if (!thread_.joinable()) return;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    thread_.join();
  }

 private:
  void PruneOnce() {
    const int64_t day_ms = 24ll * 3600 * 1000;
    const std::string before =
        CalibrationStore::FormatTime(CalibrationStore::NowMs() - days_ * day_ms);
    int64_t calibrations = 0, attempts = 0;
    const Status status = store_->Prune(before, &calibrations, &attempts);
    if (!status.ok()) {
      LOG(ERROR) << "retention: " << status.message();
      return;
    }
    LOG(INFO) << "retention: deleted " << calibrations << " calibrations and " << attempts
              << " attempts created before " << before << " (--retention_days=" << days_ << ")";
  }

  CalibrationStore* store_;
  const int64_t days_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace

Status ServeOptions::Check() const {
  if (port < 0 || port > 65535) return Status::BadInput("--port must be 0 to 65535");
  if (bind.empty()) return Status::BadInput("--bind needs an address (127.0.0.1, 0.0.0.0, ...)");
  if (db.empty()) return Status::BadInput("--db needs a database file");
  if (min_free_mb < 0 || min_free_mb > (int64_t{1} << 40)) {
    return Status::BadInput("--min_free_mb must be 0 or more (megabytes)");
  }
  if (retention_days < 0 || retention_days > 365000) {
    return Status::BadInput("--retention_days must be 0 (keep everything) to 365000");
  }
  Status front_status = front.Check();
  if (!front_status.ok()) return front_status;
  if (front.max_connections < service.fit_threads) {
    return Status::BadInput("--max_connections must be at least --threads");
  }
  return service.Check();
}

Status Serve(const ServeOptions& options) {
  Status status = options.Check();
  if (!status.ok()) return status;

  // SIGTERM and SIGINT are taken by one thread with sigwait, not by a handler: stopping the
  // server takes locks and a handler may take none. Blocked here, before any thread starts, so
  // every thread inherits the mask and no other thread is interrupted.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGTERM);
  sigaddset(&stop_signals, SIGINT);
  sigset_t previous_mask;
  pthread_sigmask(SIG_BLOCK, &stop_signals, &previous_mask);
  // A client that hangs up mid-answer must not end the process.
  signal(SIGPIPE, SIG_IGN);
  // The same zone, named: glog's every line calls mktime, and with TZ unset glibc's tzset stats
  // /etc/localtime each time to see whether it changed (one system call per request). Before
  // any thread starts: setenv is not thread-safe.
  setenv("TZ", ":/etc/localtime", /*overwrite=*/0);

  std::unique_ptr<CalibrationStore> store;
  status = CalibrationStore::Open(options.db, &store);
  if (!status.ok()) {
    pthread_sigmask(SIG_SETMASK, &previous_mask, nullptr);
    return status;
  }
  store->set_min_free_bytes(options.min_free_mb << 20);
  std::unique_ptr<Retention> retention(new Retention(store.get(), options.retention_days));
  CalibrationService service(store.get(), options.service);
  FrontOptions front_options = options.front;
  front_options.io_timeout_s = options.service.request_timeout_s;
  HttpFront front(front_options, [&service](int status, double seconds, const std::string& remote) {
    service.LogFrontAnswer(status, seconds, remote);
  });
  service.Install(front.server());
  service.metrics().set_open_connections([&front] { return front.open_connections(); });
  // What the Keep-Alive header of an answer tells a client; the front holds to it.
  front.server()->set_keep_alive_max_count(
      static_cast<std::size_t>(front_options.max_requests_per_connection));
  front.server()->set_keep_alive_timeout(static_cast<time_t>(front_options.keep_alive_s));

  const int port = front.Listen(options.bind, options.port);
  if (port < 0) {
    pthread_sigmask(SIG_SETMASK, &previous_mask, nullptr);
    return Status::BadInput("cannot listen on " + options.bind + ":" +
                            std::to_string(options.port) +
                            " (address in use, or not an address of this host)");
  }
  std::cout << "ironfit serve: listening on http://" << options.bind << ":" << port << " (db "
            << store->path() << ", schema " << store->schema_version() << ", "
            << options.service.fit_threads << " fit threads)" << std::endl;
  LOG(INFO) << "listening on " << options.bind << ":" << port << ", db " << store->path();

  std::atomic<bool> serving_done{false};
  std::thread signal_waiter([&] {
    const timespec tick = {0, 50 * 1000 * 1000};
    bool stopping = false;
    while (!serving_done.load()) {
      const int signal_number = sigtimedwait(&stop_signals, nullptr, &tick);
      if (signal_number != SIGTERM && signal_number != SIGINT) continue;
      if (!stopping) {
        LOG(INFO) << "signal " << signal_number << ": finishing the requests in flight";
        std::cout << "ironfit serve: stopping (signal " << signal_number
                  << "; a second one stops at once)" << std::endl;
        stopping = true;
        // Safe before Run has begun too: the loop looks at the flag first.
        front.Stop();
        continue;
      }
      // Asked twice: do not wait for slow clients. Every calibration already answered is
      // committed to the log on disk; the requests still in flight get no answer.
      LOG(WARNING) << "signal " << signal_number << " again: stopping now";
      std::cout << "ironfit serve: stopped at once (signal " << signal_number << ")" << std::endl;
      std::_Exit(128 + signal_number);
    }
  });
  front.Run();
  serving_done = true;
  signal_waiter.join();
  // Run returns once the handler threads have joined: nothing is in flight now.
  int64_t count = 0;
  store->Count(&count).ok();
  retention.reset();
  store.reset();
  // A signal that came after the stop began is still pending: take it, or restoring the mask
  // would deliver it and end the process with its status after a clean stop.
  const timespec no_wait = {0, 0};
  while (sigtimedwait(&stop_signals, nullptr, &no_wait) > 0) {
  }
  pthread_sigmask(SIG_SETMASK, &previous_mask, nullptr);
  std::cout << "ironfit serve: stopped; " << count << " calibrations in " << options.db
            << std::endl;
  return Status::Ok();
}

}  // namespace ironfit
