// Smallest user of the installed isac package: a problem written with expr/ and solved by
// Ipopt through the installed libraries.
//
//   minimise (x - 1)^2 + 100 (y - x^2)^2   (Rosenbrock), start (-1.2, 1); optimum (1, 1), f = 0.
#include <cmath>
#include <iostream>

#include <isac/problems/nlp/nlp.hpp>
#include <isac/solvers/ipopt_solver.hpp>

int main() {
  using isac::expr::Expr;
  isac::Nlp nlp("rosenbrock");
  const Expr x = nlp.add_variable("x", -isac::kInfinity, isac::kInfinity, -1.2);
  const Expr y = nlp.add_variable("y", -isac::kInfinity, isac::kInfinity, 1.0);
  nlp.minimize(square(x - 1.0) + 100.0 * square(y - square(x)));
  const isac::SolveResult r = isac::IpoptSolver().solve(isac::CompiledNlp(nlp), {});
  std::cout << isac::describe(r) << "\nx* = (" << r.x[0] << ", " << r.x[1] << ")\n";
  const bool ok = r.success && std::abs(r.x[0] - 1.0) < 1e-6 && std::abs(r.x[1] - 1.0) < 1e-6;
  std::cout << (ok ? "consumer ok\n" : "consumer FAILED\n");
  return ok ? 0 : 1;
}
