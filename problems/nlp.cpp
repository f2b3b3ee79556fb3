#include "isac/problems/nlp.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace isac {

using expr::Expr;
using expr::Function;
using expr::FunctionOutput;

Expr Nlp::add_variable(const std::string& name, double lower, double upper, double start) {
  if (!(lower <= upper)) {
    throw std::invalid_argument("Nlp '" + name_ + "': variable '" + name + "' has lower bound " +
                                std::to_string(lower) + " above its upper bound " +
                                std::to_string(upper));
  }
  x_.push_back(Expr::variable(name));
  x_lower_.push_back(lower);
  x_upper_.push_back(upper);
  x_start_.push_back(start);
  return x_.back();
}

Expr Nlp::add_parameter(const std::string& name, double value) {
  p_.push_back(Expr::parameter(name));
  p_values_.push_back(value);
  return p_.back();
}

void Nlp::add_constraint(const Expr& g, double lower, double upper, std::string name) {
  if (!(lower <= upper)) {
    throw std::invalid_argument("Nlp '" + name_ + "': constraint '" + name + "' has lower bound " +
                                std::to_string(lower) + " above its upper bound " +
                                std::to_string(upper));
  }
  g_.push_back(g);
  g_lower_.push_back(lower);
  g_upper_.push_back(upper);
  g_names_.push_back(name.empty() ? "g_" + std::to_string(g_.size() - 1) : std::move(name));
}

CompiledNlp::CompiledNlp(const Nlp& nlp, CompileOptions options)
    : nlp_(nlp), p_(nlp.p_values()), has_hessian_(options.hessian) {
  const auto& x = nlp.variables();
  const auto& p = nlp.parameters();
  const std::string& name = nlp.name();
  f_ = Function(name + ".f", {{"x", x}, {"p", p}}, {FunctionOutput::scalar("f", nlp.objective())});
  grad_ = Function(name + ".grad_f", {{"x", x}, {"p", p}},
                   {FunctionOutput::dense("grad_f", expr::gradient(nlp.objective(), x))});
  g_ = Function(name + ".g", {{"x", x}, {"p", p}}, {FunctionOutput::dense("g", nlp.constraints())});
  jac_ = Function(name + ".jac_g", {{"x", x}, {"p", p}},
                  {FunctionOutput::sparse_matrix("jac_g", expr::jacobian(nlp.constraints(), x))});
  if (has_hessian_) {
    const Expr sigma = Expr::parameter("sigma");
    const std::vector<Expr> lambda = expr::parameters("lambda", nlp.n_constraints());
    const expr::SparseExpr h =
        expr::hessian_lagrangian(nlp.objective(), nlp.constraints(), x, sigma, lambda);
    hess_ =
        Function(name + ".hess_lag", {{"x", x}, {"p", p}, {"sigma", {sigma}}, {"lambda", lambda}},
                 {FunctionOutput::sparse_matrix("hess_lag", h)});
  }
  if (options.jit) {
    f_jit_ = std::make_shared<expr::JitFunction>(f_);
    grad_jit_ = std::make_shared<expr::JitFunction>(grad_);
    g_jit_ = std::make_shared<expr::JitFunction>(g_);
    jac_jit_ = std::make_shared<expr::JitFunction>(jac_);
    // Large Hessians are long straight-line programs: -O1 compiles them several times faster
    // than -O2 for most of the speed.
    if (has_hessian_) {
      hess_jit_ = std::make_shared<expr::JitFunction>(
          hess_, hess_.instructions().size() > 50000 ? "-O1" : "-O2");
    }
  }
}

void CompiledNlp::set_parameters(const std::vector<double>& p) {
  if (p.size() != p_.size()) {
    throw std::invalid_argument("Nlp '" + nlp_.name() + "' has " + std::to_string(p_.size()) +
                                " parameters, got " + std::to_string(p.size()));
  }
  p_ = p;
}

void CompiledNlp::set_parameter(int index, double value) {
  if (index < 0 || index >= static_cast<int>(p_.size())) {
    throw std::out_of_range("Nlp '" + nlp_.name() + "': parameter index " + std::to_string(index) +
                            " outside [0, " + std::to_string(p_.size()) + ")");
  }
  p_[static_cast<std::size_t>(index)] = value;
}

double CompiledNlp::objective(const double* x) const {
  double f = 0.0;
  const double* in[] = {x, p_.data()};
  double* out[] = {&f};
  if (f_jit_) {
    f_jit_->eval(in, out);
  } else {
    f_.eval(in, out);
  }
  return f;
}

void CompiledNlp::objective_gradient(const double* x, double* grad) const {
  const double* in[] = {x, p_.data()};
  double* out[] = {grad};
  if (grad_jit_) {
    grad_jit_->eval(in, out);
  } else {
    grad_.eval(in, out);
  }
}

void CompiledNlp::constraints(const double* x, double* g) const {
  const double* in[] = {x, p_.data()};
  double* out[] = {g};
  if (g_jit_) {
    g_jit_->eval(in, out);
  } else {
    g_.eval(in, out);
  }
}

void CompiledNlp::jacobian_values(const double* x, double* values) const {
  const double* in[] = {x, p_.data()};
  double* out[] = {values};
  if (jac_jit_) {
    jac_jit_->eval(in, out);
  } else {
    jac_.eval(in, out);
  }
}

void CompiledNlp::hessian_values(const double* x, double sigma, const double* lambda,
                                 double* values) const {
  if (!has_hessian_) {
    throw std::logic_error("Nlp '" + nlp_.name() + "' was compiled without its Hessian");
  }
  const double* in[] = {x, p_.data(), &sigma, lambda};
  double* out[] = {values};
  if (hess_jit_) {
    hess_jit_->eval(in, out);
  } else {
    hess_.eval(in, out);
  }
}

double CompiledNlp::max_violation(const double* x) const {
  double worst = 0.0;
  for (int i = 0; i < n(); ++i) {
    if (std::isnan(x[i])) return kInfinity;
    worst = std::max({worst, nlp_.x_lower()[i] - x[i], x[i] - nlp_.x_upper()[i]});
  }
  std::vector<double> g(static_cast<std::size_t>(m()));
  constraints(x, g.data());
  for (int i = 0; i < m(); ++i) {
    worst = std::max({worst, nlp_.g_lower()[i] - g[i], g[i] - nlp_.g_upper()[i]});
    if (std::isnan(g[i])) return kInfinity;
  }
  return worst;
}

}  // namespace isac
