#include "tests/testing/command_runner.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>

namespace textile::testing {
namespace {

// Launchers (mpirun, sh) report a child killed by signal N as exit status 128 + N.
constexpr int kSignalExitBase = 128;

std::string Tail(const std::string& text, size_t max_chars = 4000) {
  return text.size() <= max_chars ? text : "..." + text.substr(text.size() - max_chars);
}

}  // namespace

std::string CommandResult::Describe() const {
  if (timed_out) return "timed out (killed)";
  if (signal != 0) {
    std::string text = "killed by signal " + std::to_string(signal) + " (" + strsignal(signal) + ")";
    if (exit_code >= 0) text += ", reported by the launcher as exit status " + std::to_string(exit_code);
    return text;
  }
  return "exit status " + std::to_string(exit_code);
}

CommandResult RunCommand(const std::vector<std::string>& argv, const CommandOptions& options) {
  CommandResult result;
  int out_pipe[2], err_pipe[2];
  if (argv.empty() || pipe2(out_pipe, O_CLOEXEC) != 0 || pipe2(err_pipe, O_CLOEXEC) != 0) {
    result.err = "RunCommand: no program or no pipe";
    return result;
  }
  const pid_t pid = fork();
  if (pid == 0) {
    setpgid(0, 0);
    dup2(out_pipe[1], STDOUT_FILENO);
    dup2(options.merge_stderr ? out_pipe[1] : err_pipe[1], STDERR_FILENO);
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execvp(args[0], args.data());
    const std::string message = "cannot run " + argv[0] + ": " + std::strerror(errno) + "\n";
    [[maybe_unused]] const ssize_t n = write(STDERR_FILENO, message.data(), message.size());
    _exit(127);
  }
  close(out_pipe[1]);
  close(err_pipe[1]);
  if (pid < 0) {
    close(out_pipe[0]);
    close(err_pipe[0]);
    result.err = "RunCommand: fork failed";
    return result;
  }
  setpgid(pid, pid);  // also from here: no race with the child's own call
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::milliseconds(static_cast<int64_t>(options.timeout_s * 1000));
  pollfd fds[2] = {{out_pipe[0], POLLIN, 0}, {err_pipe[0], POLLIN, 0}};
  std::string* sinks[2] = {&result.out, &result.err};
  int open_fds = 2;
  char buffer[65536];
  while (open_fds > 0) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                          deadline - std::chrono::steady_clock::now()).count();
    if (left <= 0) {
      kill(-pid, SIGKILL);
      result.timed_out = true;
      break;
    }
    const int ready = poll(fds, 2, static_cast<int>(std::min<int64_t>(left, 1000)));
    if (ready < 0 && errno != EINTR) break;
    for (int i = 0; i < 2; ++i) {
      if (fds[i].fd < 0 || !(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      const ssize_t n = read(fds[i].fd, buffer, sizeof buffer);
      if (n > 0) {
        sinks[i]->append(buffer, static_cast<size_t>(n));
      } else if (n == 0 || errno != EINTR) {
        close(fds[i].fd);
        fds[i].fd = -1;
        --open_fds;
      }
    }
  }
  for (const pollfd& fd : fds)
    if (fd.fd >= 0) close(fd.fd);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFEXITED(status)) {
    result.exit_code = WEXITSTATUS(status);
    if (result.exit_code > kSignalExitBase && result.exit_code < kSignalExitBase + NSIG)
      result.signal = result.exit_code - kSignalExitBase;
  } else if (WIFSIGNALED(status) && !result.timed_out) {
    result.signal = WTERMSIG(status);
  }
  return result;
}

CommandResult RunShellCommand(const std::string& command_line, const CommandOptions& options) {
  return RunCommand({"/bin/sh", "-c", "exec " + command_line}, options);
}

::testing::AssertionResult ExitedWith(const CommandResult& result, int code) {
  if (!result.timed_out && !result.crashed() && result.exit_code == code)
    return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "expected exit status " << code << ", got "
                                       << result.Describe() << "\nstderr:\n" << Tail(result.err)
                                       << "\nstdout:\n" << Tail(result.out);
}

::testing::AssertionResult ExitedWithFailure(const CommandResult& result) {
  if (!result.timed_out && !result.crashed() && result.exit_code > 0)
    return ::testing::AssertionSuccess() << result.Describe();
  return ::testing::AssertionFailure() << "expected a refusal (non-zero exit status), got "
                                       << result.Describe() << "\nstderr:\n" << Tail(result.err)
                                       << "\nstdout:\n" << Tail(result.out);
}

}  // namespace textile::testing
