#include "isac/design/stage_design.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <mutex>
#include <optional>
#include <stdexcept>

#include <fmt/format.h>

#include "isac/design/stage_nlp_cache.hpp"
#include "isac/problems/model/fleet_paths.hpp"
#include "isac/problems/model/start_paths.hpp"
#include "isac/solvers/kkt_certificate.hpp"
#include "isac/solvers/solver_registry.hpp"

namespace isac {
namespace {

using Paths = std::vector<std::vector<Vec2>>;

// Solvers' tolerances are absolute, and the objective's size varies by orders of magnitude
// (a CRB of 1e-3 m^2 at eta = 1, a rate term of 10 at eta = 0): scale a small one up to order
// one at the start (the solver's objective_scale intent; a scaling the user set on the solver
// wins). The size is objective_magnitude, not |J|: with reference scaling J is 0 at the start
// (up to rounding), which once gave a factor 1e6.
double objective_scale_for(double magnitude, bool scale_down) {
  if (!std::isfinite(magnitude)) return 0.0;
  // Measured on default missions (Ipopt): scaling to order one both ways halves the SCA's
  // inner iterations (convex subproblems), while for the direct NLP scaling an objective of
  // order one or more down made Ipopt slower (19 -> 562 iterations at N = 25, eta = 0.5);
  // there only small objectives are scaled up.
  const double scale = std::abs(magnitude);
  if (scale > 0.0 && (scale_down || scale < 1.0)) return std::clamp(1.0 / scale, 1e-4, 1e6);
  return 0.0;
}

double magnitude_at(const MultiUavStage& stage, const MultiUavStageMetrics& m) {
  return objective_magnitude(objective_weights(stage), m.sensing_m2, m.rate_avg_bps);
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

// The solver cost of a part (a solver run, or another design) added to a design's totals.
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

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The contract's treatment of a floor or cap that the design returned does not meet.
void mark_constraint(StageDesign& d, const MultiUavStage& stage) {
  d.infeasible = !d.metrics.constraint_met;
  if (!d.infeasible) return;
  d.success = false;
  char what[160];
  if (stage.objective == DesignObjective::rate_floor) {
    std::snprintf(what, sizeof what, "rate floor %.6g bit/s not met (mean rate %.6g bit/s)",
                  stage.rate_floor_bps, d.metrics.rate_mean_bps);
  } else {
    std::snprintf(what, sizeof what, "CRB cap %.6g m^2 not met (CRB~ %.6g m^2)", stage.crb_cap_m2,
                  d.metrics.sensing_m2);
  }
  d.bound_missed = what;
  static const std::string kPrefix = "Infeasible_Constraint: ";
  if (d.status.rfind(kPrefix, 0) == 0) return;  // said already (the same bound, by a part)
  d.status = kPrefix + d.bound_missed + "; " + d.status;
}

void record(StageDesign& d, const MultiUavStageMetrics& m) {
  d.objective_history.push_back(m.objective);
  d.crb_history.push_back(m.sensing_m2);
  d.rate_history.push_back(m.rate_mean_bps);
}

// A solver's success, confirmed where the solver has no first-order test of its own. NLopt's
// tests are on changes of f and x: SLSQP reports FTOL_REACHED where its first steps are too
// short to change f, at the start path of the default stage (J = 5.855, stationarity 1:
// docs/SOLVERS.md). The result of a solver without a first-order test
// (NlpSolver::tests_first_order) is therefore certified on the exact stage NLP (at the
// objective's order-one scale and kDesignKktTolerance) before it counts; a point that is not
// KKT is a failure, and the status says so. Ipopt's results carry its own KKT test.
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

// The weighted design at the end of the trade-off that pushes towards the bound: comm-only
// (eta 0) for a floor, sensing-only (eta 1) for a cap.
MultiUavStage extreme_of(const MultiUavStage& stage) {
  MultiUavStage e = stage;
  e.objective = DesignObjective::weighted;
  e.scaling = ObjectiveScaling::paper;
  e.eta = stage.objective == DesignObjective::rate_floor ? 0.0 : 1.0;
  e.rate_floor_fraction = 0.0;
  e.crb_cap_factor = 0.0;
  return e;
}

MultiUavStage from_paths(const MultiUavStage& stage, const Paths& paths) {
  MultiUavStage s = stage;
  s.initial_paths = paths;
  return s;
}

// The constrained objectives around any designer. When the start paths miss the floor (cap),
// the comm-only (sensing-only) design of the same designer is made first: if even it misses
// the bound, the stage is infeasible and that design, the best rate (C) found, is returned as
// such without a constrained solve (which would only spend Ipopt's iteration limit on an
// empty feasible set: a 30 kJ mission with an unreachable floor took 446 s); otherwise the
// constrained design starts from it.
class ConstrainedDesigner : public StageDesigner {
 public:
  explicit ConstrainedDesigner(std::unique_ptr<StageDesigner> base) : base_(std::move(base)) {}
  std::string name() const override { return base_->name(); }
  StageDesign design(const MultiUavStage& stage) const override {
    check_multi_uav_stage(stage);
    if (stage.objective == DesignObjective::weighted) return base_->design(stage);
    const auto t0 = std::chrono::steady_clock::now();
    const bool floor = stage.objective == DesignObjective::rate_floor;
    const MultiUavStage extreme = extreme_of(stage);
    const std::string what = floor ? "comm-only" : "sensing-only";
    // A relative bound: the extreme design first, then the absolute floor (cap) it gives,
    // which that design meets, so the stage is never infeasible for want of rate (of CRB~).
    std::optional<StageDesign> first;
    MultiUavStage bound = stage;
    std::string relative;
    if (floor ? stage.rate_floor_fraction > 0.0 : stage.crb_cap_factor > 0.0) {
      first = base_->design(extreme);
      const MultiUavStageMetrics at = evaluate_multi_uav_stage(extreme, first->paths);
      const double reached = floor ? at.rate_mean_bps : at.sensing_m2;
      const double k = floor ? stage.rate_floor_fraction : stage.crb_cap_factor;
      const double own = k * reached;
      double value = own;
      if (std::isfinite(stage.held_bound)) {
        value = floor ? std::min(reached, std::max(stage.held_bound, own))
                      : std::max(reached, std::min(stage.held_bound, own));
      }
      (floor ? bound.rate_floor_bps : bound.crb_cap_m2) = value;
      const std::string head =
          floor ? fmt::format("floor {:.6g} bit/s", value) : fmt::format("cap {:.6g} m^2", value);
      if (value == own) {
        relative = fmt::format("; {} = {:g} x the {} design's {:.6g}", head, k, what, reached);
      } else if (value == stage.held_bound) {
        relative = fmt::format("; {} held from the previous stage ({:g} x the {} design's {:.6g})",
                               head, k, what, reached);
      } else {
        relative = fmt::format("; {}, the {} design's (the held bound {:.6g} is out of reach)",
                               head, what, stage.held_bound);
      }
      bound.rate_floor_fraction = 0.0;
      bound.crb_cap_factor = 0.0;
    }
    if (!first && evaluate_multi_uav_stage(bound, design_start_paths(bound)).constraint_met) {
      return base_->design(bound);
    }
    if (!first) first = base_->design(extreme);
    first->metrics = evaluate_multi_uav_stage(bound, first->paths);
    if (!first->metrics.constraint_met) {
      first->status = "the " + what + " design misses it too (" + first->status + ")";
      first->bound_unreachable = true;
      first->extreme_success = first->success;
      mark_constraint(*first, bound);
      return *first;
    }
    StageDesign d = base_->design(from_paths(bound, first->paths));
    d.iterations += first->iterations;
    add_cost(d, *first);
    d.status += " (started from the " + what + " design" + relative + ")";
    if (!relative.empty()) d.relative_bound = floor ? bound.rate_floor_bps : bound.crb_cap_m2;
    d.solve_s = seconds_since(t0);
    return d;
  }

 private:
  std::unique_ptr<StageDesigner> base_;
};

std::unique_ptr<StageDesigner> make_builtin(const std::string& method,
                                            const DesignOptions& options) {
  if (method == "direct") return std::make_unique<DirectDesigner>(options);
  if (method == "sca") return std::make_unique<ScaDesigner>(options);
  if (method == "sca+direct") return std::make_unique<PolishedDesigner>(options);
  return nullptr;
}

const std::vector<std::string>& builtin_names() {
  static const std::vector<std::string> names{"sca", "direct", "sca+direct"};
  return names;
}

struct Registry {
  std::mutex mutex;
  std::vector<std::pair<std::string, StageDesignerFactory>> entries;
};

Registry& registry() {
  static Registry r;
  return r;
}

}  // namespace

int design_rank(const MultiUavStageMetrics& m, bool success) {
  return m.feasible ? (success ? 0 : 1) : 2;
}

bool ranks_before(const MultiUavStageMetrics& a, bool a_success, const MultiUavStageMetrics& b,
                  bool b_success) {
  const int ra = design_rank(a, a_success), rb = design_rank(b, b_success);
  if (ra != rb) return ra < rb;
  if (ra == 2) return a.max_relative_violation < b.max_relative_violation;
  return a.objective < b.objective;
}

SolverOptions DesignOptions::default_solver_options() {
  return {{"tolerance", 1e-8}, {"constraint_tolerance", 1e-9}, {"max_iterations", 1000}};
}

double direct_objective_scale(double magnitude) { return objective_scale_for(magnitude, false); }

std::vector<std::vector<Vec2>> design_start_paths(const MultiUavStage& stage) {
  if (!stage.initial_paths.empty()) return stage.initial_paths;
  Paths best = fleet_start_paths(stage, "straight").paths;
  if (stage.objective == DesignObjective::weighted) return best;
  double least = evaluate_multi_uav_stage(stage, best).constraint_violation;
  for (const std::string& family : start_families()) {
    if (least <= kFeasibilityTolerance) break;
    Paths paths = fleet_start_paths(stage, family).paths;
    const double v = evaluate_multi_uav_stage(stage, paths).constraint_violation;
    if (v < least) least = v, best = std::move(paths);
  }
  return best;
}

std::vector<std::string> stage_designer_names() {
  std::vector<std::string> names = builtin_names();
  Registry& r = registry();
  std::lock_guard lock(r.mutex);
  for (const auto& [name, factory] : r.entries) names.push_back(name);
  return names;
}

void register_stage_designer(const std::string& name, StageDesignerFactory factory) {
  if (name.empty() || !factory) {
    throw std::invalid_argument("register_stage_designer: a name and a factory are needed");
  }
  const std::vector<std::string>& builtin = builtin_names();
  if (std::find(builtin.begin(), builtin.end(), name) != builtin.end()) {
    throw std::invalid_argument("register_stage_designer: '" + name + "' is a built-in method");
  }
  Registry& r = registry();
  std::lock_guard lock(r.mutex);
  for (const auto& entry : r.entries) {
    if (entry.first == name) {
      throw std::invalid_argument("register_stage_designer: '" + name + "' is registered already");
    }
  }
  r.entries.emplace_back(name, std::move(factory));
}

// direct's default starts {"straight", "user"}, but the user start alone on the stages where
// it measured as good (issue 20, docs/METHODS.md "Multistart"): one UAV, the weighted
// objective with the paper scaling and eta < 1 (isac montecarlo --runs 40 --method direct at
// eta 0, 0.2, 0.5, 0.8, 12-50 kJ, seeds 1-3: the same mean J, CRB and rate to 4e-7 relative,
// no failure, at half the cost). Elsewhere it measured worse (sensing-only: mean CRB 6% higher
// from the user start, 0.6% from the straight one; the reference and log scalings: a lower
// mean rate; the golden two-UAV one-stage case: the user start alone broke the separation and
// ended 2.7e-4 worse) or was not measured (rate floor, CRB cap), and both starts run. The name
// is the two-start designer's: one designer, whichever it runs. The measurement covered stages
// of at most N_stg = 25 waypoints (kSingleStartMaxWaypoints); longer problems (the mission
// horizon's plans, one-stage missions, a larger design.n_stage) run both starts: on the mission
// horizon's plans the user start alone kept a worse local optimum (35 kJ, comm-only, seed 1:
// 10.003 against 10.080 Mbit/s from both; scripts/mission_fronts.py found comm-only, the
// front's end, beaten on both rate and CRB by the same objective in another scaling).
namespace {
constexpr int kSingleStartMaxWaypoints = 25;

class DirectAutoStarts final : public StageDesigner {
 public:
  DirectAutoStarts(std::unique_ptr<StageDesigner> both, std::unique_ptr<StageDesigner> user)
      : both_(std::move(both)), user_(std::move(user)) {}
  std::string name() const override { return both_->name(); }
  StageDesign design(const MultiUavStage& stage) const override {
    const bool one = stage.uavs.size() == 1 && stage.objective == DesignObjective::weighted &&
                     stage.scaling == ObjectiveScaling::paper && stage.eta < 1.0 &&
                     stage.n_waypoints <= kSingleStartMaxWaypoints;
    return (one ? user_ : both_)->design(stage);
  }

 private:
  std::unique_ptr<StageDesigner> both_, user_;
};
}  // namespace

std::unique_ptr<StageDesigner> make_stage_designer(const std::string& method,
                                                   const DesignOptions& options) {
  std::unique_ptr<StageDesigner> base = make_builtin(method, options);
  if (!base) {
    StageDesignerFactory factory;
    {
      Registry& r = registry();
      std::lock_guard lock(r.mutex);
      for (const auto& [name, f] : r.entries)
        if (name == method) factory = f;
    }
    if (!factory) {
      throw std::invalid_argument("unknown design method '" + method +
                                  "'; valid: " + join(stage_designer_names()));
    }
    return std::make_unique<ConstrainedDesigner>(factory(options));
  }
  const std::vector<std::string>& families = start_families();
  const std::vector<std::string> starts =
      options.starts.empty() ? default_starts(method) : options.starts;
  for (const std::string& f : starts) {
    if (std::find(families.begin(), families.end(), f) == families.end()) {
      throw std::invalid_argument("design starts: '" + f + "' is not one of: " + join(families));
    }
  }
  if (starts != std::vector<std::string>{"straight"}) {
    base = std::make_unique<MultistartDesigner>(std::move(base), starts, !options.starts.empty());
  }
  if (method == "direct" && options.starts.empty()) {
    base = std::make_unique<DirectAutoStarts>(
        std::move(base),
        std::make_unique<MultistartDesigner>(make_builtin(method, options),
                                             std::vector<std::string>{"user"}, false));
  }
  return std::make_unique<ConstrainedDesigner>(std::move(base));
}

std::vector<std::string> default_starts(const std::string& method) {
  if (method == "direct") return {"straight", "user"};
  return {"straight"};
}

MultistartDesigner::MultistartDesigner(std::unique_ptr<StageDesigner> base,
                                       std::vector<std::string> starts, bool explicit_starts)
    : base_(std::move(base)), starts_(std::move(starts)), explicit_starts_(explicit_starts) {}

std::string MultistartDesigner::name() const { return base_->name() + "[" + join(starts_) + "]"; }

StageDesign MultistartDesigner::design(const MultiUavStage& stage) const {
  check_multi_uav_stage(stage);
  if (!stage.initial_paths.empty() && !explicit_starts_) {
    StageDesign d = base_->design(stage);
    d.start = "given";
    return d;
  }
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::pair<std::string, Paths>> paths;
  std::vector<std::string> notes;
  if (!stage.initial_paths.empty()) {
    paths.emplace_back("given", stage.initial_paths);
    notes.emplace_back();
  }
  for (const std::string& f : starts_) {
    MultiUavStage plain = stage;
    plain.initial_paths.clear();
    FleetStartPaths start = fleet_start_paths(plain, f);
    paths.emplace_back(f, std::move(start.paths));
    notes.push_back(start.note);
  }
  StageDesign best;
  bool have = false;
  std::string status;
  StageDesign cost;  // the sums over all starts
  for (std::size_t i = 0; i < paths.size(); ++i) {
    const auto& [family, path] = paths[i];
    StageDesign d = base_->design(from_paths(stage, path));
    d.start = family;
    status += (status.empty() ? "" : "; ") + family + ": " +
              (notes[i].empty() ? "" : notes[i] + "; ") + d.status;
    cost.iterations += d.iterations;
    add_cost(cost, d);
    if (!have || ranks_before(d.metrics, d.success, best.metrics, best.success)) {
      best = std::move(d);
      have = true;
    }
  }
  best.status = "kept " + best.start + (best.metrics.feasible ? "" : " (no feasible point met)") +
                " (" + status + ")";
  mark_constraint(best, stage);
  best.iterations = cost.iterations;
  best.inner_iterations = cost.inner_iterations;
  best.inner_solve_s = cost.inner_solve_s;
  best.evaluation_s = cost.evaluation_s;
  best.linear_solver_s = cost.linear_solver_s;
  best.evaluations = cost.evaluations;
  best.solve_s = seconds_since(t0);
  return best;
}

StageDesign DirectDesigner::design(const MultiUavStage& stage) const {
  check_multi_uav_stage(stage);
  const auto t0 = std::chrono::steady_clock::now();
  std::string start_note;
  Paths start = stage.initial_paths;
  if (start.empty()) {
    FleetStartPaths straight = fleet_start_paths(stage, "straight");
    start = std::move(straight.paths);
    start_note = straight.note;
  }
  const std::unique_ptr<NlpSolver> solver = make_solver(options_.solver, options_.solver_options);
  // The compiled NLP of this stage's shape, shared with every earlier design of it on this
  // thread (design/stage_nlp_cache.hpp); its parameters are this stage's.
  const bool hessian = options_.exact_hessian && solver->uses_hessian();
  std::unique_ptr<CachedDirectNlp> own;
  if (!options_.reuse_compiled_nlp) own = build_direct_stage_nlp(stage, hessian);
  CachedDirectNlp& cached = own ? *own : direct_stage_nlp(stage, hessian);
  const MultiUavStageNlp& problem = cached.problem;
  const CompiledNlp& compiled = cached.compiled;
  const MultiUavStageMetrics m0 = evaluate_multi_uav_stage(stage, start);

  StageDesign d;
  d.method = name();
  d.status = start_note.empty() ? "" : start_note + "; ";
  record(d, m0);
  d.paths = start;
  d.metrics = m0;
  bool kept_success = false;  // the kept point is a solver's (certified) success
  // P2(m) is not convex, and Ipopt can stall on it: multiplier estimates of the wrong sign
  // give the speed and energy constraints negative curvature, Ipopt regularises and crawls,
  // then hits the iteration limit or a failed restoration (docs/METHODS.md; the waypoint unit
  // of TrajectoryBlock removed most of it). The ladder: the solver's default strategy from the
  // start, its robust one from the start (Ipopt: the adaptive barrier update; only for a solver
  // that has one), and when both fail, the default from the SCA design of the same stage (a
  // feasible point near a KKT point, where Ipopt converges in a few iterations). The status
  // names every attempt; the best point met by the one ranking rule is kept (the start if no
  // other ranks before it).
  const double magnitude = magnitude_at(stage, m0);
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
  bool kept_sca = false;  // the kept point is the rescue's SCA design
  bool any_success = false;
  std::string attempts_status;
  for (const Attempt& a : attempts) {
    std::vector<double> x0 = problem.variables(start, stage);
    if (a.from_sca) {
      const StageDesign sca = ScaDesigner(options_).design(stage);
      add_cost(d, sca);
      x0 = problem.variables(sca.paths, stage);
      if (ranks_before(sca.metrics, sca.success, d.metrics, kept_success)) {
        // Not a direct result yet, but a design that ranks before what we have.
        d.paths = sca.paths;
        d.metrics = sca.metrics;
        kept_success = sca.success;
        improved = true;
        kept_sca = true;
      }
    }
    SolveRequest request;
    request.start.x = std::move(x0);
    request.hints = a.hints;
    const SolveResult s = solver->solve_request(compiled, request);
    d.iterations += s.iterations;
    add_cost(d, s);
    attempts_status += (attempts_status.empty() ? "" : ", then ") + s.status + a.note;
    const bool success = s.success && certified(*solver, compiled, s.x, magnitude, attempts_status);
    if (!s.x.empty()) {
      const Paths w = problem.waypoints(s.x);
      const MultiUavStageMetrics m = evaluate_multi_uav_stage(stage, w);
      if (ranks_before(m, success, d.metrics, kept_success)) {
        d.paths = w;
        d.metrics = m;
        kept_success = success;
        improved = true;
        kept_sca = false;
      }
    }
    any_success = any_success || success;
    if (success) break;
  }
  d.status += attempts_status;
  d.success = kept_success;
  if (kept_sca) d.status += " (the SCA design kept)";
  if (any_success && !kept_success) d.status += " (a success not feasible under the exact model)";
  d.fell_back = !improved;
  if (d.fell_back) {
    d.status += d.metrics.feasible ? " (kept the start path)" : " (no feasible point met)";
  }
  mark_constraint(d, stage);
  record(d, d.metrics);
  d.solve_s = seconds_since(t0);
  return d;
}

StageDesign ScaDesigner::design(const MultiUavStage& given) const {
  check_multi_uav_stage(given);
  const auto t0 = std::chrono::steady_clock::now();
  // Phase 1 for a constrained objective whose start misses its floor or cap: the weighted
  // extreme design that pushes towards it (comm-only for a floor, sensing-only for a cap)
  // becomes the start. From a start far from the bound, the convex subproblems are
  // infeasible (the rate bound and the CRB model are tight only near their point) and Ipopt
  // spends its whole iteration limit on each, or fails (measured on stage 1 at a 6.58 Mbit/s
  // floor: 1083 inner iterations and a verdict that flipped with a 0.01 J change of budget).
  MultiUavStage stage = given;
  StageDesign phase1;
  bool have_phase1 = false;
  if (stage.objective != DesignObjective::weighted) {
    const Paths start = design_start_paths(stage);
    const MultiUavStageMetrics at_start = evaluate_multi_uav_stage(stage, start);
    if (!at_start.constraint_met) {
      phase1 = design(from_paths(extreme_of(stage), start));
      have_phase1 = true;
      if (evaluate_multi_uav_stage(stage, phase1.paths).constraint_violation <
          at_start.constraint_violation) {
        stage.initial_paths = phase1.paths;
      }
    }
  }
  const std::unique_ptr<NlpSolver> solver = make_solver(options_.solver, options_.solver_options);
  // The subproblem of this stage's shape, compiled once per thread and rebound to this stage
  // (design/stage_nlp_cache.hpp); without reuse, one built and compiled for this design.
  const MultiUavScaOptions sca_options{.proximal = options_.sca_proximal,
                                       .crb_curvature = options_.sca_crb_curvature};
  const Paths start = design_start_paths(stage);
  std::shared_ptr<CachedScaProblem> cached;
  std::optional<MultiUavScaProblem> own;
  if (options_.reuse_compiled_nlp) {
    cached = sca_stage_problem(stage, start, sca_options, solver->uses_hessian());
  } else {
    own.emplace(stage, start, sca_options);
  }
  const MultiUavScaProblem& problem = cached ? cached->problem : *own;
  const MultiUavStageMetrics m0 = problem.evaluate(problem.waypoints(problem.initial_point()));
  const double magnitude = magnitude_at(stage, m0);
  SolveHints hints;
  hints.objective_scale = objective_scale_for(magnitude, true);
  // Each subproblem starts from the previous iterate, a feasible point near its solution: a
  // small initial barrier parameter halves Ipopt's iterations on the default scenario at the
  // same optima (measured: 1546 -> 893 inner iterations per mission). The warm-started
  // subproblems after the first start lower still (ScaOptions::warm_barrier, 1e-7: 134 -> 92
  // Ipopt iterations per stage solve, the same mean J; docs/PERFORMANCE.md).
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
  // one before. Only an inner solver failure, or an end that is not feasible, is.
  d.success = r.feasible && (r.converged || r.status == "Iteration_Limit");
  d.paths = problem.waypoints(r.point);
  if (d.success && !solver->tests_first_order()) {
    // On the exact stage NLP: at a fixed point its KKT conditions are the subproblem's.
    const MultiUavStageNlp exact(stage, d.paths);
    d.success = certified(*solver, CompiledNlp(exact.nlp()), exact.variables(d.paths, stage),
                          magnitude, d.status);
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
  // iterate by construction; only a start that was not feasible (a floor or cap never met, a
  // separation the start paths could not keep) leaves it infeasible.
  d.metrics = problem.evaluate(d.paths);
  if (have_phase1) {
    d.iterations += phase1.iterations;
    add_cost(d, phase1);
    d.status += " (started from the " +
                std::string(stage.objective == DesignObjective::rate_floor ? "comm" : "sensing") +
                "-only design: " + phase1.status + ")";
  }
  mark_constraint(d, stage);
  d.solve_s = seconds_since(t0);
  return d;
}

StageDesign PolishedDesigner::design(const MultiUavStage& stage) const {
  const auto t0 = std::chrono::steady_clock::now();
  StageDesign sca = ScaDesigner(options_).design(stage);
  DesignOptions direct_options = options_;
  direct_options.direct_sca_rescue = false;  // its start is the SCA design already
  const StageDesign direct = DirectDesigner(direct_options).design(from_paths(stage, sca.paths));
  const bool direct_better = ranks_before(direct.metrics, direct.success, sca.metrics, sca.success);
  StageDesign d = sca;
  d.method = name();
  if (direct_better) {
    d.paths = direct.paths;
    d.metrics = direct.metrics;
  }
  // The histories run on: SCA's iterations, then direct's final point.
  d.objective_history.push_back(direct.metrics.objective);
  d.crb_history.push_back(direct.metrics.sensing_m2);
  d.rate_history.push_back(direct.metrics.rate_mean_bps);
  d.iterations = sca.iterations + direct.iterations;
  add_cost(d, direct);  // d started as the SCA design, with its cost
  d.status = "sca: " + sca.status + "; direct: " + direct.status +
             (direct_better ? " (kept)" : " (not better; SCA kept)");
  // The design returned is the kept one; its solver's outcome is the design's (the status
  // still names both).
  d.success = direct_better ? direct.success : sca.success;
  d.fell_back = sca.fell_back && !direct_better;
  d.infeasible = false;  // re-judged for the design kept
  mark_constraint(d, stage);
  d.solve_s = seconds_since(t0);
  return d;
}

}  // namespace isac
