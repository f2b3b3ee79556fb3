// run_program (support/subprocess.hpp): arguments reach the program unchanged (no shell),
// input and output round-trip, exit codes, signals, a missing program, the timeout, the capture
// limit, and no inherited file descriptors.
#include "isac/support/subprocess.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <string>
#include <vector>

namespace {

using isac::ProgramOptions;
using isac::ProgramResult;
using isac::run_program;

TEST(RunProgram, ArgumentsAreNotInterpreted) {
  const std::vector<std::string> args{
      "a b", "x'$(echo INJECTED)'y", "`id`", "semi;colon", "new\nline", "", "\"double\"", "*"};
  std::vector<std::string> argv{"printf", "[%s]"};
  argv.insert(argv.end(), args.begin(), args.end());
  const ProgramResult r = run_program(argv);
  ASSERT_TRUE(r.succeeded()) << r.status_text() << r.stderr_text;
  std::string expected;
  for (const std::string& a : args) expected += "[" + a + "]";
  EXPECT_EQ(r.stdout_text, expected);
}

TEST(RunProgram, InputAndOutputRoundTripBeyondThePipeBuffer) {
  ProgramOptions o;
  for (int i = 0; i < 200000; ++i) o.stdin_text += "line " + std::to_string(i) + "\n";
  const ProgramResult r = run_program({"cat"}, o);
  ASSERT_TRUE(r.succeeded()) << r.status_text();
  EXPECT_EQ(r.stdout_text, o.stdin_text);  // both directions at once: no deadlock
  EXPECT_FALSE(r.stdout_truncated);
}

TEST(RunProgram, ExitCodeStandardErrorAndSignal) {
  const ProgramResult e = run_program({"sh", "-c", "echo oops >&2; exit 7"});
  EXPECT_TRUE(e.started);
  EXPECT_FALSE(e.succeeded());
  EXPECT_EQ(e.exit_code, 7);
  EXPECT_EQ(e.stderr_text, "oops\n");
  EXPECT_EQ(e.status_text(), "exit status 7");

  const ProgramResult k = run_program({"sh", "-c", "kill -SEGV $$"});
  EXPECT_FALSE(k.succeeded());
  EXPECT_EQ(k.signal, SIGSEGV);
  EXPECT_NE(k.status_text().find("signal 11"), std::string::npos) << k.status_text();
}

TEST(RunProgram, AMissingProgramIsReportedNotThrown) {
  const ProgramResult r = run_program({"isac-no-such-program-xyz", "arg"});
  EXPECT_FALSE(r.started);
  EXPECT_FALSE(r.succeeded());
  EXPECT_NE(r.error.find("isac-no-such-program-xyz"), std::string::npos) << r.error;
  EXPECT_THROW(run_program({}), std::invalid_argument);
}

TEST(RunProgram, ATimeoutKillsTheChild) {
  ProgramOptions o;
  o.timeout_s = 0.3;
  const auto start = std::chrono::steady_clock::now();
  const ProgramResult r = run_program({"sleep", "30"}, o);
  const double took =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_TRUE(r.timed_out);
  EXPECT_FALSE(r.succeeded());
  EXPECT_LT(took, 20.0);  // far below the 30 s the child would sleep
  EXPECT_EQ(r.status_text(), "timed out after 0 s");
}

TEST(RunProgram, CaptureIsLimited) {
  ProgramOptions o;
  o.capture_limit_bytes = 1000;
  const ProgramResult r = run_program({"head", "-c", "100000", "/dev/zero"}, o);
  ASSERT_TRUE(r.succeeded()) << r.status_text();
  EXPECT_EQ(r.stdout_text.size(), 1000u);
  EXPECT_TRUE(r.stdout_truncated);
}

TEST(RunProgram, AChildThatIgnoresItsInputDoesNotKillTheParent) {
  ProgramOptions o;
  o.stdin_text.assign(std::size_t{8} << 20, 'x');  // far more than a pipe holds
  const ProgramResult r = run_program({"true"}, o);
  EXPECT_TRUE(r.succeeded()) << r.status_text();  // EPIPE, not SIGPIPE
}

TEST(RunProgram, TheChildInheritsNoOtherDescriptorAndRunsInCwd) {
  // An fd without close-on-exec, as a worker pipe or a library's file might be.
  const int fd = ::open("/dev/null", O_RDONLY);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::dup2(fd, 100), 100);
  ::close(fd);
  const ProgramResult r = run_program({"sh", "-c", "test -e /proc/self/fd/100 && echo open"});
  ::close(100);
  EXPECT_EQ(r.stdout_text, "") << "fd 100 leaked into the child";

  ProgramOptions o;
  o.cwd = "/";
  EXPECT_EQ(run_program({"pwd"}, o).stdout_text, "/\n");
}

TEST(RunProgram, TheEnvironmentIsGivenAsDataOnTopOfThisProcesss) {
  ::setenv("ISAC_SUBPROCESS_TEST_KEPT", "kept", 1);
  ::setenv("ISAC_SUBPROCESS_TEST_REPLACED", "old", 1);
  ProgramOptions o;
  o.environment = {"ISAC_SUBPROCESS_TEST_REPLACED=$(echo new) 'x'", "ISAC_SUBPROCESS_TEST_NEW="};
  const ProgramResult r = run_program({"env"}, o);
  ::unsetenv("ISAC_SUBPROCESS_TEST_KEPT");
  ::unsetenv("ISAC_SUBPROCESS_TEST_REPLACED");
  ASSERT_TRUE(r.succeeded()) << r.status_text();
  const std::string lines = "\n" + r.stdout_text;
  const auto count = [&](const std::string& line) {
    std::size_t n = 0;
    for (std::size_t at = 0; (at = lines.find(line, at)) != std::string::npos; ++at) ++n;
    return n;
  };
  EXPECT_EQ(count("\nISAC_SUBPROCESS_TEST_KEPT=kept\n"), 1u) << r.stdout_text;
  EXPECT_EQ(count("\nISAC_SUBPROCESS_TEST_REPLACED=$(echo new) 'x'\n"), 1u) << r.stdout_text;
  EXPECT_EQ(count("ISAC_SUBPROCESS_TEST_REPLACED="), 1u) << "the old value is replaced";
  EXPECT_EQ(count("\nISAC_SUBPROCESS_TEST_NEW=\n"), 1u) << r.stdout_text;
  for (const std::string bad : {"NO_EQUALS", "=value"}) {
    o.environment = {bad};
    EXPECT_THROW(run_program({"true"}, o), std::invalid_argument) << bad;
  }
}

TEST(RunProgram, StandardErrorJoinsStandardOutputInOrder) {
  ProgramOptions o;
  o.stderr_to_stdout = true;
  const ProgramResult r = run_program({"sh", "-c", "echo 1; echo 2 >&2; echo 3"}, o);
  ASSERT_TRUE(r.succeeded()) << r.status_text();
  EXPECT_EQ(r.stdout_text, "1\n2\n3\n");
  EXPECT_EQ(r.stderr_text, "");
}

}  // namespace
