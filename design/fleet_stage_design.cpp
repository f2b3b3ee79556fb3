#include "isac/design/fleet_stage_design.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <stdexcept>

#include "isac/design/fleet_sca.hpp"
#include "isac/problems/model/fleet_paths.hpp"
#include "isac/solvers/kkt_certificate.hpp"
#include "isac/solvers/solver_registry.hpp"

namespace isac {
namespace {

std::string joined(const std::vector<std::string>& items, const char* sep = ", ") {
  std::string out;
  for (const std::string& i : items) out += (out.empty() ? "" : sep) + i;
  return out;
}

// The compiled multi-UAV NLP of a stage shape, reused across starts and stages on one thread
// (as design/stage_nlp_cache.hpp does for one UAV: the set-up costs about one solve).
struct CachedFleetNlp {
  MultiUavStageNlp problem;
  CompiledNlp compiled;
};

constexpr std::size_t kMaxShapes = 8;

std::unique_ptr<CachedFleetNlp> build_fleet_nlp(const MultiUavStage& stage, bool hessian) {
  // The start path only gives the Nlp its x_start, which is never used (every solve passes
  // its own start).
  const std::vector<std::vector<Vec2>> start(
      stage.uavs.size(),
      std::vector<Vec2>(static_cast<std::size_t>(stage.n_waypoints), stage.starts.front()));
  MultiUavStageNlp problem(stage, start);
  CompiledNlp compiled(problem.nlp(), {.hessian = hessian});
  return std::make_unique<CachedFleetNlp>(CachedFleetNlp{std::move(problem), std::move(compiled)});
}

CachedFleetNlp& cached_fleet_nlp(const MultiUavStage& stage, bool hessian) {
  thread_local std::map<std::string, std::unique_ptr<CachedFleetNlp>> cache;
  const std::string key = multi_uav_shape_key(stage) + (hessian ? "|H" : "|-");
  auto it = cache.find(key);
  if (it == cache.end()) {
    if (cache.size() >= kMaxShapes) cache.clear();
    it = cache.emplace(key, build_fleet_nlp(stage, hessian)).first;
  }
  return *it->second;
}

// The size of the objective's terms at a point (objective_magnitude of the stage model): the
// scale for the solver's objective-scaling hint.
double magnitude(const MultiUavStage& s, const MultiUavStageMetrics& m) {
  return objective_magnitude(objective_weights(s), m.sensing_m2, m.rate_avg_bps);
}

// A success of a solver without a first-order test of its own (NLopt's tests are on changes
// of f and x) counts only when the point is certified KKT on the same NLP, as the single-UAV
// designers do (design/stage_design.cpp, kDesignKktTolerance there).
bool certified(const NlpSolver& solver, const CompiledNlp& nlp, const std::vector<double>& x,
               double size, std::string& status) {
  if (solver.tests_first_order()) return true;
  CertificateOptions o;
  if (std::isfinite(size) && size > 0.0) o.objective_scale = 1.0 / size;
  o.kkt_tolerance = 1e-4;
  const Certificate c = certify(nlp, x, {}, {}, {}, o);
  if (c.verdict != "not-kkt") return true;
  status += " (not a KKT point: stationarity " + std::to_string(c.stationarity) + ")";
  return false;
}

// A point met, with what is known of it.
struct Candidate {
  std::vector<std::vector<Vec2>> waypoints;
  MultiUavStageMetrics metrics;
  bool success = false;  // a solver end point that reported success
  std::string family;
};

// Lower is better: feasible successes, then feasible points, then the rest by violation.
bool better(const Candidate& a, const Candidate& b) {
  const auto rank = [](const Candidate& c) { return c.metrics.feasible ? (c.success ? 0 : 1) : 2; };
  if (rank(a) != rank(b)) return rank(a) < rank(b);
  if (rank(a) == 2) return a.metrics.max_relative_violation < b.metrics.max_relative_violation;
  return a.metrics.objective < b.metrics.objective;
}

FleetStageDesign design_direct(const MultiUavStage& stage, const DesignOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<std::string> families =
      options.starts.empty() ? std::vector<std::string>{"straight", "user"} : options.starts;
  const std::vector<std::string>& known = fleet_start_families();
  for (const std::string& f : families) {
    if (std::find(known.begin(), known.end(), f) == known.end()) {
      throw std::invalid_argument("fleet stage design: start family '" + f +
                                  "' is not one of: " + joined(known));
    }
  }
  const std::unique_ptr<NlpSolver> solver = make_solver(options.solver, options.solver_options);
  const bool hessian = options.exact_hessian && solver->uses_hessian();
  std::unique_ptr<CachedFleetNlp> own;
  if (!options.reuse_compiled_nlp) own = build_fleet_nlp(stage, hessian);
  CachedFleetNlp& cached = own ? *own : cached_fleet_nlp(stage, hessian);
  const MultiUavStageNlp& problem = cached.problem;
  CompiledNlp& compiled = cached.compiled;
  compiled.set_parameters(problem.parameters(stage));

  FleetStageDesign d;
  d.method = "direct";
  Candidate best;
  bool have = false;
  bool best_is_a_start = false;
  for (const std::string& family : families) {
    const FleetStartPaths start = fleet_start_paths(stage, family);
    Candidate c0{start.paths, evaluate_multi_uav_stage(stage, start.paths), false, family};
    std::string status = family + ": " + (start.note.empty() ? "" : start.note + "; ");
    SolveHints first;
    first.objective_scale = direct_objective_scale(magnitude(stage, c0.metrics));
    std::vector<std::pair<SolveHints, std::string>> attempts{{first, ""}};
    if (solver->has_robust_strategy()) {
      SolveHints robust = first;
      robust.robust = true;
      attempts.emplace_back(robust, " (robust strategy)");
    }
    Candidate kept = c0;  // the family's best point met
    bool solver_point_kept = false;
    for (std::size_t a = 0; a < attempts.size(); ++a) {
      SolveRequest request;
      request.start.x = problem.variables(start.paths, stage);
      request.hints = attempts[a].first;
      const SolveResult s = solver->solve_request(compiled, request);
      d.iterations += s.iterations;
      d.inner_iterations += s.iterations;
      status += (a == 0 ? "" : ", then ") + s.status + attempts[a].second;
      const bool success =
          s.success && certified(*solver, compiled, s.x, magnitude(stage, c0.metrics), status);
      if (!s.x.empty()) {
        const std::vector<std::vector<Vec2>> w = problem.waypoints(s.x);
        Candidate c{w, evaluate_multi_uav_stage(stage, w), success, family};
        // A solver point replaces the family's best point met when it ranks better (a
        // feasible success beats any failure; among feasible points the lower objective).
        if (better(c, kept)) {
          kept = std::move(c);
          solver_point_kept = true;
        }
      }
      if (success) break;
    }
    if (!solver_point_kept && kept.metrics.feasible) status += " (kept the start path)";
    d.status += (d.status.empty() ? "" : "; ") + status;
    if (!have || better(kept, best)) {
      best = std::move(kept);
      best_is_a_start = !solver_point_kept;
      have = true;
    }
  }
  d.waypoints = best.waypoints;
  d.objective = best.metrics.objective;
  d.crb_m2 = best.metrics.crb_m2;
  d.rate_avg_bps = best.metrics.rate_avg_bps;
  d.energy_j = best.metrics.energy_j;
  d.min_distance_m = best.metrics.min_distance_m;
  d.feasible = best.metrics.feasible;
  d.max_relative_violation = best.metrics.max_relative_violation;
  d.start = best.family;
  d.success = best.success && best.metrics.feasible;
  d.fell_back = best_is_a_start;
  d.status = "kept " + best.family + (d.feasible ? "" : " (no feasible point met)") + " (" +
             d.status + ")";
  d.solve_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return d;
}

}  // namespace

std::vector<std::string> fleet_design_methods() { return {"direct", "sca"}; }

FleetStageDesign design_fleet_stage(const MultiUavStage& stage, const FleetDesignOptions& options) {
  if (options.method == "sca") return design_fleet_stage_sca(stage, options.design);
  if (options.method != "direct") {
    throw std::invalid_argument("fleet stage design: method '" + options.method +
                                "' is not one of: " + joined(fleet_design_methods()));
  }
  check_multi_uav_stage(stage);
  return design_direct(stage, options.design);
}

}  // namespace isac
