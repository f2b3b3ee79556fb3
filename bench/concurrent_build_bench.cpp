// What four threads building stage NLPs at once gain over one thread building them in turn:
// the hash-consing table of expr/ (one global table behind one mutex, expr/expr.cpp) is taken
// for every node made and freed, so if it serialised the builds, four threads would take as long
// as one doing all four. The control row (arithmetic, no shared state) says what speed-up the
// machine offers at that moment; the other rows are to be read against it. Also the same for four
// stage solves on the project's LDL^T (which run concurrently, solvers/ipopt_solver.hpp). Side by
// side in one run.
//   build/release/bench/concurrent_build_bench [--problem stage-n80-eta0.5] [--rounds 10]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "isac/problems/testset/problem_set.hpp"
#include "isac/solvers/ipopt_solver.hpp"

namespace {

double seconds(const std::function<void()>& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void in_threads(int threads, const std::function<void()>& work) {
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(work);
  for (auto& t : pool) t.join();
}

}  // namespace

int main(int argc, char** argv) {
  std::string problem = "stage-n80-eta0.5";
  int rounds = 10;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--problem")) problem = argv[i + 1];
    if (!std::strcmp(argv[i], "--rounds")) rounds = std::max(1, std::atoi(argv[i + 1]));
  }
  const auto& entry = isac::problem_set_entry(problem);
  const auto build = [&] { const isac::CompiledNlp nlp(entry.build()); };
  const isac::CompiledNlp shared_nlp(entry.build());
  const auto solve = [&] {
    const isac::CompiledNlp nlp(entry.build());
    (void)isac::IpoptSolver().solve(nlp, {});
  };
  const auto solve_only = [&] { (void)isac::IpoptSolver().solve(shared_nlp, {}); };
  // A control with no shared state at all: what the machine gives 4 threads right now (2 on an
  // idle 2-core machine; less when other jobs hold a core).
  const auto control = [] {
    volatile double x = 1.0;
    for (int i = 0; i < 4000000; ++i) x = x * 1.0000001 + 1e-9;
  };
  std::printf("%s, %d rounds, %u hardware threads; seconds per piece of work\n", problem.c_str(),
              rounds, std::thread::hardware_concurrency());
  std::printf(
      "| work | 4 in turn, 1 thread (s) | 4 threads at once (s) | speed-up |\n|---|---|---|---|\n");
  for (const auto& [name, work] : std::vector<std::pair<std::string, std::function<void()>>>{
           {"control (arithmetic, nothing shared)", control},
           {"build Nlp + CompiledNlp", build},
           {"build + solve (ldl)", solve},
           {"solve only (ldl, one CompiledNlp)", solve_only}}) {
    work();  // warm: the first build of a shape, the first solve
    // 4 x rounds pieces of work: in turn on this thread, and as `rounds` on each of 4 threads
    // (each thread's one-off set-up, its malloc arena and Ipopt's registered options, is in).
    const double one = seconds([&] {
      for (int k = 0; k < 4 * rounds; ++k) work();
    });
    const double four = seconds([&] {
      in_threads(4, [&] {
        for (int k = 0; k < rounds; ++k) work();
      });
    });
    std::printf("| %s | %.4f | %.4f | %.2fx |\n", name.c_str(), one / (4 * rounds),
                four / (4 * rounds), one / four);
  }
  return 0;
}
