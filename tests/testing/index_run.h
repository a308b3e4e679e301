#pragma once

// Running textile-index from tests under real mpirun: the binary is TEXTILE_INDEX_BIN and the
// launcher TEXTILE_MPIEXEC, compile definitions of the test (tests/indexer/index/CMakeLists.txt).

#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/testing/command_runner.h"
#include "tests/testing/mpi_test_util.h"

namespace textile::testing {

inline std::vector<std::string> IndexCommand(int ranks, const std::filesystem::path& manifest,
                                             const std::filesystem::path& db,
                                             const std::vector<std::string>& extra = {}) {
  std::vector<std::string> program = {TEXTILE_INDEX_BIN, "--catalogue", manifest.string(), "--db",
                                      db.string()};
  program.insert(program.end(), extra.begin(), extra.end());
  return MpiRun(ranks, program);
}

struct IndexRun {
  int exit_code;
  nlohmann::json summary;  // stdout parsed (discarded when the job wrote no summary)
  std::string log;         // stderr
  CommandResult result;
};

// Runs a textile-index command line (IndexCommand, perhaps behind a launcher such as prlimit); a
// crash (a rank killed by a signal) fails the calling test whatever it expects of the exit status.
inline IndexRun RunIndexCommand(const std::vector<std::string>& argv) {
  const auto r = RunCommand(argv);
  EXPECT_FALSE(r.crashed() || r.timed_out) << r.Describe() << "\n" << r.err;
  return IndexRun{r.crashed() || r.timed_out ? -1 : r.exit_code,
                  nlohmann::json::parse(r.out, nullptr, false), r.err, r};
}

inline IndexRun RunIndex(int ranks, const std::filesystem::path& manifest,
                         const std::filesystem::path& db, const std::vector<std::string>& extra = {}) {
  return RunIndexCommand(IndexCommand(ranks, manifest, db, extra));
}

}  // namespace textile::testing
