#include "isac/solvers/nlopt_solver.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <exception>
#include <stdexcept>

#ifndef ISAC_HAVE_NLOPT
#define ISAC_HAVE_NLOPT 0
#endif
#if ISAC_HAVE_NLOPT
#include <nlopt.hpp>
#endif

namespace isac {
namespace {

struct Algorithm {
  const char* name;
  bool equalities;        // takes equality constraints
  double constraint_tol;  // the default constraint_tolerance
};
// MMA and CCSAQ approach the boundary from outside and stop with violations of 1e-7 to 2e-6
// (HS043, HS076 at tolerance 1e-8): their default constraint tolerance is 1e-5.
constexpr Algorithm kAlgorithms[] = {{"nlopt-slsqp", true, 1e-8},
                                     {"nlopt-mma", false, 1e-5},
                                     {"nlopt-ccsaq", false, 1e-5},
                                     {"nlopt-auglag", true, 1e-8}};

const Algorithm* find_algorithm(const std::string& name) {
  for (const Algorithm& a : kAlgorithms) {
    if (name == a.name) return &a;
  }
  return nullptr;
}

#if ISAC_HAVE_NLOPT
// A number option (an int is accepted), or the fallback when not given; throws naming the
// option for a string.
double number(const SolverOptions& options, const std::string& name, double fallback) {
  const auto it = options.find(name);
  if (it == options.end()) return fallback;
  if (const auto* d = std::get_if<double>(&it->second)) return *d;
  if (const auto* i = std::get_if<int>(&it->second)) return *i;
  throw std::invalid_argument("option '" + name + "' takes a number");
}

#endif

}  // namespace

bool nlopt_available() { return ISAC_HAVE_NLOPT != 0; }

const std::vector<std::string>& NloptSolver::own_option_names() {
  static const std::vector<std::string> names = {"xtol_rel", "ftol_rel", "ftol_abs", "max_time_s"};
  return names;
}

NloptSolver::NloptSolver(std::string name, SolverOptions options)
    : name_(std::move(name)), options_(std::move(options)) {
  if (!nlopt_available()) {
    throw std::invalid_argument("solver '" + name_ +
                                "': this build has no NLopt (ISAC_WITH_NLOPT)");
  }
  if (!find_algorithm(name_)) {
    throw std::invalid_argument("NloptSolver: unknown algorithm '" + name_ +
                                "'; valid: nlopt-slsqp, nlopt-mma, nlopt-ccsaq, nlopt-auglag");
  }
}

#if ISAC_HAVE_NLOPT
namespace {

// The c(x) <= 0 / h(x) = 0 view of a CompiledNlp: each split row is sign (g_i - bound).
struct SplitRow {
  int index;
  double sign;
  double bound;
};

class Problem {
 public:
  Problem(const CompiledNlp& nlp, double scale) : nlp_(nlp), scale_(scale) {
    const Nlp& p = nlp.nlp();
    for (int i = 0; i < nlp.m(); ++i) {
      const double lo = p.g_lower()[i], up = p.g_upper()[i];
      if (lo == up) {
        eq_.push_back({i, 1.0, up});
      } else {
        if (std::isfinite(up)) ineq_.push_back({i, 1.0, up});
        if (std::isfinite(lo)) ineq_.push_back({i, -1.0, lo});
      }
    }
    g_.resize(static_cast<std::size_t>(nlp.m()));
    jac_.resize(static_cast<std::size_t>(nlp.jacobian_nnz()));
  }

  const std::vector<SplitRow>& inequalities() const { return ineq_; }
  const std::vector<SplitRow>& equalities() const { return eq_; }
  EvaluationCounts counts;
  double evaluation_s = 0.0;
  std::string error;  // what an evaluation threw (the solve is then stopped)

  static double objective(unsigned n, const double* x, double* grad, void* data) {
    auto* self = static_cast<Problem*>(data);
    return self->guarded([&] {
      ++self->counts.objective;
      const double f = self->nlp_.objective(x);
      if (grad) {
        ++self->counts.gradient;
        self->nlp_.objective_gradient(x, grad);
        for (unsigned j = 0; j < n; ++j) grad[j] *= self->scale_;
      }
      return self->scale_ * f;
    });
  }

  static void inequality(unsigned m, double* c, unsigned n, const double* x, double* grad,
                         void* data) {
    auto* self = static_cast<Problem*>(data);
    self->guarded([&] { return self->rows(self->ineq_, m, c, n, x, grad); });
  }

  static void equality(unsigned m, double* c, unsigned n, const double* x, double* grad,
                       void* data) {
    auto* self = static_cast<Problem*>(data);
    self->guarded([&] { return self->rows(self->eq_, m, c, n, x, grad); });
  }

 private:
  template <class F>
  double guarded(F f) {
    const auto t0 = std::chrono::steady_clock::now();
    double value = 0.0;
    try {
      value = f();
    } catch (const std::exception& e) {
      error = e.what();
      evaluation_s += seconds_since(t0);
      throw nlopt::forced_stop();
    }
    evaluation_s += seconds_since(t0);
    return value;
  }

  static double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }

  // The split rows' values and (dense, row-major m x n) gradients.
  double rows(const std::vector<SplitRow>& split, unsigned m, double* c, unsigned n,
              const double* x, double* grad) {
    ++counts.constraints;
    nlp_.constraints(x, g_.data());
    for (unsigned k = 0; k < m; ++k) {
      const SplitRow& r = split[k];
      c[k] = r.sign * (g_[static_cast<std::size_t>(r.index)] - r.bound);
    }
    if (grad) {
      ++counts.jacobian;
      nlp_.jacobian_values(x, jac_.data());
      std::fill(grad, grad + static_cast<std::size_t>(m) * n, 0.0);
      // Split rows are few per constraint (at most two): map each constraint to them.
      row_of_.assign(static_cast<std::size_t>(nlp_.m()), {-1, -1});
      for (unsigned k = 0; k < m; ++k) {
        auto& slots = row_of_[static_cast<std::size_t>(split[k].index)];
        (slots[0] < 0 ? slots[0] : slots[1]) = static_cast<int>(k);
      }
      const std::vector<int>& rows = nlp_.jacobian_rows();
      const std::vector<int>& cols = nlp_.jacobian_cols();
      for (std::size_t e = 0; e < jac_.size(); ++e) {
        for (const int k : row_of_[static_cast<std::size_t>(rows[e])]) {
          if (k < 0) continue;
          grad[static_cast<std::size_t>(k) * n + static_cast<std::size_t>(cols[e])] =
              split[static_cast<std::size_t>(k)].sign * jac_[e];
        }
      }
    }
    return 0.0;
  }

  const CompiledNlp& nlp_;
  double scale_;
  std::vector<SplitRow> ineq_, eq_;
  std::vector<double> g_, jac_;
  std::vector<std::array<int, 2>> row_of_;
};

std::string result_name(nlopt::result r) {
  switch (r) {
    case nlopt::SUCCESS:
      return "NLOPT_SUCCESS";
    case nlopt::STOPVAL_REACHED:
      return "NLOPT_STOPVAL_REACHED";
    case nlopt::FTOL_REACHED:
      return "NLOPT_FTOL_REACHED";
    case nlopt::XTOL_REACHED:
      return "NLOPT_XTOL_REACHED";
    case nlopt::MAXEVAL_REACHED:
      return "NLOPT_MAXEVAL_REACHED";
    case nlopt::MAXTIME_REACHED:
      return "NLOPT_MAXTIME_REACHED";
    case nlopt::FAILURE:
      return "NLOPT_FAILURE";
    case nlopt::INVALID_ARGS:
      return "NLOPT_INVALID_ARGS";
    case nlopt::OUT_OF_MEMORY:
      return "NLOPT_OUT_OF_MEMORY";
    case nlopt::ROUNDOFF_LIMITED:
      return "NLOPT_ROUNDOFF_LIMITED";
    case nlopt::FORCED_STOP:
      return "NLOPT_FORCED_STOP";
    default:
      return "NLOPT_RESULT_" + std::to_string(static_cast<int>(r));
  }
}

nlopt::algorithm algorithm_of(const std::string& name) {
  if (name == "nlopt-slsqp") return nlopt::LD_SLSQP;
  if (name == "nlopt-mma") return nlopt::LD_MMA;
  if (name == "nlopt-ccsaq") return nlopt::LD_CCSAQ;
  return nlopt::AUGLAG;
}

}  // namespace

SolveResult NloptSolver::solve_request(const CompiledNlp& nlp, const SolveRequest& request) const {
  std::vector<double> x = request.start.x.empty() ? nlp.nlp().x_start() : request.start.x;
  if (static_cast<int>(x.size()) != nlp.n()) {
    throw std::invalid_argument(name_ + ": the start point has " + std::to_string(x.size()) +
                                " entries, but Nlp '" + nlp.nlp().name() + "' has " +
                                std::to_string(nlp.n()) + " variables");
  }
  check_warm_start(nlp, request.start, name_, true);
  const Nlp& p = nlp.nlp();
  for (int i = 0; i < nlp.n(); ++i) x[i] = std::clamp(x[i], p.x_lower()[i], p.x_upper()[i]);

  SolveResult result;
  const auto t0 = std::chrono::steady_clock::now();
  const auto finish = [&](std::string status) {
    result.status = std::move(status);
    result.x = x;
    result.objective = nlp.objective(x.data());
    result.max_violation = nlp.max_violation(x.data());
    result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return result;
  };
  double tolerance = 0.0, constraint_tol = 0.0, max_evals = 0.0;
  try {
    tolerance = number(options_, "tolerance", 1e-8);
    constraint_tol =
        number(options_, "constraint_tolerance", find_algorithm(name_)->constraint_tol);
    max_evals = number(options_, "max_iterations", 10000);
    for (const std::string& o : own_option_names()) number(options_, o, 0.0);
  } catch (const std::invalid_argument& e) {
    return finish(std::string("Invalid_Option: ") + e.what());
  }
  const double scale = request.hints.objective_scale > 0.0 ? request.hints.objective_scale : 1.0;
  Problem problem(nlp, scale);
  const Algorithm& algorithm = *find_algorithm(name_);
  if (!algorithm.equalities && !problem.equalities().empty()) {
    return finish("Invalid_Problem: " + name_ + " takes no equality constraints, and Nlp '" +
                  p.name() + "' has " + std::to_string(problem.equalities().size()) +
                  " (the first: '" +
                  p.constraint_names()[static_cast<std::size_t>(problem.equalities()[0].index)] +
                  "'); use nlopt-slsqp, nlopt-auglag or ipopt");
  }
  const auto n = static_cast<unsigned>(nlp.n());
  nlopt::opt opt(algorithm_of(name_), n);
  std::vector<double> lower(p.x_lower()), upper(p.x_upper());
  for (double& l : lower) l = std::isfinite(l) ? l : -HUGE_VAL;
  for (double& u : upper) u = std::isfinite(u) ? u : HUGE_VAL;
  const auto configure = [&](nlopt::opt& o) {
    o.set_lower_bounds(lower);
    o.set_upper_bounds(upper);
    o.set_ftol_rel(number(options_, "ftol_rel", tolerance));
    o.set_xtol_rel(number(options_, "xtol_rel", tolerance));
    if (options_.count("ftol_abs")) o.set_ftol_abs(number(options_, "ftol_abs", 0.0));
  };
  configure(opt);
  opt.set_maxeval(static_cast<int>(std::min(max_evals, 2e9)));
  if (options_.count("max_time_s")) opt.set_maxtime(number(options_, "max_time_s", 0.0));
  if (name_ == "nlopt-auglag") {
    nlopt::opt local(nlopt::LD_LBFGS, n);
    configure(local);
    opt.set_local_optimizer(local);
  }
  opt.set_min_objective(&Problem::objective, &problem);
  if (!problem.inequalities().empty()) {
    opt.add_inequality_mconstraint(
        &Problem::inequality, &problem,
        std::vector<double>(problem.inequalities().size(), constraint_tol));
  }
  if (!problem.equalities().empty()) {
    opt.add_equality_mconstraint(&Problem::equality, &problem,
                                 std::vector<double>(problem.equalities().size(), constraint_tol));
  }

  std::string status;
  bool normal_stop = false;
  double f = 0.0;
  try {
    const nlopt::result r = opt.optimize(x, f);
    status = result_name(r);
    normal_stop = r == nlopt::SUCCESS || r == nlopt::FTOL_REACHED || r == nlopt::XTOL_REACHED ||
                  r == nlopt::STOPVAL_REACHED;
  } catch (const nlopt::roundoff_limited&) {
    status = result_name(nlopt::ROUNDOFF_LIMITED);
  } catch (const nlopt::forced_stop&) {
    status = result_name(nlopt::FORCED_STOP) + ": " + problem.error;
  } catch (const std::bad_alloc&) {
    status = result_name(nlopt::OUT_OF_MEMORY);
  } catch (const std::invalid_argument& e) {
    status = result_name(nlopt::INVALID_ARGS) + ": " + e.what();
  } catch (const std::exception& e) {
    status = result_name(nlopt::FAILURE) + ": " + e.what();
  }
  result.iterations = opt.get_numevals();
  result.evaluations = problem.counts;
  result.evaluation_s = problem.evaluation_s;
  try {
    finish(status);
  } catch (const std::exception& e) {
    result.objective = std::nan("");
    result.max_violation = kInfinity;
  }
  const bool feasible = result.max_violation <= constraint_tol;
  if (normal_stop && !feasible) {
    result.status += " (infeasible: max violation " + std::to_string(result.max_violation) + ")";
  }
  result.success = normal_stop && feasible;
  return result;
}

#else

SolveResult NloptSolver::solve_request(const CompiledNlp&, const SolveRequest&) const {
  throw std::logic_error("NloptSolver without NLopt");  // the constructor refuses first
}

#endif

}  // namespace isac
