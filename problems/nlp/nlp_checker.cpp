#include "isac/problems/nlp/nlp_checker.hpp"

#include <memory>
#include <stdexcept>
#include <string>

namespace isac {

using expr::AutoDiff;
using expr::Reference;

namespace {

// grad L(x) = sigma grad f(x) + J(x)^T lambda, from the compiled gradient and Jacobian.
expr::VectorMap lagrangian_gradient(const CompiledNlp& nlp, const std::vector<double>& lambda,
                                    double sigma) {
  expr::VectorMap map;
  map.n = map.m = nlp.n();
  const std::vector<int>& rows = nlp.jacobian_rows();
  const std::vector<int>& cols = nlp.jacobian_cols();
  map.eval = [&nlp, &lambda, sigma, &rows, &cols](const double* x, double* y) {
    nlp.objective_gradient(x, y);
    std::vector<double> jac(rows.size());
    nlp.jacobian_values(x, jac.data());
    for (int i = 0; i < nlp.n(); ++i) y[i] *= sigma;
    for (std::size_t k = 0; k < rows.size(); ++k) y[cols[k]] += lambda[rows[k]] * jac[k];
  };
  auto p =
      std::make_shared<std::vector<AutoDiff>>(nlp.parameters().begin(), nlp.parameters().end());
  auto work = std::make_shared<std::vector<AutoDiff>>();
  map.eval_autodiff = [&nlp, &lambda, sigma, &rows, &cols, p, work](const AutoDiff* x,
                                                                    AutoDiff* y) {
    // The parameters are constants of the sweep, with explicit zero derivative vectors of its
    // width: with empty ones Eigen dropped products such as w (x - p)^2's Hessian entry 2 w
    // (the reason expr/checker.cpp seeds unseeded inputs with zeros too).
    const Eigen::Index width = nlp.n() > 0 ? x[0].derivatives().size() : 0;
    for (AutoDiff& pi : *p) pi.derivatives() = Eigen::VectorXd::Zero(width);
    const AutoDiff* in[] = {x, p->data()};
    AutoDiff* grad_out[] = {y};
    nlp.gradient_function().eval_generic<AutoDiff>(in, grad_out, *work);
    std::vector<AutoDiff> jac(rows.size());
    AutoDiff* jac_out[] = {jac.data()};
    nlp.jacobian_function().eval_generic<AutoDiff>(in, jac_out, *work);
    for (int i = 0; i < nlp.n(); ++i) y[i] = y[i] * sigma;
    // Accumulated by hand: a constant Jacobian entry has an empty derivative vector, and
    // Eigen's `y + jac * lambda` (an expression, which its make_coherent cannot resize) then
    // dropped y's derivatives: the Hessian entries of every variable in a linear constraint
    // read 0 (found on the multi-UAV SCA subproblem; tests/checker_test.cpp).
    for (std::size_t k = 0; k < rows.size(); ++k) {
      AutoDiff& yk = y[cols[k]];
      const double l = lambda[rows[k]];
      yk.value() += l * jac[k].value();
      const Eigen::VectorXd& d = jac[k].derivatives();
      if (d.size() == 0) continue;
      if (yk.derivatives().size() == 0) yk.derivatives() = Eigen::VectorXd::Zero(d.size());
      yk.derivatives() += l * d;
    }
  };
  return map;
}

}  // namespace

std::vector<CheckReport> check_nlp(const CompiledNlp& nlp, const std::vector<double>& x,
                                   const std::vector<double>& lambda, double sigma, double tol) {
  const std::string& name = nlp.nlp().name();
  if (static_cast<int>(x.size()) != nlp.n()) {
    throw std::invalid_argument("check_nlp: Nlp '" + name + "' has " + std::to_string(nlp.n()) +
                                " variables, but x has " + std::to_string(x.size()) + " entries");
  }
  if (static_cast<int>(lambda.size()) != nlp.m()) {
    throw std::invalid_argument("check_nlp: Nlp '" + name + "' has " + std::to_string(nlp.m()) +
                                " constraints, but lambda has " + std::to_string(lambda.size()) +
                                " entries");
  }
  const std::vector<std::vector<double>> point{x, nlp.parameters()};
  std::vector<CheckReport> reports;
  for (Reference ref : {Reference::finite_differences, Reference::autodiff}) {
    reports.push_back(expr::check_gradient(nlp.objective_function(), nlp.gradient_function(), 0,
                                           point, {ref, tol}));
  }
  for (Reference ref : {Reference::finite_differences, Reference::autodiff}) {
    reports.push_back(expr::check_jacobian(nlp.constraint_function(), nlp.jacobian_function(), 0,
                                           point, {ref, tol}));
  }
  if (!nlp.has_hessian()) return reports;

  const expr::VectorMap grad_l = lagrangian_gradient(nlp, lambda, sigma);
  expr::Triplets lower;
  lower.n_rows = lower.n_cols = nlp.n();
  lower.rows = nlp.hessian_rows();
  lower.cols = nlp.hessian_cols();
  lower.values.resize(lower.rows.size());
  nlp.hessian_values(x.data(), sigma, lambda.data(), lower.values.data());
  const std::string hess = nlp.hessian_function().name();
  const expr::Triplets full = expr::mirror_lower_triangle(lower, "'" + hess + "'");
  for (Reference ref : {Reference::finite_differences, Reference::autodiff}) {
    reports.push_back(expr::check_derivative(
        hess + " vs " + expr::reference_name(ref) + " of grad L = sigma grad f + J^T lambda",
        grad_l, x, full, ref, tol));
  }
  return reports;
}

}  // namespace isac
