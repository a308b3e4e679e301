#pragma once

#include <sys/types.h>

#include <filesystem>
#include <string>
#include <vector>

namespace textile::testing {

// A server a test starts for real and stops: runs argv in its own process group, stdout piped
// and read until the line "listening on HOST:PORT" (so --listen 127.0.0.1:0 works), stderr to a
// file. The destructor kills what is still running.
class ServerProcess {
 public:
  // Throws std::runtime_error with the server's stderr when it exits or stays silent past
  // timeout_s before printing the line.
  explicit ServerProcess(const std::vector<std::string>& argv, double timeout_s = 120);
  ~ServerProcess();
  ServerProcess(const ServerProcess&) = delete;
  ServerProcess& operator=(const ServerProcess&) = delete;

  const std::string& address() const { return address_; }  // HOST:PORT as printed
  pid_t pid() const { return pid_; }
  // SIGTERM to the process (mpirun forwards it to its ranks), then waits: the exit status, or
  // 128 + N when killed by signal N, or -1 after timeout_s (then SIGKILL to the group).
  int Terminate(double timeout_s = 60, bool signal = true);
  // The process's child whose environment has NAME=VALUE (mpirun's rank 0:
  // OMPI_COMM_WORLD_RANK=0), or -1.
  pid_t ChildWithEnvironment(const std::string& name, const std::string& value) const;
  // SIGTERM to that child instead (mpirun reports 1 whenever it is signalled itself), then waits
  // for the process as Terminate does.
  int TerminateChild(pid_t child, double timeout_s = 60);
  // Everything the server wrote to stdout after the listening line, and to stderr so far.
  std::string Stdout();
  std::string Stderr() const;

 private:
  pid_t pid_ = -1;
  int out_fd_ = -1;
  std::string address_;
  std::string out_;
  std::filesystem::path err_path_;
};

}  // namespace textile::testing
