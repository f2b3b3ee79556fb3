// Smallest user of the installed expression layer alone: f(x, y) = x^2 y + sin(x) built as a
// graph, its gradient derived symbolically, both compiled into one Function and evaluated at
// (1.5, -2). Checked against the hand-derived values.
#include <cmath>
#include <iostream>

#include <isac/expr/derivatives.hpp>
#include <isac/expr/expr.hpp>
#include <isac/expr/function.hpp>

int main() {
  using isac::expr::Expr;
  using isac::expr::Function;
  using isac::expr::FunctionOutput;
  const Expr x = Expr::variable("x");
  const Expr y = Expr::variable("y");
  const Expr f = x * x * y + sin(x);
  const Function fg("f_and_gradient", {{"xy", {x, y}}},
                    {FunctionOutput::scalar("f", f),
                     FunctionOutput::dense("grad", isac::expr::gradient(f, {x, y}))});
  const auto out = fg({{1.5, -2.0}});
  const double f_ref = 1.5 * 1.5 * -2.0 + std::sin(1.5);
  const double gx_ref = 2.0 * 1.5 * -2.0 + std::cos(1.5);
  const double gy_ref = 1.5 * 1.5;
  std::cout << "f = " << out[0][0] << ", grad = (" << out[1][0] << ", " << out[1][1] << ")\n";
  const bool ok = std::abs(out[0][0] - f_ref) < 1e-14 && std::abs(out[1][0] - gx_ref) < 1e-14 &&
                  std::abs(out[1][1] - gy_ref) < 1e-14;
  std::cout << (ok ? "consumer_expr ok\n" : "consumer_expr FAILED\n");
  return ok ? 0 : 1;
}
