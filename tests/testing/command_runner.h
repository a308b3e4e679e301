#pragma once

// Running programs from tests, telling a crash from a refusal: a test that expects a program to
// refuse its input (exit 1 or 2) must fail when the program dies of SIGSEGV or SIGABRT instead.

#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace textile::testing {

struct CommandResult {
  int exit_code = -1;     // the exit status when the program exited normally, else -1
  // The signal that killed the program (SIGSEGV, SIGABRT, ...), or the one a launcher reports
  // killed its child: mpirun and sh exit with 128 + N then. 0: no crash.
  int signal = 0;
  bool timed_out = false;  // killed (with its process group) after CommandOptions::timeout_s
  std::string out;         // stdout (and stderr with merge_stderr)
  std::string err;         // stderr

  bool crashed() const { return signal != 0; }
  // "exit status 1", "killed by signal 11 (Segmentation fault)", "timed out (killed)".
  std::string Describe() const;
};

struct CommandOptions {
  bool merge_stderr = false;  // stderr into `out`, interleaved as written
  double timeout_s = 300;
};

// Runs argv[0] (looked up in PATH) with the arguments, no shell, capturing stdout and stderr. The
// program runs in its own process group, so a timeout also kills what it started (MPI ranks).
CommandResult RunCommand(const std::vector<std::string>& argv, const CommandOptions& options = {});

// One command line through /bin/sh (quoting, redirections), exec'd by the shell so the status is
// the program's own.
CommandResult RunShellCommand(const std::string& command_line, const CommandOptions& options = {});

// gtest predicates. ExitedWith passes only for a normal exit with `code`; ExitedWithFailure for
// any normal non-zero exit (a refusal), never for a crash or a timeout. Failure messages say what
// happened instead and end with the program's stderr.
::testing::AssertionResult ExitedWith(const CommandResult& result, int code);
::testing::AssertionResult ExitedWithFailure(const CommandResult& result);

}  // namespace textile::testing
