// Hock & Schittkowski problem 71, the problem of Ipopt's own C++ example (hs071_cpp), written
// with the Nlp API and solved with exact derivatives:
//
//   minimise    x1 x4 (x1 + x2 + x3) + x3
//   subject to  x1 x2 x3 x4 >= 25
//               x1^2 + x2^2 + x3^2 + x4^2 = 40
//               1 <= x1, x2, x3, x4 <= 5
//   start       x = (1, 5, 5, 1)
//
// Known optimum: f* = 17.0140173 at x* = (1, 4.7429994, 3.8211503, 1.3794082), with the
// multipliers of Ipopt's convention (L = f + lambda^T g) lambda = (-0.55229366, 0.16146857).
// Ipopt 3.11 gets there in 8 iterations. The same problem is then solved again with a
// limited-memory Hessian approximation (compiled without the Hessian) for comparison.
#include <cstdio>
#include <string>
#include <vector>

#include "isac/problems/nlp/nlp.hpp"
#include "isac/solvers/ipopt_solver.hpp"

namespace {

isac::Nlp hs071() {
  using isac::expr::Expr;
  isac::Nlp nlp("hs071");
  const std::vector<double> start = {1.0, 5.0, 5.0, 1.0};
  std::vector<Expr> x;
  for (int i = 0; i < 4; ++i) {
    x.push_back(
        nlp.add_variable(std::string("x").append(std::to_string(i + 1)), 1.0, 5.0, start[i]));
  }
  nlp.minimize(x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2]);
  nlp.add_constraint(x[0] * x[1] * x[2] * x[3], 25.0, isac::kInfinity, "product");
  nlp.add_constraint(square(x[0]) + square(x[1]) + square(x[2]) + square(x[3]), 40.0, 40.0,
                     "sum_of_squares");
  return nlp;
}

void print(const char* title, const isac::SolveResult& r) {
  std::printf("%s\n  %s\n", title, isac::describe(r).c_str());
  std::printf("  x      = (%.7f, %.7f, %.7f, %.7f)\n", r.x[0], r.x[1], r.x[2], r.x[3]);
  std::printf("  lambda = (%.8f, %.8f)\n", r.lambda[0], r.lambda[1]);
  std::printf("  z_L    = (%.7f, %.7f, %.7f, %.7f)\n", r.z_lower[0], r.z_lower[1], r.z_lower[2],
              r.z_lower[3]);
}

}  // namespace

int main() {
  const isac::Nlp nlp = hs071();

  const isac::CompiledNlp exact(nlp);
  std::printf("HS071: %d variables, %d constraints, %d Jacobian and %d Hessian nonzeros\n",
              exact.n(), exact.m(), exact.jacobian_nnz(), exact.hessian_nnz());
  const isac::SolveResult r = isac::IpoptSolver().solve(exact, {});
  print("Exact Hessian:", r);

  const isac::CompiledNlp no_hessian(nlp, isac::CompileOptions{.hessian = false});
  print("Limited-memory (L-BFGS) Hessian:", isac::IpoptSolver().solve(no_hessian, {}));

  std::printf("Expected: f* = 17.0140173, x* = (1, 4.7429994, 3.8211503, 1.3794082)\n");
  return r.success ? 0 : 1;
}
