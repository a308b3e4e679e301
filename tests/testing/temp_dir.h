#pragma once

#include <filesystem>
#include <string>

namespace textile::testing {

// A fresh directory of its own for one test (ctest -j runs tests in parallel processes, other
// worktrees' suites share the machine, and a rerun must not see an earlier run's files):
// <system temp>/textile_<name>_XXXXXX by mkdtemp. Removed with the object unless a test failed,
// so a failure leaves it to inspect.
class TempDir {
 public:
  explicit TempDir(const std::string& name);
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& child) const { return path_ / child; }

 private:
  std::filesystem::path path_;
};

}  // namespace textile::testing
