#pragma once

// Running real mpirun from tests: the launcher CMake found (TEXTILE_MPIEXEC, a compile definition
// of the test) with the flags a root container and a 2-core machine need.

#include <cstdlib>
#include <string>
#include <vector>

namespace textile::testing {

// mpirun's argv for `ranks` ranks of `program` (argv[0] of the MPI program, then its arguments).
inline std::vector<std::string> MpiRun(int ranks, std::vector<std::string> program) {
  // Open MPI refuses root without these; --oversubscribe lets 8 ranks share 2 cores.
  setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
  setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
  std::vector<std::string> argv = {TEXTILE_MPIEXEC, "-np", std::to_string(ranks),
                                   "--oversubscribe", "--mca", "btl", "self,vader"};
  argv.insert(argv.end(), program.begin(), program.end());
  return argv;
}

}  // namespace textile::testing
