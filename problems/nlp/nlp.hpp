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
//  - Variables and parameters come in named blocks: `add_variables` / `add_parameters` return
//    a handle (VariableBlock, ParameterBlock: a name and an index range) by which a block is
//    read from a solution (`block.of(x)`) and set (`ParameterValues::set`,
//    `CompiledNlp::set`). Code that builds a problem from pieces never needs to know where a
//    piece's entries sit in the vectors (they keep construction order).
//
//     isac::Nlp nlp("fit");
//     const isac::VariableBlock w = nlp.add_variables("w", 3, -1.0, 1.0, 0.0);
//     const isac::ParameterBlock t = nlp.add_parameters("target", 2);
//     const std::vector<isac::expr::Expr> wx = nlp.expr(w), tx = nlp.expr(t);
//     nlp.minimize(square(wx[0] - tx[0]) + square(wx[1] - tx[1]) + square(wx[2]));
//     isac::CompiledNlp c(nlp);
//     c.set(t, {0.5, -0.25});                      // by handle, not by position
//     std::span<const double> w_star = w.of(x);    // the block's entries of a solution x
#pragma once

#include <initializer_list>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "isac/expr/codegen.hpp"
#include "isac/expr/function.hpp"

namespace isac {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// A handle to a block of an Nlp's variables: entries [first, first + size) of x.
struct VariableBlock {
  std::string name;
  int first = 0;
  int size = 0;
  // The block's entries of a full variable vector (throws std::out_of_range naming the block
  // when x is too short to hold it).
  std::span<const double> of(const std::vector<double>& x) const;
  std::span<double> of(std::vector<double>& x) const;
};

// A handle to a block of an Nlp's parameters: entries [first, first + size) of p.
struct ParameterBlock {
  std::string name;
  int first = 0;
  int size = 0;
};

// One entry of a variable block: its name (for reports), bounds and start value.
struct VariableSpec {
  std::string name;
  double lower = -std::numeric_limits<double>::infinity();
  double upper = std::numeric_limits<double>::infinity();
  double start = 0.0;
};

class ParameterValues;

class Nlp {
 public:
  explicit Nlp(std::string name = "nlp") : name_(std::move(name)) {}

  // A block of decision variables, one spec per entry.
  VariableBlock add_variables(const std::string& name, const std::vector<VariableSpec>& entries);
  // `size` variables with the same bounds and start, named name1, name2, ...
  VariableBlock add_variables(const std::string& name, int size, double lower, double upper,
                              double start);
  // A block of parameters, one entry name and default value each.
  ParameterBlock add_parameters(const std::string& name, const std::vector<std::string>& entries,
                                const std::vector<double>& defaults);
  // `size` parameters with default `value`, named name1, name2, ... (size 1: name).
  ParameterBlock add_parameters(const std::string& name, int size, double value = 0.0);
  // One variable / parameter: a block of size 1 whose entry has the block's name.
  expr::Expr add_variable(const std::string& name, double lower, double upper, double start);
  expr::Expr add_parameter(const std::string& name, double value);

  // The expressions of a block's entries (throws std::invalid_argument for a handle that is
  // not a block of this Nlp).
  std::vector<expr::Expr> expr(const VariableBlock& block) const;
  std::vector<expr::Expr> expr(const ParameterBlock& block) const;
  const std::vector<VariableBlock>& variable_blocks() const { return x_blocks_; }
  const std::vector<ParameterBlock>& parameter_blocks() const { return p_blocks_; }
  // The default parameter values, to be set by handle; and all defaults at once from them.
  ParameterValues parameter_values() const;
  void set_parameter_values(const ParameterValues& values);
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

 private:
  expr::Expr new_variable(const VariableSpec& spec);
  std::string name_;
  std::vector<expr::Expr> x_, p_, g_;
  expr::Expr objective_;
  std::vector<double> x_lower_, x_upper_, x_start_, p_values_, g_lower_, g_upper_;
  std::vector<std::string> g_names_;
  std::vector<VariableBlock> x_blocks_;   // in order of `first`, covering x
  std::vector<ParameterBlock> p_blocks_;  // in order of `first`, covering p
};

// Values of every parameter of an Nlp, set and read by block handle. `values()` is the full
// vector in the Nlp's order, as CompiledNlp::set_parameters and ScaProblem take it. A handle
// that is not a block of the Nlp the values were made from (same name and range), or a wrong
// number of values, throws std::invalid_argument naming the block. Copies are independent.
class ParameterValues {
 public:
  ParameterValues() = default;
  ParameterValues(std::string nlp_name, std::vector<ParameterBlock> blocks,
                  std::vector<double> values);

  void set(const ParameterBlock& block, std::span<const double> values);
  void set(const ParameterBlock& block, std::initializer_list<double> values) {
    set(block, std::span<const double>(values.begin(), values.size()));
  }
  std::span<const double> get(const ParameterBlock& block) const;
  const std::vector<double>& values() const { return values_; }
  const std::vector<ParameterBlock>& blocks() const { return blocks_; }
  const std::string& nlp_name() const { return nlp_name_; }

 private:
  std::string nlp_name_;
  std::vector<ParameterBlock> blocks_;  // in order of `first`
  std::vector<double> values_;
};

// Throws std::invalid_argument unless `block` is one of `blocks` (sorted by `first`): the
// same name, first and size. `what` names the owner in the message.
void check_block(const std::vector<ParameterBlock>& blocks, const ParameterBlock& block,
                 const std::string& what);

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

  // Current parameter values (start as the Nlp's defaults), in the Nlp's order.
  const std::vector<double>& parameters() const { return p_; }
  // The same, to be read by handle.
  ParameterValues parameter_values() const { return {nlp_.name(), nlp_.parameter_blocks(), p_}; }
  void set_parameters(const std::vector<double>& p);
  // Every parameter, from values made for this Nlp or one built the same way (the blocks must
  // match by name and range).
  void set_parameters(const ParameterValues& p);
  // One block by handle.
  void set(const ParameterBlock& block, std::span<const double> values);
  void set(const ParameterBlock& block, std::initializer_list<double> values) {
    set(block, std::span<const double>(values.begin(), values.size()));
  }
  // By position (kept for the scalar problems of tests): prefer set(block, values).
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
