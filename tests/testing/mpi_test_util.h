#pragma once

// Running real mpirun from tests: the launcher CMake found (MPIEXEC_EXECUTABLE) with the flags a
// root container and a 2-core machine need.

#include <cstdio>
#include <cstdlib>
#include <string>
#include <sys/wait.h>

namespace textile::index::testing {

inline std::string MpiRun(int ranks) {
  // Open MPI refuses root without these; --oversubscribe lets 8 ranks share 2 cores.
  setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
  setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
  return std::string(TEXTILE_MPIEXEC) + " -np " + std::to_string(ranks) +
         " --oversubscribe --mca btl self,vader ";
}

struct CommandResult {
  int exit_code = -1;
  std::string output;  // stdout
};

// Runs a shell command, capturing stdout (stderr goes to `stderr_file` when given).
inline CommandResult Run(const std::string& command, const std::string& stderr_file = "") {
  const std::string full =
      command + (stderr_file.empty() ? " 2>/dev/null" : " 2>" + stderr_file);
  CommandResult result;
  FILE* pipe = popen(full.c_str(), "r");
  if (!pipe) return result;
  char buffer[4096];
  size_t n;
  while ((n = fread(buffer, 1, sizeof(buffer), pipe)) > 0) result.output.append(buffer, n);
  const int status = pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

}  // namespace textile::index::testing
