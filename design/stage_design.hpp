// StageDesigner: one interface for the methods that solve P2(m); `direct` and `sca` today.
//
// Contract
//  - `design` returns waypoints feasible under the exact model (speed, box, energy with the
//    exact P(V), within kFeasibilityTolerance relative). When the solver ends on an infeasible
//    point, the method returns its last feasible iterate instead and sets `fell_back`.
//  - A solver failure is never hidden: `status` carries the solver's own status text and
//    `success` is false. design() throws only for invalid input (std::invalid_argument).
//  - Constrained objectives (StageSetup::objective "rate-floor" or "crb-cap"): a design that
//    does not meet its floor or cap under the exact model is returned as the best point found,
//    with `infeasible` set, `success` false and a status that starts with
//    "Infeasible_Constraint: " and names the bound and the value reached. It is never relaxed.
//  - A new method (another NLP solver, another convexification) implements StageDesigner and
//    registers a name in make_stage_designer.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "isac/problems/model/stage.hpp"
#include "isac/solvers/nlp_solver.hpp"
#include "isac/solvers/sca_solver.hpp"

namespace isac {

struct StageDesign {
  std::string method;
  std::vector<Vec2> waypoints;            // s(1..N_m), m
  StageMetrics metrics;                   // exact model, at the design target estimate
  int iterations = 0;                     // SCA iterations, or NLP solver iterations for direct
  int inner_iterations = 0;               // NLP solver iterations in total
  std::vector<double> objective_history;  // J at the start and after every iteration
  std::vector<double> crb_history;        // CRB~ (m^2), same indexing
  std::vector<double> rate_history;       // Rbar (bit/s), same indexing
  std::string status;
  bool success = false;
  bool fell_back = false;
  bool infeasible = false;  // the objective's rate floor or CRB cap is not met (see above)
  // Infeasible because even the extreme design (comm-only for a floor, sensing-only for a cap)
  // misses the bound: no design of this stage reaches it, and that design is returned.
  // `extreme_success` is its own solver verdict (`success` is false, as for every infeasible
  // design). A mission clips such a stage's bound to what it reaches (estimation/mission.hpp).
  bool bound_unreachable = false;
  bool extreme_success = false;
  bool from_cache = false;  // returned by a DesignCache (solve_s is the original design's)
  double solve_s = 0.0;
  // Where solve_s went (s): inside the NLP solver runs, and of that in the project's
  // evaluations and in the solver's linear algebra (SolveResult's split, summed).
  std::string start = "straight";  // the start family of the design kept (multistart)
  double inner_solve_s = 0.0;
  double evaluation_s = 0.0;
  double linear_solver_s = 0.0;
  EvaluationCounts evaluations;  // of the NLP solver runs, summed (SCA: of its subproblems)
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
  double sca_proximal = 0.0;      // sca: proximal weight rho of the subproblem (ScaStageOptions)
  bool sca_crb_curvature = true;  // sca: the CRB model's convex curvature (ScaStageOptions)
  // direct and sca: reuse this thread's compiled NLP (direct) or SCA subproblem (sca) of the
  // stage's shape (length, constants, objective form; sca also its options) across starts and
  // stages, setting only its parameters (design/stage_nlp_cache.hpp); false compiles one per
  // design. The same functions either way, bitwise the same designs (tested); measured: the
  // set-up was ~30% of a direct stage solve at N = 25 and 7.4% of an SCA mission before.
  bool reuse_compiled_nlp = true;
  // direct: when Ipopt fails from the start path, solve again from the SCA design (the last
  // rung of DirectDesigner's ladder).
  bool direct_sca_rescue = true;
  // Multistart (design.starts): the start families tried, in this order (start_families() in
  // problems/model/stage.hpp). One entry: a single solve from it. Several: the method runs from
  // each, and the best feasible design that reports success is kept (ties: the earlier
  // family), else the best feasible one.
  // Empty: the method's default, what measured best (docs/METHODS.md): {"straight"} for sca
  // and sca+direct, {"straight", "user"} for direct (from the straight start alone, direct
  // ends in a sensing-heavy local optimum of late, energy-tight stages; the user start finds
  // the better one at twice the cost).
  std::vector<std::string> starts;
  // The designs' tolerances, by the generic names every solver takes: tolerance 1e-8,
  // constraint_tolerance 1e-9, max_iterations 1000.
  static SolverOptions default_solver_options();
  // The same (IpoptSolver takes the generic names); the name from before the registry.
  static SolverOptions default_ipopt_options() { return default_solver_options(); }
};

// The objective scale the direct designer asks its solver for (SolveHints::objective_scale;
// 0: none), for an objective whose terms have the size `magnitude` at the start
// (objective_magnitude): small objectives are scaled up to order one, larger ones left alone.
// Scaling an objective of order one or more down made Ipopt slower (19 -> 562 iterations at
// N = 25, eta = 0.5), and did not help SLSQP either (docs/SOLVERS.md, "SLSQP and the scale").
double direct_objective_scale(double magnitude);

class StageDesigner {
 public:
  virtual ~StageDesigner() = default;
  virtual std::string name() const = 0;
  virtual StageDesign design(const ModelConstants& k, const StageSetup& setup) const = 0;
};

// "sca", "direct" or "sca+direct", wrapped in a MultistartDesigner unless the starts
// (options.starts, or default_starts(method) when empty) are {"straight"}; throws
// std::invalid_argument naming the valid methods or start families otherwise. Every designer
// it returns handles the constrained objectives the same way: for a rate floor (CRB cap) that
// the start path misses, the comm-only (sensing-only) design is made first; when it misses the
// bound too, the stage is infeasible and that design (the most rate, or least CRB~, found) is
// returned as such without a constrained solve; otherwise the constrained design starts from it.
std::unique_ptr<StageDesigner> make_stage_designer(const std::string& method,
                                                   const DesignOptions& options = {});
std::vector<std::string> stage_designer_names();
// The start families a method uses when DesignOptions::starts is empty.
std::vector<std::string> default_starts(const std::string& method);

class DirectDesigner : public StageDesigner {
 public:
  explicit DirectDesigner(DesignOptions options) : options_(std::move(options)) {}
  std::string name() const override { return "direct"; }
  StageDesign design(const ModelConstants& k, const StageSetup& setup) const override;

 private:
  DesignOptions options_;
};

// SCA, then the direct NLP started from the SCA path; the better feasible design is kept.
// The SCA gets to a good basin robustly, the exact NLP then finishes it (docs/METHODS.md).
class PolishedDesigner : public StageDesigner {
 public:
  explicit PolishedDesigner(DesignOptions options) : options_(std::move(options)) {}
  std::string name() const override { return "sca+direct"; }
  StageDesign design(const ModelConstants& k, const StageSetup& setup) const override;

 private:
  DesignOptions options_;
};

class ScaDesigner : public StageDesigner {
 public:
  explicit ScaDesigner(DesignOptions options) : options_(std::move(options)) {}
  std::string name() const override { return "sca"; }
  StageDesign design(const ModelConstants& k, const StageSetup& setup) const override;

 private:
  DesignOptions options_;
};

// Runs `base` from every start family of `starts` and keeps the best (see
// DesignOptions::starts). A setup with initial_waypoints given: with `explicit_starts` (the
// user listed the families) that path is tried first, as "given", beside them; otherwise (the
// method's default starts) only that path is used, as a plain designer would. The design's
// status names every start's outcome; its iteration counts and times are the sums.
class MultistartDesigner : public StageDesigner {
 public:
  MultistartDesigner(std::unique_ptr<StageDesigner> base, std::vector<std::string> starts,
                     bool explicit_starts = true);
  std::string name() const override;  // e.g. "direct[straight,user]" (distinct cache keys)
  StageDesign design(const ModelConstants& k, const StageSetup& setup) const override;

 private:
  std::unique_ptr<StageDesigner> base_;
  std::vector<std::string> starts_;
  bool explicit_starts_ = true;
};

}  // namespace isac
