// run_in_processes (support/process_pool.hpp): a worker holds only its own pipe ends, and
// the pool detects a worker that dies.
#include "isac/support/process_pool.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <set>
#include <stdexcept>
#include <string>

namespace fs = std::filesystem;
using isac::run_in_processes;

namespace {

// The open fds of this process that are pipes, as "fd" strings.
std::set<std::string> pipe_fds() {
  std::set<std::string> fds;
  for (const auto& e : fs::directory_iterator("/proc/self/fd")) {
    std::error_code ec;
    const fs::path target = fs::read_symlink(e.path(), ec);
    if (!ec && target.string().rfind("pipe:", 0) == 0) fds.insert(e.path().filename().string());
  }
  return fds;
}

TEST(ProcessPool, AWorkerHoldsOnlyItsOwnTwoPipeEnds) {
  const std::set<std::string> before = pipe_fds();
  constexpr int kWorkers = 4;
  // As many tasks as workers: each worker runs exactly one (one is handed to each at start).
  const auto results = run_in_processes(kWorkers, kWorkers, [&](int) {
    int extra = 0;
    for (const std::string& fd : pipe_fds()) extra += before.count(fd) == 0 ? 1 : 0;
    return std::to_string(extra);
  });
  ASSERT_EQ(results.size(), static_cast<std::size_t>(kWorkers));
  // Before the fix worker k also held the 2 parent ends of each of the k workers before it.
  for (const std::string& r : results) EXPECT_EQ(r, "2");
}

TEST(ProcessPool, AWorkerThatDiesIsReported) {
  try {
    run_in_processes(6, 3, [](int t) -> std::string {
      if (t == 1) ::_exit(9);  // dies without a message
      return "ok";
    });
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("died"), std::string::npos) << e.what();
  }
}

}  // namespace
