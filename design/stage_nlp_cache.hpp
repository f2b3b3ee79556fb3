// The compiled direct NLP and SCA subproblem of a stage, reused by every design of the same
// shape.
//
// Building P2(m)'s graphs and compiling f, its gradient, g, the Jacobian and the Hessian of
// the Lagrangian costs as much as a whole Ipopt solve at N = 25 (docs/PERFORMANCE.md), and
// the direct method did it once per start and per stage. Everything about a stage except its
// length, the model constants and the objective's form is a parameter of the NLP
// (problems/model/stage_symbols.hpp), so one compiled problem serves every stage, start and energy
// budget of that shape: only the parameter values change (StageSymbols::parameter_values).
//
// Contract
//  - direct_stage_nlp(k, setup, hessian) returns this thread's cached problem for the key
//    (model_key(k), setup.n_waypoints, setup.objective, setup.scaling, hessian), building it
//    on first use, with its parameters set to `setup`'s. The reference stays valid until the
//    next call on the same thread (the cache may be cleared when it holds many shapes).
//  - Results do not depend on the cache: the compiled functions are those a new build would
//    make (the same graphs), and every evaluation reads only x and the parameters.
//  - One cache per thread (a CompiledNlp is one thread's): no locking, no sharing.
//
// The SCA subproblem (problems/model/sca_stage_problem.hpp) likewise: building P2'''(m)'s graphs
// and compiling them was 7.4% of an SCA mission (docs/PERFORMANCE.md), once per stage design. Its
// stage data, linearisation point and curvature are parameters, so one ScaStageProblem of a
// shape is rebound to each new stage (ScaStageProblem::rebind: initial point and parameter
// values as a new build would have them) and ScaSolver sets all its parameters before every
// inner solve.
//  - sca_stage_problem(k, setup, options, hessian) returns this thread's problem for the key
//    (model_key(k), setup.n_waypoints, setup.objective, setup.scaling, options.proximal (exact),
//    options.crb_curvature, hessian), rebound to `setup`. Shared: an entry still held by a
//    caller survives the cache starting afresh, and one that is in use (a caller up the stack
//    holds it) is not handed out again: a new, uncached problem is built instead.
//  - Designs do not depend on it (tests/solve_engine_speed_test.cpp: bitwise the same).
#pragma once

#include <memory>

#include "isac/problems/model/direct_stage_nlp.hpp"
#include "isac/problems/model/sca_stage_problem.hpp"
#include "isac/problems/model/stage.hpp"
#include "isac/problems/nlp/nlp.hpp"

namespace isac {

struct CachedDirectNlp {
  DirectStageNlp problem;  // its symbols convert waypoints; its own parameter values are stale
  CompiledNlp compiled;    // parameters: the last setup's
};

CachedDirectNlp& direct_stage_nlp(const ModelConstants& k, const StageSetup& setup, bool hessian);

// A new compiled problem for `setup` (what the cache builds; DesignOptions::reuse_compiled_nlp
// false uses one per design).
std::unique_ptr<CachedDirectNlp> build_direct_stage_nlp(const ModelConstants& k,
                                                        const StageSetup& setup, bool hessian);

// Compiled problems built so far on this thread (for tests: a second design of the same shape
// adds none).
int direct_stage_nlp_builds();

struct CachedScaProblem {
  CachedScaProblem(const ModelConstants& k, const StageSetup& setup, const ScaStageOptions& options,
                   bool hessian)
      : problem(k, setup, options), compiled(problem.subproblem(), {.hessian = hessian}) {}
  ScaStageProblem problem;  // rebound to the last setup
  CompiledNlp compiled;     // of problem.subproblem(); ScaSolver sets its parameters
};

std::shared_ptr<CachedScaProblem> sca_stage_problem(const ModelConstants& k,
                                                    const StageSetup& setup,
                                                    const ScaStageOptions& options, bool hessian);

// A new problem for `setup` (what the cache builds). DesignOptions::reuse_compiled_nlp false
// does not come here: ScaDesigner then builds a ScaStageProblem and lets ScaSolver compile it,
// the path from before the cache.
std::unique_ptr<CachedScaProblem> build_sca_stage_problem(const ModelConstants& k,
                                                          const StageSetup& setup,
                                                          const ScaStageOptions& options,
                                                          bool hessian);

// SCA problems built so far on this thread by the cache (for tests, as direct_stage_nlp_builds).
int sca_stage_problem_builds();

}  // namespace isac
