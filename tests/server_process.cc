#include "tests/server_process.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <thread>

namespace ironfit {

ServerProcess::~ServerProcess() {
  if (pid_ > 0) Kill();
  if (stdout_fd_ >= 0) close(stdout_fd_);
}

bool ServerProcess::Start(const std::string& db, const std::vector<std::string>& flags,
                          const std::string& log, std::string* error) {
  int pipe_fds[2];
  if (pipe(pipe_fds) != 0) {
    *error = "pipe failed";
    return false;
  }
  std::vector<std::string> arguments = {IRONFIT_BINARY, "serve", "--port=0", "--db=" + db};
  arguments.insert(arguments.end(), flags.begin(), flags.end());
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(pipe_fds[1], STDOUT_FILENO);
    const int log_fd = open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (log_fd >= 0) dup2(log_fd, STDERR_FILENO);
    const int null_fd = open("/dev/null", O_RDONLY);
    if (null_fd >= 0) dup2(null_fd, STDIN_FILENO);
    close(pipe_fds[0]);
    std::vector<char*> argv;
    for (std::string& argument : arguments) argv.push_back(argument.data());
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  close(pipe_fds[1]);
  if (pid < 0) {
    close(pipe_fds[0]);
    *error = "fork failed";
    return false;
  }
  pid_ = pid;
  stdout_fd_ = pipe_fds[0];
  stdout_text_.clear();
  // The first line: "ironfit serve: listening on http://127.0.0.1:PORT (...)".
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (stdout_text_.find('\n') == std::string::npos) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    pollfd wait = {stdout_fd_, POLLIN, 0};
    if (left.count() <= 0 || poll(&wait, 1, static_cast<int>(left.count())) <= 0) {
      *error = "the server did not say it listens within 20 s; stdout: " + stdout_text_;
      return false;
    }
    char buffer[512];
    const ssize_t got = read(stdout_fd_, buffer, sizeof(buffer));
    if (got <= 0) {
      *error = "the server ended before it listened; stdout: " + stdout_text_;
      return false;
    }
    stdout_text_.append(buffer, static_cast<std::size_t>(got));
  }
  const std::string marker = "http://127.0.0.1:";
  const std::size_t at = stdout_text_.find(marker);
  if (at == std::string::npos) {
    *error = "no port in: " + stdout_text_;
    return false;
  }
  port_ = std::atoi(stdout_text_.c_str() + at + marker.size());
  stdout_text_.erase(0, stdout_text_.find('\n') + 1);
  return port_ > 0;
}

int ServerProcess::Stop(double timeout_s) {
  if (pid_ <= 0) return -1;
  Signal(SIGTERM);
  return Wait(timeout_s);
}

void ServerProcess::Signal(int signal) {
  if (pid_ > 0) kill(pid_, signal);
}

int ServerProcess::Wait(double timeout_s) {
  if (pid_ <= 0) return -1;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  int status = 0;
  while (waitpid(pid_, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      Kill();
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  pid_ = -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

void ServerProcess::Kill() {
  if (pid_ <= 0) return;
  kill(pid_, SIGKILL);
  int status = 0;
  waitpid(pid_, &status, 0);
  pid_ = -1;
}

std::string ServerProcess::RestOfStdout() {
  if (stdout_fd_ < 0) return stdout_text_;
  char buffer[4096];
  for (;;) {
    pollfd wait = {stdout_fd_, POLLIN, 0};
    if (poll(&wait, 1, 0) <= 0) break;
    const ssize_t got = read(stdout_fd_, buffer, sizeof(buffer));
    if (got <= 0) break;
    stdout_text_.append(buffer, static_cast<std::size_t>(got));
  }
  return stdout_text_;
}

}  // namespace ironfit
