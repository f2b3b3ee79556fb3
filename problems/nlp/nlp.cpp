#include "isac/problems/nlp/nlp.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace isac {

using expr::Expr;
using expr::Function;
using expr::FunctionOutput;

namespace {

std::string range_text(int first, int size) {
  // Appended piece by piece: "[" + std::to_string(...) trips GCC 12's -Wrestrict.
  std::string r(1, '[');
  r += std::to_string(first);
  r += ", ";
  r += std::to_string(first + size);
  r += ')';
  return r;
}

template <class Block>
void check_in(const std::vector<Block>& blocks, const Block& block, const std::string& what,
              const char* kind) {
  const auto it = std::lower_bound(blocks.begin(), blocks.end(), block.first,
                                   [](const Block& b, int first) { return b.first < first; });
  if (it == blocks.end() || it->first != block.first || it->size != block.size ||
      it->name != block.name) {
    throw std::invalid_argument(what + ": " + kind + " block '" + block.name + "' " +
                                range_text(block.first, block.size) + " is not one of its blocks");
  }
}

}  // namespace

std::span<const double> VariableBlock::of(const std::vector<double>& x) const {
  if (first < 0 || first + size > static_cast<int>(x.size())) {
    throw std::out_of_range("variable block '" + name + "' " + range_text(first, size) +
                            " lies outside a vector of " + std::to_string(x.size()) + " entries");
  }
  return {x.data() + first, static_cast<std::size_t>(size)};
}

std::span<double> VariableBlock::of(std::vector<double>& x) const {
  const std::span<const double> c = of(static_cast<const std::vector<double>&>(x));
  return {x.data() + (c.data() - x.data()), c.size()};
}

void check_block(const std::vector<ParameterBlock>& blocks, const ParameterBlock& block,
                 const std::string& what) {
  check_in(blocks, block, what, "parameter");
}

Expr Nlp::new_variable(const VariableSpec& v) {
  if (!(v.lower <= v.upper)) {
    throw std::invalid_argument("Nlp '" + name_ + "': variable '" + v.name + "' has lower bound " +
                                std::to_string(v.lower) + " above its upper bound " +
                                std::to_string(v.upper));
  }
  x_.push_back(Expr::variable(v.name));
  x_lower_.push_back(v.lower);
  x_upper_.push_back(v.upper);
  x_start_.push_back(v.start);
  return x_.back();
}

VariableBlock Nlp::add_variables(const std::string& name,
                                 const std::vector<VariableSpec>& entries) {
  VariableBlock b{name, n_variables(), static_cast<int>(entries.size())};
  for (const VariableSpec& v : entries) new_variable(v);
  x_blocks_.push_back(b);
  return b;
}

VariableBlock Nlp::add_variables(const std::string& name, int size, double lower, double upper,
                                 double start) {
  std::vector<VariableSpec> entries;
  for (int i = 0; i < size; ++i)
    entries.push_back({name + std::to_string(i + 1), lower, upper, start});
  return add_variables(name, entries);
}

ParameterBlock Nlp::add_parameters(const std::string& name, const std::vector<std::string>& entries,
                                   const std::vector<double>& defaults) {
  if (entries.size() != defaults.size()) {
    throw std::invalid_argument("Nlp '" + name_ + "': parameter block '" + name + "' has " +
                                std::to_string(entries.size()) + " names but " +
                                std::to_string(defaults.size()) + " default values");
  }
  ParameterBlock b{name, n_parameters(), static_cast<int>(entries.size())};
  for (std::size_t i = 0; i < entries.size(); ++i) {
    p_.push_back(Expr::parameter(entries[i]));
    p_values_.push_back(defaults[i]);
  }
  p_blocks_.push_back(b);
  return b;
}

ParameterBlock Nlp::add_parameters(const std::string& name, int size, double value) {
  std::vector<std::string> entries;
  for (int i = 0; i < size; ++i) entries.push_back(size == 1 ? name : name + std::to_string(i + 1));
  return add_parameters(name, entries, std::vector<double>(static_cast<std::size_t>(size), value));
}

Expr Nlp::add_variable(const std::string& name, double lower, double upper, double start) {
  return expr(add_variables(name, {{name, lower, upper, start}})).front();
}

Expr Nlp::add_parameter(const std::string& name, double value) {
  return expr(add_parameters(name, {name}, {value})).front();
}

std::vector<Expr> Nlp::expr(const VariableBlock& block) const {
  check_in(x_blocks_, block, "Nlp '" + name_ + "'", "variable");
  return {x_.begin() + block.first, x_.begin() + block.first + block.size};
}

std::vector<Expr> Nlp::expr(const ParameterBlock& block) const {
  check_in(p_blocks_, block, "Nlp '" + name_ + "'", "parameter");
  return {p_.begin() + block.first, p_.begin() + block.first + block.size};
}

ParameterValues Nlp::parameter_values() const { return {name_, p_blocks_, p_values_}; }

void Nlp::set_parameter_values(const ParameterValues& values) {
  for (const ParameterBlock& b : values.blocks())
    check_in(p_blocks_, b, "Nlp '" + name_ + "'", "parameter");
  if (values.values().size() != p_values_.size()) {
    throw std::invalid_argument("Nlp '" + name_ + "' has " + std::to_string(p_values_.size()) +
                                " parameters, the values of '" + values.nlp_name() + "' " +
                                std::to_string(values.values().size()));
  }
  p_values_ = values.values();
}

ParameterValues::ParameterValues(std::string nlp_name, std::vector<ParameterBlock> blocks,
                                 std::vector<double> values)
    : nlp_name_(std::move(nlp_name)), blocks_(std::move(blocks)), values_(std::move(values)) {}

void ParameterValues::set(const ParameterBlock& block, std::span<const double> values) {
  check_in(blocks_, block, "parameters of Nlp '" + nlp_name_ + "'", "parameter");
  if (values.size() != static_cast<std::size_t>(block.size)) {
    throw std::invalid_argument("parameters of Nlp '" + nlp_name_ + "': block '" + block.name +
                                "' has " + std::to_string(block.size) + " entries, got " +
                                std::to_string(values.size()) + " values");
  }
  std::copy(values.begin(), values.end(), values_.begin() + block.first);
}

std::span<const double> ParameterValues::get(const ParameterBlock& block) const {
  check_in(blocks_, block, "parameters of Nlp '" + nlp_name_ + "'", "parameter");
  return {values_.data() + block.first, static_cast<std::size_t>(block.size)};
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

void CompiledNlp::set_parameters(const ParameterValues& p) {
  for (const ParameterBlock& b : p.blocks()) {
    check_block(nlp_.parameter_blocks(), b, "Nlp '" + nlp_.name() + "'");
  }
  set_parameters(p.values());
}

void CompiledNlp::set(const ParameterBlock& block, std::span<const double> values) {
  check_block(nlp_.parameter_blocks(), block, "Nlp '" + nlp_.name() + "'");
  if (values.size() != static_cast<std::size_t>(block.size)) {
    throw std::invalid_argument("Nlp '" + nlp_.name() + "': parameter block '" + block.name +
                                "' has " + std::to_string(block.size) + " entries, got " +
                                std::to_string(values.size()) + " values");
  }
  std::copy(values.begin(), values.end(), p_.begin() + block.first);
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
