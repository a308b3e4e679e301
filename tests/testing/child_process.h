#pragma once

#include <chrono>
#include <string>
#include <vector>

#include <sys/types.h>

namespace textile::testing {

// A program a test starts and talks to while it runs (a server): stdout read line by line (the
// `listening on HOST:PORT` line), stderr collected in a file, signals sent (SIGTERM drain) and the
// exit status checked. The destructor kills and reaps a child still running. For programs run to
// the end use command_runner.h.
class ChildProcess {
 public:
  // argv[0] is the program's path; `environment` entries (NAME=VALUE) are added to the test's.
  explicit ChildProcess(const std::vector<std::string>& argv,
                        const std::vector<std::string>& environment = {});
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  // The next line of stdout without the newline; throws std::runtime_error on timeout or EOF.
  std::string ReadLine(std::chrono::milliseconds timeout);
  // Everything left on stdout until the child closes it.
  std::string ReadAll();
  void Signal(int signal);
  // The exit status, or 128 + the signal that killed it (as a shell reports), after waiting.
  int Wait();
  std::string Stderr() const;
  pid_t pid() const { return pid_; }

 private:
  pid_t pid_ = -1;
  int stdout_fd_ = -1;
  std::string buffer_;
  std::string stderr_path_;
  bool reaped_ = false;
  int status_ = 0;
};

}  // namespace textile::testing
