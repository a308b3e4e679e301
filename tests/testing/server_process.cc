#include "tests/testing/server_process.h"

#include "tests/testing/read_file.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace textile::testing {
namespace {

using Clock = std::chrono::steady_clock;

int WaitStatus(int status) {
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return -1;
}

}  // namespace

ServerProcess::ServerProcess(const std::vector<std::string>& argv, double timeout_s) {
  std::string tmpl = (std::filesystem::temp_directory_path() / "textile_server_stderr_XXXXXX").string();
  const int err_fd = mkstemp(tmpl.data());
  err_path_ = tmpl;
  int out_pipe[2];
  if (argv.empty() || err_fd < 0 || pipe2(out_pipe, O_CLOEXEC) != 0)
    throw std::runtime_error("ServerProcess: no program, stderr file or pipe");
  pid_ = fork();
  if (pid_ == 0) {
    setpgid(0, 0);
    dup2(out_pipe[1], STDOUT_FILENO);
    dup2(err_fd, STDERR_FILENO);
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execvp(args[0], args.data());
    _exit(127);
  }
  close(out_pipe[1]);
  close(err_fd);
  setpgid(pid_, pid_);
  out_fd_ = out_pipe[0];
  const auto deadline = Clock::now() + std::chrono::milliseconds(int64_t(timeout_s * 1000));
  std::string buffer;
  for (;;) {
    const auto newline = buffer.find('\n');
    if (newline != std::string::npos) {
      const std::string line = buffer.substr(0, newline);
      buffer.erase(0, newline + 1);
      const std::string prefix = "listening on ";
      if (line.rfind(prefix, 0) == 0) {
        address_ = line.substr(prefix.size());
        out_ = buffer;
        return;
      }
      continue;
    }
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
    pollfd fd{out_fd_, POLLIN, 0};
    const int ready = left > 0 ? poll(&fd, 1, int(std::min<int64_t>(left, 1000))) : 0;
    if (left <= 0) break;
    if (ready < 0 && errno != EINTR) break;
    if (ready <= 0) continue;
    char chunk[4096];
    const ssize_t n = read(out_fd_, chunk, sizeof(chunk));
    if (n <= 0) break;  // the server exited
    buffer.append(chunk, size_t(n));
  }
  const std::string err = Stderr();
  kill(-pid_, SIGKILL);
  int status = 0;
  waitpid(pid_, &status, 0);
  pid_ = -1;
  throw std::runtime_error("server " + argv[0] + " did not print 'listening on': " + err);
}

ServerProcess::~ServerProcess() {
  if (pid_ > 0) {
    kill(-pid_, SIGKILL);
    int status = 0;
    waitpid(pid_, &status, 0);
  }
  if (out_fd_ >= 0) close(out_fd_);
  std::error_code ec;
  std::filesystem::remove(err_path_, ec);
}

pid_t ServerProcess::ChildWithEnvironment(const std::string& name, const std::string& value) const {
  std::ifstream children("/proc/" + std::to_string(pid_) + "/task/" + std::to_string(pid_) +
                         "/children");
  const std::string wanted = name + "=" + value;
  for (pid_t child; children >> child;) {
    std::ifstream environ("/proc/" + std::to_string(child) + "/environ", std::ios::binary);
    for (std::string entry; std::getline(environ, entry, '\0');)
      if (entry == wanted) return child;
  }
  return -1;
}

int ServerProcess::TerminateChild(pid_t child, double timeout_s) {
  if (pid_ <= 0 || child <= 0) return -1;
  kill(child, SIGTERM);
  return Terminate(timeout_s, /*signal=*/false);
}

int ServerProcess::Terminate(double timeout_s, bool signal) {
  if (pid_ <= 0) return -1;
  if (signal) kill(pid_, SIGTERM);
  const auto deadline = Clock::now() + std::chrono::milliseconds(int64_t(timeout_s * 1000));
  for (;;) {
    int status = 0;
    const pid_t done = waitpid(pid_, &status, WNOHANG);
    if (done == pid_) {
      pid_ = -1;
      return WaitStatus(status);
    }
    if (Clock::now() > deadline) {
      kill(-pid_, SIGKILL);
      waitpid(pid_, &status, 0);
      pid_ = -1;
      return -1;
    }
    usleep(20000);
  }
}

std::string ServerProcess::Stdout() {
  if (out_fd_ >= 0) {
    const int flags = fcntl(out_fd_, F_GETFL);
    fcntl(out_fd_, F_SETFL, flags | O_NONBLOCK);
    char chunk[4096];
    for (ssize_t n; (n = read(out_fd_, chunk, sizeof(chunk))) > 0;) out_.append(chunk, size_t(n));
  }
  return out_;
}

std::string ServerProcess::Stderr() const { return ReadFile(err_path_); }

}  // namespace textile::testing
