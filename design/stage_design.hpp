// StageDesigner: one interface for the methods that solve a stage P2(m) of U >= 1 UAVs and
// T >= 1 targets (problems/model/multi_uav_stage_nlp.hpp, MultiUavStage): `sca`, `direct` and
// `sca+direct`, each with multistart, the certificate, the robust retry, the constrained
// objectives' bound handling and a compiled-problem cache. A single UAV is the case U = T = 1;
// there is no second designer.
//
// Contract
//  - `design` returns paths feasible under the exact model (every UAV's speed, box and energy
//    with the exact P(V), the separation of every pair at every slot, and a rate floor or CRB
//    cap, within kFeasibilityTolerance relative) whenever it met such a point. The points met
//    are the start paths and every solver end point (SCA: every iterate, which its line search
//    keeps feasible). When the solver ends on a point that is not feasible, the best point met
//    is returned and `fell_back` is set. Only when no feasible point was met is an infeasible
//    one returned: the one of least violation, with metrics.feasible false and `success` false.
//  - One ranking rule everywhere (starts, ladder rungs, families): feasible points that a solver
//    reported as successes first, then feasible points, each by the exact objective J; then the
//    rest by their violation (rank_designs below). Ties keep the earlier.
//  - A solver failure is never hidden: `status` carries the solver's own status text and
//    `success` is false. design() throws only for invalid input (std::invalid_argument).
//  - A solver without a first-order test of its own (NlpSolver::tests_first_order, NLopt) counts
//    a success only when the point is certified KKT on the exact stage NLP at the objective's
//    order-one scale (kDesignKktTolerance); a point that is not is a failure, and the status
//    says so.
//  - Constrained objectives (MultiUavStage::objective "rate-floor" or "crb-cap"): a design that
//    does not meet its floor or cap under the exact model is returned as the best point found,
//    with `infeasible` set, `success` false and a status that starts with
//    "Infeasible_Constraint: " and names the bound and the value reached. It is never relaxed.
//  - A new method or variant implements StageDesigner and registers a name with
//    register_stage_designer (examples/ shows one); make_stage_designer finds it by name.
#pragma once

#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "isac/problems/model/multi_uav_stage_nlp.hpp"
#include "isac/solvers/nlp_solver.hpp"
#include "isac/solvers/sca_solver.hpp"

namespace isac {

struct StageDesign {
  std::string method;
  std::vector<std::vector<Vec2>> paths;   // per UAV, s_u(1..N_m), m
  MultiUavStageMetrics metrics;           // exact model, at the design target estimates
  int iterations = 0;                     // SCA iterations, or NLP solver iterations for direct
  int inner_iterations = 0;               // NLP solver iterations in total
  std::vector<double> objective_history;  // J at the start and after every iteration
  std::vector<double> crb_history;        // C, the sensing term (m^2), same indexing
  std::vector<double> rate_history;       // R, the mean rate over the UAVs (bit/s), same indexing
  std::string status;
  bool success = false;
  bool fell_back = false;
  bool infeasible = false;  // the objective's rate floor or CRB cap is not met (see above)
  // When infeasible: the bound and the value reached, e.g. "rate floor 6e+06 bit/s not met
  // (mean rate 5.9e+06 bit/s)", the text `status` starts with after "Infeasible_Constraint: ".
  std::string bound_missed;
  // Infeasible because even the extreme design (comm-only for a floor, sensing-only for a cap)
  // misses the bound: no design of this stage reaches it, and that design is returned.
  // `extreme_success` is its own solver verdict (`success` is false, as for every infeasible
  // design). A mission clips such a stage's bound to what it reaches (estimation/mission.hpp).
  bool bound_unreachable = false;
  bool extreme_success = false;
  // A relative bound (design.rate_floor_fraction, design.crb_cap_factor): the absolute floor
  // (bit/s) or cap (m^2) its extreme design set; NAN for a fixed bound and "weighted".
  double relative_bound = std::numeric_limits<double>::quiet_NaN();
  bool from_cache = false;  // returned by a DesignCache (solve_s is the original design's)
  double solve_s = 0.0;
  std::string start = "straight";  // the start family of the design kept (multistart)
  // Where solve_s went (s): inside the NLP solver runs, and of that in the project's
  // evaluations and in the solver's linear algebra (SolveResult's split, summed).
  double inner_solve_s = 0.0;
  double evaluation_s = 0.0;
  double linear_solver_s = 0.0;
  EvaluationCounts evaluations;  // of the NLP solver runs, summed (SCA: of its subproblems)

  // The one UAV's path (U = 1).
  const std::vector<Vec2>& waypoints() const { return paths.front(); }
};

struct DesignOptions {
  // The NLP solver of every method (solvers/solver_registry.hpp: the direct NLP, the SCA
  // subproblems) and its options by the registry's names. The designers ask the solver for
  // intents only (SolveHints: objective scaling, barrier start, multiplier start, a robust
  // retry); solver-specific tuning goes into `solver_options`.
  std::string solver = "ipopt";
  SolverOptions solver_options = default_solver_options();
  ScaOptions sca;
  // direct: false builds no Hessian (a solver that uses one then runs on its quasi-Newton
  // approximation: Ipopt's limited-memory BFGS). A solver with uses_hessian() false never
  // gets one.
  bool exact_hessian = true;
  double sca_proximal = 0.0;      // sca: proximal weight rho of the subproblem
  bool sca_crb_curvature = true;  // sca: the CRB models' convex curvature
  // direct and sca: reuse this thread's compiled NLP (direct) or SCA subproblem (sca) of the
  // stage's shape across starts and stages, setting only its parameters
  // (design/stage_nlp_cache.hpp); false compiles one per design. The same functions either
  // way, bitwise the same designs (tested); measured: the set-up was ~30% of a direct stage
  // solve at N = 25 and 7.4% of an SCA mission before.
  bool reuse_compiled_nlp = true;
  // direct: when the solver fails from the start paths, solve again from the SCA design (the
  // last rung of DirectDesigner's ladder).
  bool direct_sca_rescue = true;
  // Multistart (design.starts): the start families tried, in this order (start_families() in
  // problems/model/start_paths.hpp; per UAV, problems/model/fleet_paths.hpp). One entry: a single
  // solve from it. Several: the method runs from each, and the best by the one ranking rule is
  // kept (ties: the earlier family).
  // Empty: the method's default, what measured best (docs/METHODS.md): {"straight"} for sca
  // and sca+direct, {"straight", "user"} for direct (from the straight start alone, direct
  // ends in a sensing-heavy local optimum of late, energy-tight stages; the user start finds
  // the better one at twice the cost), except {"user"} alone where that measured as good: one
  // UAV, the weighted objective with the paper scaling, eta < 1 (DirectAutoStarts in
  // stage_design.cpp).
  std::vector<std::string> starts;
  // The designs' tolerances, by the generic names every solver takes: tolerance 1e-8,
  // constraint_tolerance 1e-9, max_iterations 1000.
  static SolverOptions default_solver_options();
  // The same (IpoptSolver takes the generic names); the name from before the registry.
  static SolverOptions default_ipopt_options() { return default_solver_options(); }
};

// Lower is better: 0 a feasible point a solver reported as a success, 1 another feasible
// point, 2 an infeasible one (the one ranking rule of the contract).
int design_rank(const MultiUavStageMetrics& m, bool success);
// Whether (a, a_success) ranks strictly before (b, b_success): by rank, then J (ranks 0 and 1)
// or the violation (rank 2).
bool ranks_before(const MultiUavStageMetrics& a, bool a_success, const MultiUavStageMetrics& b,
                  bool b_success);

// The objective scale the direct designer asks its solver for (SolveHints::objective_scale;
// 0: none), for an objective whose terms have the size `magnitude` at the start
// (objective_magnitude): small objectives are scaled up to order one, larger ones left alone.
// Scaling an objective of order one or more down made Ipopt slower (19 -> 562 iterations at
// N = 25, eta = 0.5), and did not help SLSQP either (docs/SOLVERS.md, "SLSQP and the scale").
double direct_objective_scale(double magnitude);

// The start paths of a design: stage.initial_paths when given, else the straight family's,
// except that for a constrained objective whose straight paths miss its floor or cap, the start
// family that misses it least (start_families() order on ties; none misses it: the first that
// meets it). SCA needs this: from a start far below a rate floor its convex subproblems are
// infeasible (the rate bound is tight only near the start) and each costs Ipopt's whole
// iteration limit (docs/METHODS.md, "Constrained designs").
std::vector<std::vector<Vec2>> design_start_paths(const MultiUavStage& stage);

class StageDesigner {
 public:
  virtual ~StageDesigner() = default;
  // The name a DesignCache keys by: distinct for designers that design differently.
  virtual std::string name() const = 0;
  virtual StageDesign design(const MultiUavStage& stage) const = 0;
};

// A designer by name: "sca", "direct", "sca+direct", or one registered with
// register_stage_designer. The built-in three are wrapped in a MultistartDesigner unless the
// starts (options.starts, or default_starts(method) when empty) are {"straight"}, and every
// designer it returns handles the constrained objectives the same way: for a rate floor (CRB
// cap) that the start paths miss, the comm-only (sensing-only) design is made first; when it
// misses the bound too, the stage is infeasible and that design (the most rate, or least C,
// found) is returned as such without a constrained solve; otherwise the constrained design
// starts from it. Throws std::invalid_argument naming the valid methods or start families.
std::unique_ptr<StageDesigner> make_stage_designer(const std::string& method,
                                                   const DesignOptions& options = {});
// The built-in methods, then the registered ones, in registration order.
std::vector<std::string> stage_designer_names();
// The start families a method uses when DesignOptions::starts is empty.
std::vector<std::string> default_starts(const std::string& method);

// A variant registered by name (e.g. a worst-case CRB with a rate floor per UAV,
// examples/per_uav_rate_floor.cpp): the factory gets the options make_stage_designer was called
// with; make_stage_designer wraps what it makes in the constrained objectives' handling as for
// the built-in methods. A registered designer gets every stage a mission or a front designs:
// its own objective's, and the weighted extremes (eta 0 or 1, any scaling) of missions,
// fronts and that handling. Registering a name twice,
// or a built-in name, throws std::invalid_argument. Thread-safe.
using StageDesignerFactory =
    std::function<std::unique_ptr<StageDesigner>(const DesignOptions& options)>;
void register_stage_designer(const std::string& name, StageDesignerFactory factory);

class DirectDesigner : public StageDesigner {
 public:
  explicit DirectDesigner(DesignOptions options) : options_(std::move(options)) {}
  std::string name() const override { return "direct"; }
  StageDesign design(const MultiUavStage& stage) const override;

 private:
  DesignOptions options_;
};

class ScaDesigner : public StageDesigner {
 public:
  explicit ScaDesigner(DesignOptions options) : options_(std::move(options)) {}
  std::string name() const override { return "sca"; }
  StageDesign design(const MultiUavStage& stage) const override;

 private:
  DesignOptions options_;
};

// SCA, then the direct NLP started from the SCA paths; the better design is kept (the one
// ranking rule). The SCA gets to a good basin robustly, the exact NLP then finishes it
// (docs/METHODS.md).
class PolishedDesigner : public StageDesigner {
 public:
  explicit PolishedDesigner(DesignOptions options) : options_(std::move(options)) {}
  std::string name() const override { return "sca+direct"; }
  StageDesign design(const MultiUavStage& stage) const override;

 private:
  DesignOptions options_;
};

// Runs `base` from every start family of `starts` and keeps the best by the one ranking rule.
// A stage with initial_paths given: with `explicit_starts` (the user listed the families) those
// paths are tried first, as "given", beside them; otherwise (the method's default starts) only
// they are used, as a plain designer would. The design's status names every start's outcome;
// its iteration counts and times are the sums.
class MultistartDesigner : public StageDesigner {
 public:
  MultistartDesigner(std::unique_ptr<StageDesigner> base, std::vector<std::string> starts,
                     bool explicit_starts = true);
  std::string name() const override;  // e.g. "direct[straight,user]" (distinct cache keys)
  StageDesign design(const MultiUavStage& stage) const override;

 private:
  std::unique_ptr<StageDesigner> base_;
  std::vector<std::string> starts_;
  bool explicit_starts_ = true;
};

}  // namespace isac
