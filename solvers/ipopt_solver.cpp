#include "isac/solvers/ipopt_solver.hpp"

#include "isac/solvers/allocator_tuning.hpp"

// Ipopt 3.11's headers need this (pkg-config ipopt passes it too; kept for hand builds).
#ifndef HAVE_CSTDDEF
#define HAVE_CSTDDEF
#endif
#include <coin/IpIpoptApplication.hpp>
#include <coin/IpIpoptData.hpp>
#include <coin/IpTNLP.hpp>
#include <coin/IpTimingStatistics.hpp>

#include <coin/HSLLoader.h>

#ifdef ISAC_HAVE_LDL_KKT
#include "isac/solvers/ldl_kkt/ldl_kkt.h"
#endif

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <mutex>
#include <optional>
#include <shared_mutex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>

namespace isac {
namespace {

using Ipopt::Index;
using Ipopt::Number;

// What may run at once (see the header). Ipopt 3.11 + sequential MUMPS is not thread-safe:
// without a lock, two threads solving HS071 with MUMPS abort in MUMPS ("Attempt to DEALLOCATE
// unallocated 'load_flops'" in dmumps_load.F) or segfault, in 10 runs out of 10. HSL's MA27/MA57
// keep state in COMMON blocks, and Ipopt's HSL loader (LSL_loadHSL) rewrites process-wide
// function pointers. So every solve that does not run on the project's factorisation holds
// this lock exclusively; solves on the project's factorisation (reentrant: ldl_kkt.h) hold it
// shared and run concurrently with each other.
std::shared_mutex& ipopt_mutex() {
  static std::shared_mutex mutex;
  return mutex;
}

// Ipopt's registered options (every option's name, type, range and default), made once per
// thread. IpoptApplication's default constructor registers all of them anew
// (RegisterAllIpoptOptions, and as much again to free them: 6.7% of an SCA mission, once per
// inner solve; measured in docs/PERFORMANCE.md); nothing writes to them afterwards, so the
// applications of a thread share one set through Ipopt's own three-argument constructor. Per
// thread, not per process: Ipopt's reference counts (ReferencedObject) are plain integers, and
// two threads copying SmartPtrs to one RegisteredOptions (or to its RegisteredOption entries,
// which GetOption returns) would race on them.
Ipopt::SmartPtr<Ipopt::RegisteredOptions> registered_options() {
  thread_local const Ipopt::SmartPtr<Ipopt::RegisteredOptions> options = [] {
    // RegisterAllIpoptOptions bumps a static counter (RegisteredOption::next_counter_).
    static std::mutex registering;
    const std::lock_guard<std::mutex> lock(registering);
    const Ipopt::SmartPtr<Ipopt::IpoptApplication> app = new Ipopt::IpoptApplication(false);
    return app->RegOptions();
  }();
  return options;
}

// What IpoptApplication(console) makes (a journalist, with a console journal when asked for;
// an options list on the registered options), on the shared registered options.
Ipopt::SmartPtr<Ipopt::IpoptApplication> new_application(bool console) {
  const Ipopt::SmartPtr<Ipopt::Journalist> journalist = new Ipopt::Journalist();
  if (console) {
    const Ipopt::SmartPtr<Ipopt::Journal> out =
        journalist->AddFileJournal("console", "stdout", Ipopt::J_ITERSUMMARY);
    out->SetPrintLevel(Ipopt::J_DBG, Ipopt::J_NONE);
  }
  const Ipopt::SmartPtr<Ipopt::OptionsList> options = new Ipopt::OptionsList();
  options->SetJournalist(journalist);
  options->SetRegisteredOptions(registered_options());
  return new Ipopt::IpoptApplication(registered_options(), options, journalist);
}

// Every ApplicationReturnStatus of Ipopt 3.11 under its own name.
constexpr std::pair<Ipopt::ApplicationReturnStatus, const char*> kStatusNames[] = {
    {Ipopt::Solve_Succeeded, "Solve_Succeeded"},
    {Ipopt::Solved_To_Acceptable_Level, "Solved_To_Acceptable_Level"},
    {Ipopt::Infeasible_Problem_Detected, "Infeasible_Problem_Detected"},
    {Ipopt::Search_Direction_Becomes_Too_Small, "Search_Direction_Becomes_Too_Small"},
    {Ipopt::Diverging_Iterates, "Diverging_Iterates"},
    {Ipopt::User_Requested_Stop, "User_Requested_Stop"},
    {Ipopt::Feasible_Point_Found, "Feasible_Point_Found"},
    {Ipopt::Maximum_Iterations_Exceeded, "Maximum_Iterations_Exceeded"},
    {Ipopt::Restoration_Failed, "Restoration_Failed"},
    {Ipopt::Error_In_Step_Computation, "Error_In_Step_Computation"},
    {Ipopt::Maximum_CpuTime_Exceeded, "Maximum_CpuTime_Exceeded"},
    {Ipopt::Not_Enough_Degrees_Of_Freedom, "Not_Enough_Degrees_Of_Freedom"},
    {Ipopt::Invalid_Problem_Definition, "Invalid_Problem_Definition"},
    {Ipopt::Invalid_Option, "Invalid_Option"},
    {Ipopt::Invalid_Number_Detected, "Invalid_Number_Detected"},
    {Ipopt::Unrecoverable_Exception, "Unrecoverable_Exception"},
    {Ipopt::NonIpopt_Exception_Thrown, "NonIpopt_Exception_Thrown"},
    {Ipopt::Insufficient_Memory, "Insufficient_Memory"},
    {Ipopt::Internal_Error, "Internal_Error"},
};

std::string status_name(Ipopt::ApplicationReturnStatus status) {
  for (const auto& [code, name] : kStatusNames) {
    if (code == status) return name;
  }
  return "Unknown_Status_" + std::to_string(static_cast<int>(status));
}

std::string value_text(const OptionValue& value) {
  std::ostringstream os;
  std::visit(
      [&os](const auto& v) {
        if constexpr (std::is_same_v<std::decay_t<decltype(v)>, std::string>) {
          os << '"' << v << '"';
        } else {
          os << v;
        }
      },
      value);
  return os.str();
}

// Sets one option; returns why it was rejected, or "" when Ipopt took it.
std::string set_option(Ipopt::IpoptApplication& app, const std::string& name,
                       const OptionValue& value) {
  const Ipopt::SmartPtr<const Ipopt::RegisteredOption> reg = app.RegOptions()->GetOption(name);
  if (Ipopt::IsNull(reg)) return "'" + name + "' is not an Ipopt option";
  const std::string setting = name + " = " + value_text(value);
  bool ok = false;
  switch (reg->Type()) {
    case Ipopt::OT_Integer: {
      const auto* i = std::get_if<int>(&value);
      const auto* d = std::get_if<double>(&value);
      if (i) {
        ok = app.Options()->SetIntegerValue(name, *i);
      } else if (d && std::nearbyint(*d) == *d && std::abs(*d) < 2e9) {
        ok = app.Options()->SetIntegerValue(name, static_cast<Index>(*d));
      } else {
        return setting + ": option '" + name + "' takes an integer";
      }
      break;
    }
    case Ipopt::OT_Number: {
      if (const auto* i = std::get_if<int>(&value)) {
        ok = app.Options()->SetNumericValue(name, *i);
      } else if (const auto* d = std::get_if<double>(&value)) {
        ok = app.Options()->SetNumericValue(name, *d);
      } else {
        return setting + ": option '" + name + "' takes a number";
      }
      break;
    }
    case Ipopt::OT_String: {
      const auto* s = std::get_if<std::string>(&value);
      if (!s) return setting + ": option '" + name + "' takes a string";
      ok = app.Options()->SetStringValue(name, *s);
      if (!ok) {
        std::string valid;
        for (const auto& entry : reg->GetValidStrings()) {
          valid += (valid.empty() ? "" : ", ") + entry.value_;
        }
        return setting + ": not one of the valid values (" + valid + ")";
      }
      break;
    }
    default:
      break;
  }
  return ok ? "" : setting + ": value out of the option's range";
}

// The names every registered solver takes (solver_registry.hpp), and Ipopt's for each.
constexpr std::pair<const char*, const char*> kGenericNames[] = {
    {"tolerance", "tol"},
    {"constraint_tolerance", "constr_viol_tol"},
    {"max_iterations", "max_iter"},
};

// How Ipopt reaches the project's factorisation. Ipopt 3.11 has no option naming a linear
// solver library (3.14's hsllib does not exist here) and its installed headers have no custom
// linear-solver interface; what it does install is HSLLoader.h, whose LSL_setMA27 hands its MA27
// interface the four MA27 routines as function pointers, and whose LSL_isMA27available then
// tells Ipopt's algorithm builder not to dlopen libhsl.so. So the project's library keeps its own
// name (libisac_ldl_kkt.so, linked by this library like any other) and its own symbol names, and
// Ipopt gets its routines through that documented call: no file or symbol of the project
// answers to HSL's names. The pointers are process-wide, so they are set only for the solves
// that run on the factorisation (which hold ipopt_mutex() shared, so nothing else runs that
// could change them), and cleared again when a solve holding it exclusively starts: with them
// cleared, linear_solver "ma27" (or ma57, ma86, ma97, mc19 scaling) finds a real HSL by Ipopt's
// own route, LSL_loadHSL("libhsl.so"), exactly as in a program without this project.
std::mutex& loader_mutex() {
  static std::mutex mutex;
  return mutex;
}
bool ldl_kkt_routines_set = false;  // guarded by loader_mutex()

bool ldl_kkt_loaded() {
#ifdef ISAC_HAVE_LDL_KKT
  return isac_ldl_kkt_version() >= 3;
#else
  return false;
#endif
}

// Called with ipopt_mutex() held shared.
void hand_ldl_kkt_to_ipopt() {
#ifdef ISAC_HAVE_LDL_KKT
  const std::lock_guard<std::mutex> lock(loader_mutex());
  if (ldl_kkt_routines_set) return;
  LSL_setMA27(&isac_ldl_kkt_ma27ad, &isac_ldl_kkt_ma27bd, &isac_ldl_kkt_ma27cd,
              &isac_ldl_kkt_ma27id);
  ldl_kkt_routines_set = true;
#endif
}

// Called with ipopt_mutex() held exclusively.
void take_ldl_kkt_from_ipopt() {
  const std::lock_guard<std::mutex> lock(loader_mutex());
  if (!ldl_kkt_routines_set) return;
  LSL_setMA27(nullptr, nullptr, nullptr, nullptr);
  ldl_kkt_routines_set = false;
}

// Ipopt reports an HSL solver it cannot load as a bare Invalid_Option (its message goes to the
// journal, which is silent): say which library it looked for. Called with ipopt_mutex() held.
void explain_missing_hsl(const SolverOptions& options, std::string& status) {
  const auto it = options.find("linear_solver");
  const auto* name = it == options.end() ? nullptr : std::get_if<std::string>(&it->second);
  if (!name || name->size() != 4 || name->rfind("ma", 0) != 0 || LSL_isHSLLoaded()) return;
  status += ": linear_solver = \"" + *name + "\" needs HSL, which Ipopt loads from " +
            std::string(LSL_HSLLibraryName()) +
            " on the library path (not found); \"ldl\" (the project's factorisation) and "
            "\"mumps\" need none";
}

// The factorisation's counters of the calling thread (zero without it).
struct LdlCounters {
  long long factorisations = 0, inaccurate_solves = 0, last_inaccurate = 0;
};
LdlCounters ldl_counters() {
  LdlCounters c;
#ifdef ISAC_HAVE_LDL_KKT
  isac_ldl_kkt_counters raw{};
  isac_ldl_kkt_thread_counters(&raw);
  c.factorisations = raw.factorisations;
  c.inaccurate_solves = raw.inaccurate_solves;
  c.last_inaccurate = raw.last_inaccurate;
#endif
  return c;
}

std::atomic<long long> retries_after_failure{0};
std::atomic<long long> retries_after_inaccurate_success{0};
thread_local IpoptSolver::MumpsRetries thread_retries;

// The order of Ipopt's KKT system for `nlp` (at most: Ipopt removes fixed variables): x, a
// slack per inequality, a multiplier per constraint.
int kkt_rows(const CompiledNlp& nlp) {
  const Nlp& p = nlp.nlp();
  int inequalities = 0;
  for (int i = 0; i < nlp.m(); ++i) inequalities += p.g_lower()[i] != p.g_upper()[i];
  return nlp.n() + nlp.m() + inequalities;
}
// The largest KKT system "ldl" puts on the project's factorisation: its dense limit
// (kDenseLimit in ldl_kkt.cpp), so that every system has the dense Bunch-Kaufman fallback.
constexpr int kLdlMaxKktRows = 1000;

constexpr double kLdlPivotThreshold = 1e-8;
constexpr double kLdlPivotThresholdMax = 1e-4;

// linear_solver "ldl" (this project's, the default) becomes Ipopt's MA27 interface with no
// linear-system scaling (MC19 would be looked up in the same library, which has none), or
// MUMPS when the LDL^T is not in this program.
void resolve_linear_solver(SolverOptions& options) {
  const auto it = options.find("linear_solver");
  const auto* name = it == options.end() ? nullptr : std::get_if<std::string>(&it->second);
  if (!name || *name != "ldl") return;
  if (!ldl_kkt_loaded()) {
    it->second = std::string("mumps");
    return;
  }
  it->second = std::string("ma27");
  const auto set_default = [&](const char* key, OptionValue value) {
    if (!options.count(key)) options[key] = std::move(value);
  };
  set_default("linear_system_scaling", std::string("none"));
  // u of the factorisation's threshold test (ldl_kkt.cpp): the static sparse order is accepted
  // when every multiplier |l_ij| <= 1/u, otherwise the system is factorised by dense
  // Bunch-Kaufman. Ipopt raises u (ma27_pivtol -> ma27_pivtolmax) when a solution's residual is
  // poor. Measured on stage_solve_bench (docs/PERFORMANCE.md).
  set_default("ma27_pivtol", kLdlPivotThreshold);
  set_default("ma27_pivtolmax", kLdlPivotThresholdMax);
  // Ipopt refines every step of its full-space system at least once (min_refinement_steps 1):
  // one more back-solve, residual and their timers per iteration. The factorisation refines
  // every solve itself to a backward error of 1e-14 (ldl_kkt.cpp; a solve left above 1e-10
  // sends the whole solve to MUMPS), so the step Ipopt refines is already exact to rounding.
  // With 0 Ipopt still computes the residual and refines when it exceeds residual_ratio_max.
  // Measured (issue 20): the same iterates and results on `isac montecarlo --runs 40`, sca and
  // direct, 11-13% less CPU time (docs/PERFORMANCE.md).
  set_default("min_refinement_steps", 0);
}

// True when a solve with these options runs on the project's LDL^T ("ldl", the default).
bool uses_ldl_kkt(const SolverOptions& options) {
  const auto it = options.find("linear_solver");
  const auto* name = it == options.end() ? nullptr : std::get_if<std::string>(&it->second);
  return (!name || *name == "ldl") && ldl_kkt_loaded();
}

constexpr int kLdlIterationCap = 300;
// This solver's own option (not Ipopt's): the iteration limit of the LDL^T attempt.
constexpr const char* kLdlAttemptOption = "ldl_attempt_max_iter";
// This solver's own option: the largest KKT system (kkt_rows) "ldl" runs on the factorisation.
constexpr const char* kLdlMaxRowsOption = "ldl_max_kkt_rows";
// This solver's own option: the backward error above which a solve of the factorisation counts
// as inaccurate (a successful run whose last factorisation had one is solved again with MUMPS).
constexpr const char* kLdlInaccurateOption = "ldl_inaccurate_above";
constexpr double kLdlInaccurateAbove = ISAC_LDL_KKT_DEFAULT_INACCURATE_ABOVE;
constexpr int kIpoptDefaultMaxIter = 3000;

// The iteration limit of the options: the key it is set under (max_iter or the generic
// max_iterations; max_iter when neither) and its value (Ipopt's default when unset). Nothing
// when the value is not an integer (Ipopt rejects the option itself).
struct Limit {
  std::string key;
  int value = 0;
};
std::optional<Limit> iteration_limit(const SolverOptions& options) {
  for (const char* key : {"max_iter", "max_iterations"}) {
    const auto it = options.find(key);
    if (it == options.end()) continue;
    if (const auto* i = std::get_if<int>(&it->second)) return Limit{key, *i};
    const auto* d = std::get_if<double>(&it->second);
    if (d && std::nearbyint(*d) == *d && std::abs(*d) < 2e9) {
      return Limit{key, static_cast<int>(*d)};
    }
    return std::nullopt;
  }
  return Limit{"max_iter", kIpoptDefaultMaxIter};
}

// True when the user asks for Ipopt's output (print_level above 0).
bool verbose(const SolverOptions& options) {
  const auto it = options.find("print_level");
  if (it == options.end()) return false;
  if (const auto* i = std::get_if<int>(&it->second)) return *i > 0;
  if (const auto* d = std::get_if<double>(&it->second)) return *d > 0.0;
  return true;  // a malformed value: let Ipopt's own error message show
}

// This solver's defaults, then the user's options; returns the first rejection, or "".
std::string configure(Ipopt::IpoptApplication& app, const SolverOptions& user, bool has_hessian) {
  SolverOptions options = {
      {"print_level", 0}, {"acceptable_iter", 0}, {"linear_solver", std::string("ldl")}};
  if (!verbose(user)) options["sb"] = std::string("yes");
  options["hessian_approximation"] = std::string(has_hessian ? "exact" : "limited-memory");
  for (const auto& [name, value] : user) {
    // A structured binding cannot be captured before C++20 in clang 14 (the fuzz preset).
    const std::string& key = name;
    const auto generic = std::find_if(std::begin(kGenericNames), std::end(kGenericNames),
                                      [&](const auto& g) { return key == g.first; });
    if (generic == std::end(kGenericNames)) {
      options[name] = value;
    } else if (user.count(generic->second)) {
      return "'" + name + "' and '" + generic->second + "' are the same option: give one";
    } else {
      options[generic->second] = value;
    }
  }

  resolve_linear_solver(options);
  const auto* approx = std::get_if<std::string>(&options["hessian_approximation"]);
  if (!has_hessian && approx && *approx == "exact") {
    return "hessian_approximation = \"exact\" needs the Hessian: compile the CompiledNlp with "
           "CompileOptions{.hessian = true}, or use \"limited-memory\"";
  }
  for (const auto& [name, value] : options) {
    if (std::string why = set_option(app, name, value); !why.empty()) return why;
  }
  return "";
}

// Ipopt's no-bound marker: bounds at or beyond it count as absent.
double bound_marker(const SolverOptions& options, const std::string& name, double fallback) {
  const auto it = options.find(name);
  if (it == options.end()) return fallback;
  if (const auto* d = std::get_if<double>(&it->second)) return *d;
  if (const auto* i = std::get_if<int>(&it->second)) return *i;
  return fallback;
}

// Adds the wall time of the enclosing scope to `total` (the adapter's evaluation time).
class ScopedTimer {
 public:
  explicit ScopedTimer(double& total) : total_(total), t0_(std::chrono::steady_clock::now()) {}
  ~ScopedTimer() {
    total_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  }
  ScopedTimer(const ScopedTimer&) = delete;
  ScopedTimer& operator=(const ScopedTimer&) = delete;

 private:
  double& total_;
  std::chrono::steady_clock::time_point t0_;
};

template <class F>
double evaluate_or_nan(F f) {
  try {
    return f();
  } catch (const std::exception&) {
    return std::nan("");
  }
}

// The TNLP view of a CompiledNlp. Evaluations go straight to the compiled functions (no
// caching, so new_x needs no bookkeeping); structures are copied from the CompiledNlp.
class Adapter : public Ipopt::TNLP {
 public:
  Adapter(const CompiledNlp& nlp, WarmStart start, double lower_inf, double upper_inf)
      : nlp_(nlp),
        x0_(std::move(start.x)),
        lambda0_(std::move(start.lambda)),
        z_lower0_(std::move(start.z_lower)),
        z_upper0_(std::move(start.z_upper)),
        lower_inf_(lower_inf),
        upper_inf_(upper_inf) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = nlp_.n();
    m = nlp_.m();
    nnz_jac_g = nlp_.jacobian_nnz();
    nnz_h_lag = nlp_.hessian_nnz();
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l,
                       Number* g_u) override {
    const Nlp& p = nlp_.nlp();
    for (Index i = 0; i < n; ++i) {
      x_l[i] = std::max(p.x_lower()[i], lower_inf_);
      x_u[i] = std::min(p.x_upper()[i], upper_inf_);
    }
    for (Index i = 0; i < m; ++i) {
      g_l[i] = std::max(p.g_lower()[i], lower_inf_);
      g_u[i] = std::min(p.g_upper()[i], upper_inf_);
    }
    return true;
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number* z_l, Number* z_u,
                          Index m, bool init_lambda, Number* lambda) override {
    if (init_x) std::copy(x0_.begin(), x0_.begin() + n, x);
    if (init_z) {
      if (z_lower0_.size() != static_cast<std::size_t>(n)) return false;  // none given
      std::copy_n(z_lower0_.begin(), n, z_l);
      std::copy_n(z_upper0_.begin(), n, z_u);
    }
    if (init_lambda) {
      if (lambda0_.size() != static_cast<std::size_t>(m)) return false;
      std::copy_n(lambda0_.begin(), m, lambda);
    }
    return true;
  }

  bool eval_f(Index, const Number* x, bool, Number& f) override {
    ++counts_.objective;
    const ScopedTimer timer(evaluation_s_);
    f = nlp_.objective(x);
    return std::isfinite(f);  // false: Ipopt cuts the step back
  }

  bool eval_grad_f(Index, const Number* x, bool, Number* grad) override {
    ++counts_.gradient;
    const ScopedTimer timer(evaluation_s_);
    nlp_.objective_gradient(x, grad);
    return true;
  }

  bool eval_g(Index, const Number* x, bool, Index m, Number* g) override {
    ++counts_.constraints;
    const ScopedTimer timer(evaluation_s_);
    nlp_.constraints(x, g);
    return std::all_of(g, g + m, [](double v) { return std::isfinite(v); });
  }

  bool eval_jac_g(Index, const Number* x, bool, Index, Index nele_jac, Index* rows, Index* cols,
                  Number* values) override {
    if (!values) {
      std::copy_n(nlp_.jacobian_rows().begin(), nele_jac, rows);
      std::copy_n(nlp_.jacobian_cols().begin(), nele_jac, cols);
      return true;
    }
    ++counts_.jacobian;
    const ScopedTimer timer(evaluation_s_);
    nlp_.jacobian_values(x, values);
    return true;
  }

  bool eval_h(Index, const Number* x, bool, Number obj_factor, Index, const Number* lambda, bool,
              Index nele_hess, Index* rows, Index* cols, Number* values) override {
    if (!nlp_.has_hessian()) return false;
    if (!values) {
      std::copy_n(nlp_.hessian_rows().begin(), nele_hess, rows);
      std::copy_n(nlp_.hessian_cols().begin(), nele_hess, cols);
      return true;
    }
    ++counts_.hessian;
    const ScopedTimer timer(evaluation_s_);
    nlp_.hessian_values(x, obj_factor, lambda, values);
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number* z_lower,
                         const Number* z_upper, Index m, const Number*, const Number* lambda,
                         Number obj_value, const Ipopt::IpoptData* ip_data,
                         Ipopt::IpoptCalculatedQuantities*) override {
    finalized_ = true;
    x_.assign(x, x + n);
    z_lower_.assign(z_lower, z_lower + n);
    z_upper_.assign(z_upper, z_upper + n);
    lambda_.assign(lambda, lambda + m);
    objective_ = obj_value;
    iterations_ = ip_data ? ip_data->iter_count() : 0;
    if (ip_data) {
      // TimingStats() is not const in Ipopt 3.11, though reading it changes nothing.
      Ipopt::TimingStatistics& t = const_cast<Ipopt::IpoptData*>(ip_data)->TimingStats();
      linear_solver_s_ = t.LinearSystemSymbolicFactorization().TotalWallclockTime() +
                         t.LinearSystemFactorization().TotalWallclockTime() +
                         t.LinearSystemBackSolve().TotalWallclockTime();
    }
  }

  // Moves what Ipopt reported into `result` (the start and zero multipliers if nothing was),
  // with the violation at the final point. An evaluation that throws leaves NaN, not an
  // exception: a failed solve never throws.
  void fill(SolveResult& result) {
    result.evaluations = counts_;
    result.evaluation_s = evaluation_s_;
    result.linear_solver_s = linear_solver_s_;
    if (!finalized_) {
      result.x = x0_;
      result.lambda.assign(static_cast<std::size_t>(nlp_.m()), 0.0);
      result.z_lower.assign(static_cast<std::size_t>(nlp_.n()), 0.0);
      result.z_upper.assign(static_cast<std::size_t>(nlp_.n()), 0.0);
      result.objective = evaluate_or_nan([&] { return nlp_.objective(x0_.data()); });
    } else {
      result.x = std::move(x_);
      result.lambda = std::move(lambda_);
      result.z_lower = std::move(z_lower_);
      result.z_upper = std::move(z_upper_);
      // f at the final point, not Ipopt's obj_value: Ipopt 3.11 passes 0 when it stops on
      // max_cpu_time (measured on the N = 80 stage problem with ipopt-lbfgs).
      result.objective = evaluate_or_nan([&] { return nlp_.objective(result.x.data()); });
      result.iterations = iterations_;
    }
    result.max_violation = evaluate_or_nan([&] { return nlp_.max_violation(result.x.data()); });
  }

 private:
  const CompiledNlp& nlp_;
  std::vector<double> x0_, lambda0_, z_lower0_, z_upper0_;
  double lower_inf_, upper_inf_;
  EvaluationCounts counts_;
  bool finalized_ = false;
  std::vector<double> x_, z_lower_, z_upper_, lambda_;
  double objective_ = 0.0;
  int iterations_ = 0;
  double evaluation_s_ = 0.0;
  double linear_solver_s_ = 0.0;
};

// Runs Ipopt on the adapter; returns the status text and sets success / acceptable.
std::string run_ipopt(Ipopt::IpoptApplication& app, const SolverOptions& options,
                      const Ipopt::SmartPtr<Adapter>& adapter, bool has_hessian,
                      SolveResult& result) {
  if (std::string why = configure(app, options, has_hessian); !why.empty()) {
    return "Invalid_Option: " + why;
  }
  const auto file = options.find("option_file_name");
  const auto* file_name = file == options.end() ? nullptr : std::get_if<std::string>(&file->second);
  Ipopt::ApplicationReturnStatus status = app.Initialize(file_name ? *file_name : "");
  if (status == Ipopt::Solve_Succeeded) {
    try {
      status = app.OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(Ipopt::GetRawPtr(adapter)));
    } catch (const std::exception& e) {
      return status_name(Ipopt::NonIpopt_Exception_Thrown) + ": " + e.what();
    }
  }
  result.success = status == Ipopt::Solve_Succeeded;
  result.acceptable = status == Ipopt::Solved_To_Acceptable_Level;
  return status_name(status);
}

}  // namespace

bool IpoptSolver::ldl_available() { return ldl_kkt_loaded(); }

IpoptSolver::MumpsRetries IpoptSolver::mumps_retries() {
  return {retries_after_failure.load(), retries_after_inaccurate_success.load()};
}

IpoptSolver::MumpsRetries IpoptSolver::thread_mumps_retries() { return thread_retries; }

bool IpoptSolver::uses_hessian() const {
  const auto it = options_.find("hessian_approximation");
  const auto* approx = it == options_.end() ? nullptr : std::get_if<std::string>(&it->second);
  return !(approx && *approx == "limited-memory");
}

bool IpoptSolver::is_option(const std::string& name) {
  for (const auto& [generic, own] : kGenericNames) {
    if (name == generic) return true;
  }
  if (name == kLdlAttemptOption || name == kLdlMaxRowsOption || name == kLdlInaccurateOption)
    return true;
  return Ipopt::IsValid(registered_options()->GetOption(name));
}

SolveResult IpoptSolver::solve_request(const CompiledNlp& nlp, const SolveRequest& request) const {
  WarmStart start = request.start;
  if (start.x.empty()) start.x = nlp.nlp().x_start();
  check_warm_start(nlp, start, "IpoptSolver", true);
  const bool warm = !start.lambda.empty() || !start.z_lower.empty();
  SolverOptions options = options_;
  const auto set_default = [&](const char* name, OptionValue value) {
    if (!options.count(name)) options[name] = std::move(value);
  };
  const SolveHints& h = request.hints;
  if (h.objective_scale > 0.0) set_default("obj_scaling_factor", h.objective_scale);
  if (h.initial_barrier > 0.0) set_default("mu_init", h.initial_barrier);
  if (h.zero_initial_multipliers) set_default("constr_mult_init_max", 0.0);
  if (h.robust) set_default("mu_strategy", std::string("adaptive"));
  if (warm) {
    set_default("warm_start_init_point", std::string("yes"));
    set_default("warm_start_bound_push", 1e-6);
    set_default("warm_start_mult_bound_push", 1e-6);
    set_default("mu_init", 1e-6);
  }
  // This solver's own options (not Ipopt's), checked and taken out before Ipopt sees the rest.
  int attempt_cap = kLdlIterationCap, max_rows = kLdlMaxKktRows;
  double inaccurate_above = kLdlInaccurateAbove;
  const auto refuse = [&](const std::string& why) {
    SolveResult bad;
    bad.status = "Invalid_Option: " + why;
    bad.x = start.x;
    bad.lambda.assign(static_cast<std::size_t>(nlp.m()), 0.0);
    bad.z_lower.assign(static_cast<std::size_t>(nlp.n()), 0.0);
    bad.z_upper.assign(static_cast<std::size_t>(nlp.n()), 0.0);
    bad.objective = evaluate_or_nan([&] { return nlp.objective(bad.x.data()); });
    bad.max_violation = evaluate_or_nan([&] { return nlp.max_violation(bad.x.data()); });
    return bad;
  };
  if (const auto it = options.find(kLdlInaccurateOption); it != options.end()) {
    const auto* i = std::get_if<int>(&it->second);
    const auto* d = std::get_if<double>(&it->second);
    const double value = i ? *i : d ? *d : -1.0;
    if (!(value > 0.0) || !std::isfinite(value))
      return refuse(std::string(kLdlInaccurateOption) + " = " + value_text(it->second) +
                    ": takes a finite number > 0");
    inaccurate_above = value;
    options.erase(it);
  }
  for (const auto& [key, target] : {std::pair<const char*, int*>{kLdlAttemptOption, &attempt_cap},
                                    std::pair<const char*, int*>{kLdlMaxRowsOption, &max_rows}}) {
    const auto it = options.find(key);
    if (it == options.end()) continue;
    const auto* i = std::get_if<int>(&it->second);
    const auto* d = std::get_if<double>(&it->second);
    const bool integral = i || (d && std::nearbyint(*d) == *d && std::abs(*d) < 2e9);
    const int value = i ? *i : integral ? static_cast<int>(*d) : -1;
    if (value < 0)
      return refuse(std::string(key) + " = " + value_text(it->second) + ": takes an integer >= 0");
    *target = value;
    options.erase(it);
  }
  // Above max_rows (ldl_max_kkt_rows, default the factorisation's dense limit) a system whose
  // sparse order the factorisation cannot certify has no dense Bunch-Kaufman fallback (it is
  // refused, ldl_kkt.h, and the whole solve runs again with MUMPS), and MUMPS's per-call
  // overhead no longer dominates: "ldl" means MUMPS there. Measured in docs/PERFORMANCE.md.
  if (uses_ldl_kkt(options) && kkt_rows(nlp) > max_rows) {
    options["linear_solver"] = std::string("mumps");
  }
  if (!uses_ldl_kkt(options)) return run(nlp, std::move(start), options);
  // A solve that fails with the project's factorisation in a way the linear algebra can cause,
  // or succeeds with an inaccurate last factorisation, is solved again with MUMPS from the same
  // start (both costs counted; the status then says so), so the result is never worse off than
  // MUMPS's alone. The first attempt stops after attempt_cap iterations (the stage designs'
  // solves take 10-300) unless the caller's own limit is lower: a solve that crawls costs at
  // most that before MUMPS takes over.
  SolverOptions first = options;
  const std::optional<Limit> limit = iteration_limit(options);
  const bool capped = limit && limit->value > attempt_cap;
  if (capped) first[limit->key] = attempt_cap;
  const LdlCounters before = ldl_counters();
  // The limit for this thread's attempt only (restored if the run throws, too).
  struct InaccurateLimit {
    double previous;
    explicit InaccurateLimit(double limit) : previous(isac_ldl_kkt_set_inaccurate_above(limit)) {}
    ~InaccurateLimit() { isac_ldl_kkt_set_inaccurate_above(previous); }
    InaccurateLimit(const InaccurateLimit&) = delete;
    InaccurateLimit& operator=(const InaccurateLimit&) = delete;
  };
  SolveResult r;
  {
    const InaccurateLimit scoped(inaccurate_above);
    r = run(nlp, start, first);
  }
  const LdlCounters after = ldl_counters();
  const bool failed = r.status == "Restoration_Failed" ||
                      r.status == "Search_Direction_Becomes_Too_Small" ||
                      r.status == "Error_In_Step_Computation" || r.status == "Diverging_Iterates" ||
                      (capped && r.status == "Maximum_Iterations_Exceeded");
  // An inaccurate success: Ipopt's test passed, but the last factorisation's solves were not
  // refined to a backward error of ldl_inaccurate_above (1e-10), so the final steps (and the
  // inertia behind them) are not to be trusted.
  const bool inaccurate = (r.success || r.acceptable) &&
                          after.factorisations > before.factorisations && after.last_inaccurate > 0;
  if (!failed && !inaccurate) return r;
  ++(failed ? retries_after_failure : retries_after_inaccurate_success);
  ++(failed ? thread_retries.after_failure : thread_retries.after_inaccurate_success);
  if (inaccurate)
    r.status += " (inaccurate: " + std::to_string(after.last_inaccurate) +
                " solves of the last factorisation above " + value_text(inaccurate_above) + ")";
  SolverOptions again = options;
  again["linear_solver"] = std::string("mumps");
  SolveResult m = run(nlp, std::move(start), again);
  m.status += " (MUMPS, after " + r.status + " with the LDL^T)";
  m.iterations += r.iterations;
  m.wall_s += r.wall_s;
  m.evaluation_s += r.evaluation_s;
  m.linear_solver_s += r.linear_solver_s;
  m.evaluations.objective += r.evaluations.objective;
  m.evaluations.gradient += r.evaluations.gradient;
  m.evaluations.constraints += r.evaluations.constraints;
  m.evaluations.jacobian += r.evaluations.jacobian;
  m.evaluations.hessian += r.evaluations.hessian;
  return m;
}

SolveResult IpoptSolver::run(const CompiledNlp& nlp, WarmStart start,
                             const SolverOptions& options) const {
  if (static_cast<int>(start.x.size()) != nlp.n()) {
    throw std::invalid_argument("IpoptSolver: the start point has " +
                                std::to_string(start.x.size()) + " entries, but Nlp '" +
                                nlp.nlp().name() + "' has " + std::to_string(nlp.n()) +
                                " variables");
  }
  tune_allocator_for_solvers();
  const double lower_inf = bound_marker(options, "nlp_lower_bound_inf", -1e19);
  const double upper_inf = bound_marker(options, "nlp_upper_bound_inf", 1e19);
  Ipopt::SmartPtr<Adapter> adapter = new Adapter(nlp, std::move(start), lower_inf, upper_inf);

  SolveResult result;
  const bool ldl = uses_ldl_kkt(options);
  std::shared_lock<std::shared_mutex> shared(ipopt_mutex(), std::defer_lock);
  std::unique_lock<std::shared_mutex> exclusive(ipopt_mutex(), std::defer_lock);
  if (ldl) {
    shared.lock();
    hand_ldl_kkt_to_ipopt();
  } else {
    exclusive.lock();
    take_ldl_kkt_from_ipopt();
  }
  const auto t0 = std::chrono::steady_clock::now();
  {
    // A console journal only when output is asked for: otherwise nothing reaches stdout.
    Ipopt::SmartPtr<Ipopt::IpoptApplication> app = new_application(verbose(options));
    app->RethrowNonIpoptException(true);
    result.status = run_ipopt(*app, options, adapter, nlp.has_hessian(), result);
  }
  if (result.status == "Invalid_Option" && !ldl) explain_missing_hsl(options, result.status);
  adapter->fill(result);
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace isac
