// What Ipopt 3.11's timers cost a stage solve, now that the project no longer replaces
// Ipopt::CpuTime() / SysTime() (issue 20, item 2). Ipopt reads both, each a getrusage(RUSAGE_SELF)
// system call, at the start and end of every timed task; 3.11 has no option to turn them off.
// This program measures, side by side in one run:
//   - the cost of one getrusage(RUSAGE_SELF) call, beside one clock_gettime(CLOCK_MONOTONIC)
//     (the vDSO read the replaced timers used), with 1 and with 4 threads in the process (the
//     kernel sums the CPU time of every thread of the group under a lock);
//   - Ipopt iterations and wall time of stage solves (the N = 25 stages of the problem set, on
//     the project's LDL^T), so that  share = calls per iteration x cost per call / time per
//     iteration.
// The calls per iteration come from strace (docs/PERFORMANCE.md):
//   strace -f -c -e trace=getrusage build/release/bench/ipopt_timer_cost_bench --solves-only
//   build/release/bench/ipopt_timer_cost_bench
#include <sys/resource.h>

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <time.h>

#include "isac/problems/testset/problem_set.hpp"
#include "isac/solvers/ipopt_solver.hpp"

namespace {

template <class F>
double ns_per_call(F f, int calls) {
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < calls; ++i) f();
  return std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() /
         calls;
}

double rusage_ns() {
  return ns_per_call(
      [] {
        rusage u{};
        getrusage(RUSAGE_SELF, &u);
      },
      200000);
}
double clock_ns() {
  return ns_per_call(
      [] {
        timespec t{};
        clock_gettime(CLOCK_MONOTONIC, &t);
      },
      200000);
}

}  // namespace

int main(int argc, char** argv) {
  const bool solves_only = argc > 1 && !std::strcmp(argv[1], "--solves-only");
  if (!solves_only) {
    std::printf(
        "| threads in the process | getrusage(RUSAGE_SELF) ns | clock_gettime ns | ratio |\n");
    std::printf("|---|---|---|---|\n");
    double a = rusage_ns(), b = clock_ns();
    std::printf("| 1 | %.0f | %.0f | %.1fx |\n", a, b, a / b);
    // Three more threads, asleep on a condition variable.
    std::mutex m;
    std::condition_variable cv;
    bool done = false;
    std::vector<std::thread> idle;
    for (int t = 0; t < 3; ++t) {
      idle.emplace_back([&] {
        std::unique_lock lock(m);
        cv.wait(lock, [&] { return done; });
      });
    }
    a = rusage_ns();
    b = clock_ns();
    std::printf("| 4 | %.0f | %.0f | %.1fx |\n", a, b, a / b);
    {
      const std::lock_guard lock(m);
      done = true;
    }
    cv.notify_all();
    for (auto& t : idle) t.join();
  }
  int iterations = 0;
  double wall = 0.0;
  for (const char* name : {"stage-n25-eta0.2", "stage-n25-eta0.5", "stage-n25-eta0.8"}) {
    const isac::CompiledNlp nlp(isac::problem_set_entry(name).build());
    for (int r = 0; r < 10; ++r) {
      const isac::SolveResult res = isac::IpoptSolver().solve(nlp, {});
      iterations += res.iterations;
      wall += res.wall_s;
    }
  }
  std::printf(
      "stage solves (N = 25, 3 stages x 10, ldl): %d Ipopt iterations, %.1f us per "
      "iteration\n",
      iterations, 1e6 * wall / iterations);
  return 0;
}
