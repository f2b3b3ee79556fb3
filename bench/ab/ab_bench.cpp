// A/B benchmark: this tree's expr/ and problems/ against a baseline commit's, in one program.
//
// bench/CMakeLists.txt extracts the baseline's expr/ and problems/ (git archive of
// ISAC_BENCH_BASELINE, 910c651 by default for scripts/bench_ab.sh) and compiles them with
// -Disac=isac_base, together with a second copy of ab_case.cpp; so `isac::ab_kernels` is this
// tree and `isac_base::ab_kernels` the baseline. Google Benchmark then interleaves the
// repetitions of both at random (--benchmark_enable_random_interleaving), so a burst of load
// from other jobs hits both alike, and every ratio new / base compares two benchmarks of the
// same run.
//
// Benchmarks: <quantity>/<new|base>/<N>, quantity f, grad, hess (evaluation of the compiled
// function) or setup (the stage graphs and every compiled function, as a solver builds them),
// setup_hess_diff, setup_hess_compile (the Hessian's symbolic differentiation and its
// compilation), for N = 80 and 400.
//
// Before timing, the two Hessians of the Lagrangian are compared entry by entry: the same
// pattern, values equal to 1e-12 relative to the largest entry (or the program aborts).
//
// --profile=<quantity>/<new|base>/<N> [--profile_iterations=K] runs one kernel K times in
// profile_loop and nothing else, for
//   valgrind --tool=callgrind --toggle-collect='*profile_loop*' ab_bench --profile=hess/new/400
#include <benchmark/benchmark.h>

#include "bench/derivative_bench_common.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "bench/ab/ab_case.hpp"
#define isac isac_base
#include "bench/ab/ab_case.hpp"
#undef isac

namespace {

[[noreturn]] void die(const char* what) {
  std::fprintf(stderr, "ab_bench: %s\n", what);
  std::exit(1);
}

std::vector<isac_ab::Kernel> kernels(const std::string& side, int n) {
  return side == "new" ? isac::ab_kernels(n) : isac_base::ab_kernels(n);
}

void check_hessians(int n) {
  const isac_ab::Hessian a = isac::ab_hessian(n), b = isac_base::ab_hessian(n);
  // The same Lagrangian in the same positions; the variables' units may differ, and the
  // Hessian scales with the unit squared.
  const double unit_ratio = a.variable_unit_m / b.variable_unit_m;
  std::map<std::pair<int, int>, double> base;
  double scale = 0.0;
  for (std::size_t e = 0; e < b.values.size(); ++e) {
    const double value = b.values[e] * unit_ratio * unit_ratio;
    base[{b.rows[e], b.cols[e]}] = value;
    scale = std::max(scale, std::abs(value));
  }
  if (a.values.size() != b.values.size()) die("the Hessians have different numbers of nonzeros");
  double worst = 0.0;
  for (std::size_t e = 0; e < a.values.size(); ++e) {
    auto it = base.find({a.rows[e], a.cols[e]});
    if (it == base.end()) die("the Hessians have different patterns");
    worst = std::max(worst, std::abs(a.values[e] - it->second));
  }
  std::fprintf(stderr,
               "  N=%d Hessian: %zu nonzeros; new vs base: largest difference %.2e relative to "
               "the largest entry; instructions %.0f (new) vs %.0f (base), work slots %.0f vs "
               "%.0f\n",
               n, a.values.size(), worst / scale, a.instructions, b.instructions, a.work_slots,
               b.work_slots);
  if (!(worst <= 1e-12 * scale)) die("the Hessians differ by more than 1e-12 relative");
}

__attribute__((noinline)) void profile_loop(const isac_ab::Kernel& k, long iterations) {
  for (long i = 0; i < iterations; ++i) k.run();
}

int run_profile(const std::string& name, long iterations) {
  const auto s1 = name.find('/'), s2 = name.rfind('/');
  if (s1 == std::string::npos || s1 == s2) die("--profile=<quantity>/<new|base>/<N>");
  const std::string quantity = name.substr(0, s1), side = name.substr(s1 + 1, s2 - s1 - 1);
  const int n = std::atoi(name.c_str() + s2 + 1);
  for (const isac_ab::Kernel& k : kernels(side, n)) {
    if (k.quantity != quantity) continue;
    const std::clock_t t0 = std::clock();
    profile_loop(k, iterations);
    const double s = static_cast<double>(std::clock() - t0) / CLOCKS_PER_SEC;
    std::printf("%s: %ld iterations, %.6g s CPU per iteration\n", name.c_str(), iterations,
                s / static_cast<double>(std::max(iterations, 1L)));
    return 0;
  }
  die("no such kernel");
}

}  // namespace

int main(int argc, char** argv) {
  isac_bench::ProfileFlags flags(argc, argv);
  if (!flags.profile.empty()) return run_profile(flags.profile, flags.iterations);
  int rest_argc = static_cast<int>(flags.rest.size());
  benchmark::Initialize(&rest_argc, flags.rest.data());
  if (benchmark::ReportUnrecognizedArguments(rest_argc, flags.rest.data())) return 1;

  static std::vector<std::pair<std::string, isac_ab::Kernel>> all;
  std::fprintf(stderr, "ab_bench: this tree (new) against the baseline (base)\n");
  for (int n : {80, 400}) {
    check_hessians(n);
    for (const char* side : {"new", "base"}) {
      for (isac_ab::Kernel& k : kernels(side, n)) {
        all.emplace_back(k.quantity + "/" + side + "/" + std::to_string(n), std::move(k));
      }
    }
  }
  for (const auto& [name, k] : all) {
    const isac_ab::Kernel* kp = &k;
    auto* b = benchmark::RegisterBenchmark(name.c_str(), [kp](benchmark::State& st) {
      for (auto _ : st) kp->run();
      if (kp->instructions > 0) st.counters["instructions"] = kp->instructions;
    });
    if (k.one_shot) {
      b->Unit(benchmark::kMillisecond);
      // At N = 400 a set-up takes about a second: a few single calls instead of 0.1 s loops.
      if (name.ends_with("/400")) b->Iterations(1);
    }
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
