#include "isac/design/stage_design.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <stdexcept>

#include "isac/design/stage_nlp_cache.hpp"
#include "isac/problems/model/direct_stage_nlp.hpp"
#include "isac/problems/model/sca_stage_problem.hpp"
#include "isac/solvers/kkt_certificate.hpp"
#include "isac/solvers/solver_registry.hpp"

namespace isac {
namespace {

void check_setup(const StageSetup& setup) {
  check_objective(setup);
  if (setup.n_waypoints < 1) {
    throw std::invalid_argument("stage design: n_waypoints = " + std::to_string(setup.n_waypoints) +
                                ", must be at least 1");
  }
  if (!setup.initial_waypoints.empty() &&
      static_cast<int>(setup.initial_waypoints.size()) != setup.n_waypoints) {
    throw std::invalid_argument("stage design: " + std::to_string(setup.initial_waypoints.size()) +
                                " initial waypoints for a stage of " +
                                std::to_string(setup.n_waypoints));
  }
}

// Solvers' tolerances are absolute, and the objective's size varies by orders of magnitude
// (a CRB of 1e-3 m^2 at eta = 1, a rate term of 10 at eta = 0): scale a small one up to order
// one at the start (the solver's objective_scale intent; a scaling the user set on the solver
// wins). The size is objective_magnitude, not |J|: with reference scaling J is 0 at the start
// (up to rounding), which once gave a factor 1e6.
double objective_scale_for(double objective_at_start, bool scale_down) {
  if (!std::isfinite(objective_at_start)) return 0.0;
  // Measured on default missions (Ipopt): scaling to order one both ways halves the SCA's
  // inner iterations (convex subproblems), while for the direct NLP scaling an objective of
  // order one or more down made Ipopt slower (19 -> 562 iterations at N = 25, eta = 0.5);
  // there only small objectives are scaled up.
  const double scale = std::abs(objective_at_start);
  if (scale > 0.0 && (scale_down || scale < 1.0)) return std::clamp(1.0 / scale, 1e-4, 1e6);
  return 0.0;
}

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& i : items) out += (out.empty() ? "" : ",") + i;
  return out;
}

void add_evaluations(EvaluationCounts& total, const EvaluationCounts& e) {
  total.objective += e.objective;
  total.gradient += e.gradient;
  total.constraints += e.constraints;
  total.jacobian += e.jacobian;
  total.hessian += e.hessian;
}

// The solver cost of a part (an Ipopt run, or another design) added to a design's totals.
void add_cost(StageDesign& d, const SolveResult& s) {
  add_evaluations(d.evaluations, s.evaluations);
  d.inner_iterations += s.iterations;
  d.inner_solve_s += s.wall_s;
  d.evaluation_s += s.evaluation_s;
  d.linear_solver_s += s.linear_solver_s;
}

void add_cost(StageDesign& d, const StageDesign& part) {
  add_evaluations(d.evaluations, part.evaluations);
  d.inner_iterations += part.inner_iterations;
  d.inner_solve_s += part.inner_solve_s;
  d.evaluation_s += part.evaluation_s;
  d.linear_solver_s += part.linear_solver_s;
}

// The contract's treatment of a floor or cap that the design returned does not meet.
void mark_constraint(StageDesign& d, const StageSetup& setup) {
  d.infeasible = !d.metrics.constraint_met;
  if (!d.infeasible) return;
  d.success = false;
  static const std::string kPrefix = "Infeasible_Constraint: ";
  if (d.status.rfind(kPrefix, 0) == 0) return;
  char what[160];
  if (setup.objective == "rate-floor") {
    std::snprintf(what, sizeof what, "rate floor %.6g bit/s not met (mean rate %.6g bit/s)",
                  setup.rate_floor_bps, d.metrics.rate_avg_bps);
  } else {
    std::snprintf(what, sizeof what, "CRB cap %.6g m^2 not met (CRB~ %.6g m^2)", setup.crb_cap_m2,
                  d.metrics.crb_design_m2);
  }
  d.status = kPrefix + what + "; " + d.status;
}

void record(StageDesign& d, const StageMetrics& m) {
  d.objective_history.push_back(m.objective);
  d.crb_history.push_back(m.crb_design_m2);
  d.rate_history.push_back(m.rate_avg_bps);
}

// A solver's success, confirmed where the solver has no first-order test of its own. NLopt's
// tests are on changes of f and x: SLSQP reports FTOL_REACHED where its first steps are too
// short to change f, at the start path of the default stage (J = 5.855, stationarity 1:
// docs/SOLVERS.md). The result of a solver without a first-order test
// (NlpSolver::tests_first_order) is therefore certified on the same NLP (at the objective's
// order-one scale and kDesignKktTolerance) before it counts; a point that is not KKT is a
// failure, and the status says so. Ipopt's results carry its own KKT test. (SCA:
// its final design, on the exact stage NLP.)
constexpr double kDesignKktTolerance = 1e-4;

bool certified(const NlpSolver& solver, const CompiledNlp& nlp, const std::vector<double>& x,
               double magnitude, std::string& status) {
  if (solver.tests_first_order()) return true;
  CertificateOptions o;
  if (std::isfinite(magnitude) && magnitude > 0.0) o.objective_scale = 1.0 / magnitude;
  o.kkt_tolerance = kDesignKktTolerance;
  const Certificate c = certify(nlp, x, {}, {}, {}, o);
  if (c.verdict != "not-kkt") return true;
  char note[96];
  std::snprintf(note, sizeof note, " (not a KKT point: stationarity %.2g)", c.stationarity);
  status += note;
  return false;
}

}  // namespace

SolverOptions DesignOptions::default_solver_options() {
  return {{"tolerance", 1e-8}, {"constraint_tolerance", 1e-9}, {"max_iterations", 1000}};
}

double direct_objective_scale(double magnitude) { return objective_scale_for(magnitude, false); }

std::vector<std::string> stage_designer_names() { return {"sca", "direct", "sca+direct"}; }

std::unique_ptr<StageDesigner> make_unconstrained(const std::string& method,
                                                  const DesignOptions& options);

namespace {

std::unique_ptr<StageDesigner> make_single(const std::string& method,
                                           const DesignOptions& options) {
  if (method == "direct") return std::make_unique<DirectDesigner>(options);
  if (method == "sca") return std::make_unique<ScaDesigner>(options);
  if (method == "sca+direct") return std::make_unique<PolishedDesigner>(options);
  throw std::invalid_argument("unknown design method '" + method +
                              "'; valid: sca, direct, sca+direct");
}

}  // namespace

namespace {

// The constrained objectives around any designer. When the start path misses the floor (cap),
// the comm-only (sensing-only) design of the same designer is made first: if even it misses
// the bound, the stage is infeasible and that design, the best rate (CRB~) found, is returned
// as such without a constrained solve (which would only spend Ipopt's iteration limit on an
// empty feasible set: a 30 kJ mission with an unreachable floor took 446 s); otherwise the
// constrained design starts from it.
class ConstrainedDesigner : public StageDesigner {
 public:
  explicit ConstrainedDesigner(std::unique_ptr<StageDesigner> base) : base_(std::move(base)) {}
  std::string name() const override { return base_->name(); }
  StageDesign design(const ModelConstants& k, const StageSetup& setup) const override {
    check_setup(setup);
    if (setup.objective == "weighted") return base_->design(k, setup);
    const auto t0 = std::chrono::steady_clock::now();
    const bool floor = setup.objective == "rate-floor";
    StageSetup extreme = setup;
    extreme.objective = "weighted";
    extreme.scaling = "paper";
    extreme.eta = floor ? 0.0 : 1.0;
    extreme.rate_floor_fraction = 0.0;
    // A relative floor: the comm-only design first, then the absolute floor it gives (which
    // that design meets, so the stage is never infeasible for want of rate).
    std::optional<StageDesign> first;
    StageSetup bound = setup;
    std::string relative;
    if (floor && setup.rate_floor_fraction > 0.0) {
      first = base_->design(k, extreme);
      const double comm_rate =
          evaluate_stage(k, extreme, stage_data(k, extreme), first->waypoints).rate_avg_bps;
      bound.rate_floor_bps = setup.rate_floor_fraction * comm_rate;
      bound.rate_floor_fraction = 0.0;
      char text[160];
      std::snprintf(text, sizeof text, "; floor %.6g bit/s = %g x the comm-only design's %.6g",
                    bound.rate_floor_bps, setup.rate_floor_fraction, comm_rate);
      relative = text;
    }
    const StageData data = stage_data(k, bound);
    if (!first && evaluate_stage(k, bound, data, design_start_path(k, bound)).constraint_met) {
      return base_->design(k, bound);
    }
    if (!first) first = base_->design(k, extreme);
    const std::string what = floor ? "comm-only" : "sensing-only";
    first->metrics = evaluate_stage(k, bound, data, first->waypoints);
    if (!first->metrics.constraint_met) {
      first->status = "the " + what + " design misses it too (" + first->status + ")";
      first->bound_unreachable = true;
      first->extreme_success = first->success;
      mark_constraint(*first, bound);
      return *first;
    }
    StageSetup from = bound;
    from.initial_waypoints = first->waypoints;
    StageDesign d = base_->design(k, from);
    d.iterations += first->iterations;
    add_cost(d, *first);
    d.status += " (started from the " + what + " design" + relative + ")";
    d.solve_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return d;
  }

 private:
  std::unique_ptr<StageDesigner> base_;
};

}  // namespace

std::unique_ptr<StageDesigner> make_stage_designer(const std::string& method,
                                                   const DesignOptions& options) {
  return std::make_unique<ConstrainedDesigner>(make_unconstrained(method, options));
}

std::unique_ptr<StageDesigner> make_unconstrained(const std::string& method,
                                                  const DesignOptions& options) {
  std::unique_ptr<StageDesigner> base = make_single(method, options);
  const std::vector<std::string>& families = start_families();
  const std::vector<std::string> starts =
      options.starts.empty() ? default_starts(method) : options.starts;
  for (const std::string& f : starts) {
    if (std::find(families.begin(), families.end(), f) == families.end()) {
      throw std::invalid_argument("design starts: '" + f + "' is not one of: " + join(families));
    }
  }
  if (starts == std::vector<std::string>{"straight"}) return base;
  return std::make_unique<MultistartDesigner>(std::move(base), starts, !options.starts.empty());
}

std::vector<std::string> default_starts(const std::string& method) {
  if (method == "direct") return {"straight", "user"};
  return {"straight"};
}

MultistartDesigner::MultistartDesigner(std::unique_ptr<StageDesigner> base,
                                       std::vector<std::string> starts, bool explicit_starts)
    : base_(std::move(base)), starts_(std::move(starts)), explicit_starts_(explicit_starts) {}

std::string MultistartDesigner::name() const { return base_->name() + "[" + join(starts_) + "]"; }

StageDesign MultistartDesigner::design(const ModelConstants& k, const StageSetup& setup) const {
  check_setup(setup);
  if (!setup.initial_waypoints.empty() && !explicit_starts_) {
    StageDesign d = base_->design(k, setup);
    d.start = "given";
    return d;
  }
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::pair<std::string, std::vector<Vec2>>> paths;
  if (!setup.initial_waypoints.empty()) paths.emplace_back("given", setup.initial_waypoints);
  for (const std::string& f : starts_) {
    StageSetup plain = setup;
    plain.initial_waypoints.clear();
    paths.emplace_back(f, start_path(k, plain, f));
  }
  StageDesign best;
  bool have = false;
  std::string status;
  StageDesign cost;  // the sums over all starts
  for (const auto& [family, path] : paths) {
    StageSetup from = setup;
    from.initial_waypoints = path;
    StageDesign d = base_->design(k, from);
    d.start = family;
    status += (status.empty() ? "" : "; ") + family + ": " + d.status;
    cost.iterations += d.iterations;
    add_cost(cost, d);
    const auto rank = [](const StageDesign& x) {
      return x.metrics.feasible ? (x.success ? 0 : 1) : 2;
    };
    if (!have || rank(d) < rank(best) ||
        (rank(d) == rank(best) && d.metrics.objective < best.metrics.objective)) {
      best = std::move(d);
      have = true;
    }
  }
  best.status = "kept " + best.start + " (" + status + ")";
  mark_constraint(best, setup);
  best.iterations = cost.iterations;
  best.inner_iterations = cost.inner_iterations;
  best.inner_solve_s = cost.inner_solve_s;
  best.evaluation_s = cost.evaluation_s;
  best.linear_solver_s = cost.linear_solver_s;
  best.solve_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return best;
}

StageDesign DirectDesigner::design(const ModelConstants& k, const StageSetup& setup) const {
  check_setup(setup);
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<Vec2> start =
      setup.initial_waypoints.empty() ? initial_stage_path(k, setup) : setup.initial_waypoints;
  const StageData data = stage_data(k, setup);
  const std::unique_ptr<NlpSolver> solver = make_solver(options_.solver, options_.solver_options);
  // The compiled NLP of this stage's shape, shared with every earlier design of it on this
  // thread (design/stage_nlp_cache.hpp); its parameters are this setup's.
  const bool hessian = options_.exact_hessian && solver->uses_hessian();
  std::unique_ptr<CachedDirectNlp> own;
  if (!options_.reuse_compiled_nlp) own = build_direct_stage_nlp(k, setup, hessian);
  CachedDirectNlp& cached = own ? *own : direct_stage_nlp(k, setup, hessian);
  const DirectStageNlp& problem = cached.problem;
  const CompiledNlp& compiled = cached.compiled;
  const StageMetrics m0 = evaluate_stage(k, setup, data, start);

  StageDesign d;
  d.method = name();
  record(d, m0);
  d.waypoints = start;
  d.metrics = m0;
  // P2(m) is not convex, and Ipopt can stall on it: multiplier estimates of the wrong sign
  // give the speed and energy constraints negative curvature, Ipopt regularises and crawls,
  // then hits the iteration limit or a failed restoration (docs/METHODS.md; the waypoint unit
  // of StageSymbols removed most of it). The ladder: the solver's default strategy from the
  // start, its robust one from the start (Ipopt: the adaptive barrier update; only for a solver
  // that has one), and when both fail, the default from the SCA design of the same stage (a
  // feasible point near a KKT point, where Ipopt converges in a few iterations). The status
  // names every attempt; the best feasible point found is kept (the start if none).
  const double magnitude = objective_magnitude(data.weights, m0);
  SolveHints first;
  first.objective_scale = direct_objective_scale(magnitude);
  struct Attempt {
    SolveHints hints;
    std::string note;
    bool from_sca = false;
  };
  std::vector<Attempt> attempts{{first, "", false}};
  if (solver->has_robust_strategy()) {
    SolveHints robust = first;
    robust.robust = true;
    attempts.push_back({robust, " (robust strategy)", false});
  }
  if (options_.direct_sca_rescue) attempts.push_back({first, " (from the SCA design)", true});
  bool improved = false;
  bool kept_sca = false, sca_success = false;  // the kept point is the rescue's SCA design
  for (const Attempt& a : attempts) {
    std::vector<double> x0 = problem.variables(start);
    if (a.from_sca) {
      const StageDesign sca = ScaDesigner(options_).design(k, setup);
      add_cost(d, sca);
      x0 = problem.variables(sca.waypoints);
      if (sca.metrics.feasible && (!improved || sca.metrics.objective < d.metrics.objective)) {
        // Not a direct result yet, but a feasible design no worse than what we have.
        d.waypoints = sca.waypoints;
        d.metrics = sca.metrics;
        improved = true;
        kept_sca = true;
        sca_success = sca.success;
      }
    }
    SolveRequest request;
    request.start.x = std::move(x0);
    request.hints = a.hints;
    const SolveResult s = solver->solve_request(compiled, request);
    d.iterations += s.iterations;
    add_cost(d, s);
    d.status += (d.status.empty() ? "" : ", then ") + s.status + a.note;
    const bool success = s.success && certified(*solver, compiled, s.x, magnitude, d.status);
    if (!s.x.empty()) {
      const std::vector<Vec2> w = problem.waypoints(s.x);
      const StageMetrics m = evaluate_stage(k, setup, data, w);
      if (m.feasible && (!improved || m.objective < d.metrics.objective || success)) {
        d.waypoints = w;
        d.metrics = m;
        improved = true;
        kept_sca = false;
      }
    }
    d.success = success;
    if (success) break;
  }
  if (!d.success && kept_sca) {
    // Every solver run failed, but the design returned is the rescue's SCA design: its
    // outcome is the design's.
    d.success = sca_success;
    d.status += " (the SCA design kept)";
  }
  d.fell_back = !improved;
  mark_constraint(d, setup);
  record(d, d.metrics);
  d.solve_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return d;
}

StageDesign ScaDesigner::design(const ModelConstants& k, const StageSetup& given) const {
  check_setup(given);
  const auto t0 = std::chrono::steady_clock::now();
  // Phase 1 for a constrained objective whose start misses its floor or cap: the weighted
  // extreme design that pushes towards it (comm-only for a floor, sensing-only for a cap)
  // becomes the start. From a start far from the bound, the convex subproblems are
  // infeasible (the rate bound and the CRB model are tight only near their point) and Ipopt
  // spends its whole iteration limit on each, or fails (measured on stage 1 at a 6.58 Mbit/s
  // floor: 1083 inner iterations and a verdict that flipped with a 0.01 J change of budget).
  StageSetup setup = given;
  StageDesign phase1;
  bool have_phase1 = false;
  if (setup.objective != "weighted") {
    const std::vector<Vec2> start = design_start_path(k, setup);
    const StageData data = stage_data(k, setup);
    if (!evaluate_stage(k, setup, data, start).constraint_met) {
      StageSetup extreme = setup;
      extreme.objective = "weighted";
      extreme.scaling = "paper";
      extreme.eta = setup.objective == "rate-floor" ? 0.0 : 1.0;
      extreme.initial_waypoints = start;
      phase1 = design(k, extreme);
      have_phase1 = true;
      if (evaluate_stage(k, setup, data, phase1.waypoints).constraint_violation <
          evaluate_stage(k, setup, data, start).constraint_violation) {
        setup.initial_waypoints = phase1.waypoints;
      }
    }
  }
  const std::unique_ptr<NlpSolver> solver = make_solver(options_.solver, options_.solver_options);
  // The subproblem of this stage's shape, compiled once per thread and rebound to this setup
  // (design/stage_nlp_cache.hpp); without reuse, one built and compiled for this design.
  const ScaStageOptions sca_options{.proximal = options_.sca_proximal,
                                    .crb_curvature = options_.sca_crb_curvature};
  std::shared_ptr<CachedScaProblem> cached;
  std::optional<ScaStageProblem> own;
  if (options_.reuse_compiled_nlp) {
    cached = sca_stage_problem(k, setup, sca_options, solver->uses_hessian());
  } else {
    own.emplace(k, setup, sca_options);
  }
  const ScaStageProblem& problem = cached ? cached->problem : *own;
  const StageMetrics m0 =
      evaluate_stage(k, setup, problem.data(), problem.waypoints(problem.initial_point()));
  SolveHints hints;
  hints.objective_scale =
      objective_scale_for(objective_magnitude(problem.data().weights, m0), true);
  // Each subproblem starts from the previous iterate, a feasible point near its solution: a
  // small initial barrier parameter halves Ipopt's iterations on the default scenario at the
  // same optima (measured: 1546 -> 893 inner iterations per mission). (Warm-started
  // subproblems use it too: it is what was measured.)
  hints.initial_barrier = 1e-3;
  // The subproblem is convex, but Ipopt's least-squares multiplier estimate at a cold start
  // can give its concave liftings (51a) the wrong sign, hence negative curvature and heavy
  // regularisation (96 Ipopt iterations for the first subproblem of a mission stage, against
  // 13-27 for the warm-started ones). Starting the multipliers at 0 keeps the Hessian of the
  // Lagrangian positive semidefinite at the start (measured: 122 -> 94 ms per stage solve on
  // stage_solve_bench, the same designs). Later subproblems start from the previous
  // multipliers (ScaOptions::warm_start).
  hints.zero_initial_multipliers = true;
  const ScaSolver sca(options_.sca);
  const ScaResult r = cached ? sca.solve(problem, cached->compiled, *solver, hints)
                             : sca.solve(problem, *solver, hints);

  StageDesign d;
  d.method = name();
  d.status = r.status;
  // Reaching the iteration cap is not a failure: every iterate is feasible and no worse than the
  // one before. Only an inner solver failure is.
  d.success = r.feasible && (r.converged || r.status == "Iteration_Limit");
  if (d.success && !solver->tests_first_order()) {
    const DirectStageNlp exact(k, setup, problem.waypoints(r.point));
    d.success =
        certified(*solver, CompiledNlp(exact.nlp()), exact.variables(problem.waypoints(r.point)),
                  objective_magnitude(problem.data().weights, m0), d.status);
  }
  d.iterations = r.iterations;
  d.inner_solve_s = r.inner_wall_s;  // inner_iterations: summed over the history below
  d.evaluation_s = r.inner_evaluation_s;
  d.linear_solver_s = r.inner_linear_solver_s;
  d.evaluations = r.inner_evaluations;
  for (const ScaIteration& it : r.history) {
    d.objective_history.push_back(it.objective);
    d.crb_history.push_back(it.metrics.at("crb_m2"));
    d.rate_history.push_back(it.metrics.at("rate_avg_bps"));
    d.inner_iterations += it.inner_iterations;
  }
  // Every SCA iterate after a feasible one passed the exact feasibility check of the line
  // search (omega = 0 keeps the previous iterate), so the final point is the last feasible
  // iterate by construction; only a floor or cap never met leaves it infeasible (marked).
  d.waypoints = problem.waypoints(r.point);
  d.metrics = evaluate_stage(k, setup, problem.data(), d.waypoints);
  if (have_phase1) {
    d.iterations += phase1.iterations;
    add_cost(d, phase1);
    d.status += " (started from the " +
                std::string(setup.objective == "rate-floor" ? "comm" : "sensing") +
                "-only design: " + phase1.status + ")";
  }
  mark_constraint(d, setup);
  d.solve_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return d;
}

StageDesign PolishedDesigner::design(const ModelConstants& k, const StageSetup& setup) const {
  const auto t0 = std::chrono::steady_clock::now();
  StageDesign sca = ScaDesigner(options_).design(k, setup);
  StageSetup polish = setup;
  polish.initial_waypoints = sca.waypoints;
  DesignOptions direct_options = options_;
  direct_options.direct_sca_rescue = false;  // its start is the SCA design already
  const StageDesign direct = DirectDesigner(direct_options).design(k, polish);
  const bool direct_better =
      direct.metrics.feasible &&
      (!sca.metrics.feasible || direct.metrics.objective < sca.metrics.objective);
  StageDesign d = sca;
  d.method = name();
  if (direct_better) {
    d.waypoints = direct.waypoints;
    d.metrics = direct.metrics;
  }
  // The histories run on: SCA's iterations, then direct's final point.
  d.objective_history.push_back(direct.metrics.objective);
  d.crb_history.push_back(direct.metrics.crb_design_m2);
  d.rate_history.push_back(direct.metrics.rate_avg_bps);
  d.iterations = sca.iterations + direct.iterations;
  add_cost(d, direct);  // d started as the SCA design, with its cost
  d.status = "sca: " + sca.status + "; direct: " + direct.status +
             (direct_better ? " (kept)" : " (not better; SCA kept)");
  // The design returned is the kept one; its solver's outcome is the design's (the status
  // still names both).
  d.success = direct_better ? direct.success : sca.success;
  d.fell_back = sca.fell_back && !direct_better;
  d.infeasible = false;  // re-judged for the design kept
  mark_constraint(d, setup);
  d.solve_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return d;
}

}  // namespace isac
