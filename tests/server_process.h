// `ironfit serve` as a child process for the service tests: started on a free loopback port
// (--port=0; the port is read from its first line on stdout), its access log in a file, and
// stopped by SIGTERM or killed by SIGKILL.
#ifndef IRONFIT_TESTS_SERVER_PROCESS_H_
#define IRONFIT_TESTS_SERVER_PROCESS_H_

#include <string>
#include <vector>

namespace ironfit {

class ServerProcess {
 public:
  ServerProcess() = default;
  ServerProcess(const ServerProcess&) = delete;
  ServerProcess& operator=(const ServerProcess&) = delete;
  // Kills the server if it still runs.
  ~ServerProcess();

  // Starts `ironfit serve --port=0 --db=DB FLAGS...`; false (with *error) when it does not say
  // it listens within 20 s.
  bool Start(const std::string& db, const std::vector<std::string>& flags, const std::string& log,
             std::string* error);
  int port() const { return port_; }
  int pid() const { return pid_; }  // -1 once it has stopped.
  bool running() const { return pid_ > 0; }

  // SIGTERM, then wait (at most timeout_s); the exit status, or -1 when it did not exit by
  // itself in time or died of a signal.
  int Stop(double timeout_s = 30.0);
  // Sends `signal` and returns at once.
  void Signal(int signal);
  // Waits for the server to exit by itself (at most timeout_s, then kills it): its exit status,
  // or -1 when it had to be killed or died of a signal.
  int Wait(double timeout_s);
  // SIGKILL and reap.
  void Kill();
  // What the server printed on stdout after the line that gave its port.
  std::string RestOfStdout();

 private:
  int pid_ = -1;
  int stdout_fd_ = -1;
  int port_ = 0;
  std::string stdout_text_;
};

}  // namespace ironfit

#endif  // IRONFIT_TESTS_SERVER_PROCESS_H_
