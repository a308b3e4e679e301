// The runner must tell a crash from a refusal, or the tests built on it could pass on a segfault.
#include "tests/testing/command_runner.h"

#include <csignal>

#include <gtest/gtest.h>

namespace textile::testing {
namespace {

TEST(CommandRunner, CapturesStdoutAndStderrApartAndTheExitStatus) {
  const auto r = RunCommand({"/bin/sh", "-c", "echo out; echo err >&2; exit 3"});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_FALSE(r.crashed());
  EXPECT_EQ(r.out, "out\n");
  EXPECT_EQ(r.err, "err\n");
  EXPECT_TRUE(ExitedWith(r, 3));
  EXPECT_TRUE(ExitedWithFailure(r));
  EXPECT_FALSE(ExitedWith(r, 0));
}

TEST(CommandRunner, ASegfaultIsACrashNotARefusal) {
  const auto r = RunShellCommand("/bin/sh -c 'kill -SEGV $$'");
  EXPECT_EQ(r.signal, SIGSEGV);
  EXPECT_TRUE(r.crashed());
  EXPECT_FALSE(ExitedWithFailure(r));
  EXPECT_FALSE(ExitedWith(r, 1));
  EXPECT_NE(r.Describe().find("signal 11"), std::string::npos) << r.Describe();
}

TEST(CommandRunner, ALauncherReportingAChildKilledBySignalIsACrash) {
  // sh (like mpirun for a rank) exits with 128 + N when its child dies of signal N.
  const auto r = RunCommand({"/bin/sh", "-c", "/bin/sh -c 'kill -ABRT $$'; exit $?"});
  EXPECT_EQ(r.exit_code, 128 + SIGABRT);
  EXPECT_EQ(r.signal, SIGABRT);
  EXPECT_FALSE(ExitedWithFailure(r));
}

TEST(CommandRunner, MergedStderrAndAProgramThatDoesNotExist) {
  CommandOptions merged;
  merged.merge_stderr = true;
  EXPECT_EQ(RunCommand({"/bin/sh", "-c", "echo a; echo b >&2"}, merged).out, "a\nb\n");
  const auto missing = RunCommand({"/nonexistent/textile-tool"});
  EXPECT_EQ(missing.exit_code, 127);
  EXPECT_NE(missing.err.find("cannot run"), std::string::npos);
}

TEST(CommandRunner, AHangIsKilledWithItsChildrenAfterTheTimeout) {
  CommandOptions options;
  options.timeout_s = 0.5;
  const auto r = RunShellCommand("sleep 30 & sleep 30", options);
  EXPECT_TRUE(r.timed_out);
  EXPECT_FALSE(ExitedWith(r, 0));
  EXPECT_FALSE(ExitedWithFailure(r));
}

}  // namespace
}  // namespace textile::testing
