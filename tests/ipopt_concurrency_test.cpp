// Concurrent Ipopt solves (issue 20, item 5). Solves on the project's factorisation (reentrant,
// solvers/ldl_kkt/ldl_kkt.h) hold IpoptSolver's lock shared and run at the same time; MUMPS
// solves (not reentrant) hold it exclusively. Four stage problems of the problem set (three
// single-UAV stages and a two-UAV stage, each with its own Nlp and CompiledNlp per thread)
// solved in four threads give the sequential results bit for bit, and the runs overlapped.
#include <gtest/gtest.h>

#include <chrono>
#include <latch>
#include <string>
#include <thread>
#include <vector>

#include "isac/problems/testset/problem_set.hpp"
#include "isac/solvers/ipopt_solver.hpp"

namespace isac {
namespace {

const std::vector<std::string> kProblems = {"stage-n25-eta0.2", "stage-n25-eta0.5",
                                            "stage-n25-eta0.8", "fleet-u2-n25"};

SolveResult solve(const std::string& problem, const std::string& linear_solver) {
  const CompiledNlp nlp(problem_set_entry(problem).build());
  return IpoptSolver({{"linear_solver", linear_solver}}).solve(nlp, {});
}

void expect_same(const SolveResult& a, const SolveResult& b, const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.objective, b.objective);  // bit for bit
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.lambda, b.lambda);
  EXPECT_EQ(a.z_lower, b.z_lower);
  EXPECT_EQ(a.z_upper, b.z_upper);
}

// Thread t builds problem t (mod 4), waits for the others, then solves it `rounds` times;
// `elapsed_s` is the wall time from the start of the solves to the end of the last one.
struct ThreadRun {
  std::vector<std::vector<SolveResult>> results;
  double elapsed_s = 0.0;
  double ipopt_s = 0.0;  // the sum of the solves' own wall times (after taking the lock)
};
ThreadRun run_threads(const std::vector<std::string>& linear_solvers, int rounds) {
  ThreadRun run;
  const int n = static_cast<int>(linear_solvers.size());
  run.results.assign(static_cast<std::size_t>(n), {});
  std::latch built(n + 1), go(1);
  std::vector<std::thread> threads;
  for (int t = 0; t < n; ++t) {
    threads.emplace_back([&, t] {
      const CompiledNlp nlp(problem_set_entry(kProblems[t % kProblems.size()]).build());
      const IpoptSolver solver({{"linear_solver", linear_solvers[t]}});
      built.count_down();
      go.wait();
      for (int r = 0; r < rounds; ++r) run.results[t].push_back(solver.solve(nlp, {}));
    });
  }
  built.arrive_and_wait();
  const auto t0 = std::chrono::steady_clock::now();
  go.count_down();
  for (auto& thread : threads) thread.join();
  run.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (const auto& per_thread : run.results) {
    for (const auto& r : per_thread) run.ipopt_s += r.wall_s;
  }
  return run;
}

TEST(IpoptConcurrency, FourStageSolvesOnTheLdlRunAtOnceAndMatchSequentialBitForBit) {
  ASSERT_TRUE(IpoptSolver::ldl_available());
  std::vector<SolveResult> sequential;
  for (const auto& p : kProblems) {
    sequential.push_back(solve(p, "ldl"));
    ASSERT_TRUE(sequential.back().success) << p << ": " << sequential.back().status;
  }
  const ThreadRun run = run_threads({"ldl", "ldl", "ldl", "ldl"}, 3);
  for (std::size_t t = 0; t < kProblems.size(); ++t) {
    for (const auto& r : run.results[t]) expect_same(r, sequential[t], kProblems[t]);
  }
  // Under one exclusive lock the solves' own wall times (measured after the lock was taken)
  // would add up to less than the elapsed time; overlapping runs (on two cores, or time-sliced
  // on one) add up to more.
  EXPECT_GT(run.ipopt_s, 1.3 * run.elapsed_s) << "the LDL^T solves did not overlap: " << run.ipopt_s
                                              << " s of solves in " << run.elapsed_s << " s";
}

TEST(IpoptConcurrency, MumpsAndLdlSolvesMixedInFourThreadsMatchSequential) {
  std::vector<SolveResult> ldl, mumps;
  for (const auto& p : kProblems) {
    ldl.push_back(solve(p, "ldl"));
    mumps.push_back(solve(p, "mumps"));
  }
  // Threads 0 and 2 on MUMPS (exclusive), 1 and 3 on the LDL^T (shared): MUMPS never runs
  // beside anything, and nothing crashes (unguarded concurrent MUMPS aborts, see the header).
  const ThreadRun run = run_threads({"mumps", "ldl", "mumps", "ldl"}, 2);
  for (std::size_t t = 0; t < kProblems.size(); ++t) {
    const auto& expected = t % 2 == 0 ? mumps[t] : ldl[t];
    for (const auto& r : run.results[t]) expect_same(r, expected, kProblems[t]);
  }
}

}  // namespace
}  // namespace isac
