// Nlp: a nonlinear program written with expr/, and CompiledNlp: its compiled derivatives.
//
//   minimise    f(x; p)
//   subject to  g_lower <= g(x; p) <= g_upper,   x_lower <= x <= x_upper
//
// Contract
//  - An Nlp is symbolic and cheap to copy. Parameters p are inputs of the compiled functions:
//    changing a parameter value (a target estimate, a linearisation point) never rebuilds or
//    recompiles anything. Use +-kInfinity for absent bounds.
//  - CompiledNlp derives and compiles, once, f, grad f, g, the sparse Jacobian of g and the
//    lower triangle (row >= col) of the Hessian of the Lagrangian sigma f + lambda^T g, with
//    their structures. Index arrays are 0-based, in the order of `jacobian_rows/cols` and
//    `hessian_rows/cols`; value arrays follow that order.
//  - A CompiledNlp evaluates with internal work vectors: use one per thread (copies are
//    independent).
#pragma once

#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "isac/expr/codegen.hpp"
#include "isac/expr/function.hpp"

namespace isac {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

class Nlp {
 public:
  explicit Nlp(std::string name = "nlp") : name_(std::move(name)) {}

  // Decision variables with bounds and a start value.
  expr::Expr add_variable(const std::string& name, double lower, double upper, double start);
  // Parameters with a default value.
  expr::Expr add_parameter(const std::string& name, double value);
  // A constraint lower <= g <= upper (equal bounds: an equality). The name is for reports.
  void add_constraint(const expr::Expr& g, double lower, double upper, std::string name = "");
  void minimize(const expr::Expr& f) { objective_ = f; }

  const std::string& name() const { return name_; }
  int n_variables() const { return static_cast<int>(x_.size()); }
  int n_parameters() const { return static_cast<int>(p_.size()); }
  int n_constraints() const { return static_cast<int>(g_.size()); }
  const std::vector<expr::Expr>& variables() const { return x_; }
  const std::vector<expr::Expr>& parameters() const { return p_; }
  const std::vector<expr::Expr>& constraints() const { return g_; }
  const expr::Expr& objective() const { return objective_; }
  const std::vector<double>& x_lower() const { return x_lower_; }
  const std::vector<double>& x_upper() const { return x_upper_; }
  const std::vector<double>& x_start() const { return x_start_; }
  const std::vector<double>& p_values() const { return p_values_; }
  const std::vector<double>& g_lower() const { return g_lower_; }
  const std::vector<double>& g_upper() const { return g_upper_; }
  const std::vector<std::string>& constraint_names() const { return g_names_; }
  std::vector<double>& x_start() { return x_start_; }
  std::vector<double>& p_values() { return p_values_; }

 private:
  std::string name_;
  std::vector<expr::Expr> x_, p_, g_;
  expr::Expr objective_;
  std::vector<double> x_lower_, x_upper_, x_start_, p_values_, g_lower_, g_upper_;
  std::vector<std::string> g_names_;
};

struct CompileOptions {
  bool hessian = true;  // false: no Hessian (for limited-memory quasi-Newton solvers)
  // true: also generate C for every function, compile it at run time and evaluate through it
  // (expr/codegen.hpp): several times faster per evaluation, seconds of compilation for large
  // Hessians. Needs a C compiler on the machine at run time.
  bool jit = false;
};

class CompiledNlp {
 public:
  explicit CompiledNlp(const Nlp& nlp, CompileOptions options = {});

  const Nlp& nlp() const { return nlp_; }
  int n() const { return nlp_.n_variables(); }
  int m() const { return nlp_.n_constraints(); }
  bool has_hessian() const { return has_hessian_; }

  // Current parameter values (start as the Nlp's defaults).
  const std::vector<double>& parameters() const { return p_; }
  void set_parameters(const std::vector<double>& p);
  void set_parameter(int index, double value);

  double objective(const double* x) const;
  void objective_gradient(const double* x, double* grad) const;
  void constraints(const double* x, double* g) const;
  void jacobian_values(const double* x, double* values) const;
  void hessian_values(const double* x, double sigma, const double* lambda, double* values) const;

  const std::vector<int>& jacobian_rows() const { return jac_.output_rows(0); }
  const std::vector<int>& jacobian_cols() const { return jac_.output_cols(0); }
  // Empty when compiled without the Hessian.
  const std::vector<int>& hessian_rows() const {
    return has_hessian_ ? hess_.output_rows(0) : no_entries_;
  }
  const std::vector<int>& hessian_cols() const {
    return has_hessian_ ? hess_.output_cols(0) : no_entries_;
  }
  int jacobian_nnz() const { return static_cast<int>(jacobian_rows().size()); }
  int hessian_nnz() const { return has_hessian_ ? static_cast<int>(hessian_rows().size()) : 0; }

  // The compiled functions, for inspection and for the derivative checker. Inputs: "x", "p",
  // and for the Hessian also "sigma" (1 entry) and "lambda" (m entries).
  const expr::Function& objective_function() const { return f_; }
  const expr::Function& gradient_function() const { return grad_; }
  const expr::Function& constraint_function() const { return g_; }
  const expr::Function& jacobian_function() const { return jac_; }
  const expr::Function& hessian_function() const { return hess_; }

  // Largest violation of the constraint and variable bounds at x (0 when feasible).
  double max_violation(const double* x) const;

 private:
  Nlp nlp_;
  std::vector<double> p_;
  bool has_hessian_ = false;
  expr::Function f_, grad_, g_, jac_, hess_;
  // Generated code for the same functions when compiled with jit (shared: immutable).
  std::shared_ptr<const expr::JitFunction> f_jit_, grad_jit_, g_jit_, jac_jit_, hess_jit_;
  std::vector<int> no_entries_;
};

}  // namespace isac
