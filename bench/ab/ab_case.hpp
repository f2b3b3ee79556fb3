// Interface of one side of the A/B benchmark (bench/ab/ab_bench.cpp): the same source,
// ab_case.cpp, is compiled twice, once against this tree and once against the sources of a
// baseline commit with -Disac=isac_base, so that both versions of expr/ and problems/ live in
// one program and Google Benchmark interleaves their repetitions in the same run.
//
// Only standard types cross the interface. There is deliberately no include guard around the
// declaration of ab_kernels: ab_bench.cpp includes this header twice, the second time with
// `isac` defined as `isac_base`.
#include <functional>
#include <string>
#include <vector>

#ifndef ISAC_AB_KERNEL_DEFINED
#define ISAC_AB_KERNEL_DEFINED
namespace isac_ab {

// One timed operation of one version: `run` is called once per benchmark iteration.
struct Kernel {
  std::string quantity;  // f, grad, hess, setup, setup_hess_diff, setup_hess_compile
  std::function<void()> run;
  bool one_shot = false;    // a set-up step (milliseconds, few iterations)
  double instructions = 0;  // of the compiled function, when there is one
};

// The Hessian of the Lagrangian at the benchmark point, as (row, col, value) triplets, with
// respect to the waypoint variables in units of `variable_unit_m` (StageSymbols: L = 1500 m at
// 910c651, 2 Vmax Tf = 90 m since; the Hessian scales with the unit squared).
struct Hessian {
  std::vector<int> rows, cols;
  std::vector<double> values;
  double instructions = 0;
  double work_slots = 0;
  double variable_unit_m = 1.0;
};

}  // namespace isac_ab
#endif

namespace isac {
// The kernels at N waypoints (the problem of bench/objective_bench.cpp: default scenario,
// loop path, sigma = 1, lambda_i = 0.01 (1 + i mod 7), lambda_E = 0.3).
std::vector<isac_ab::Kernel> ab_kernels(int n);
isac_ab::Hessian ab_hessian(int n);
}  // namespace isac
