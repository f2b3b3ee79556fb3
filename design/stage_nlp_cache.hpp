// The compiled direct NLP and SCA subproblem of a stage, reused by every design of the same
// shape.
//
// Building P2(m)'s graphs and compiling f, its gradient, g, the Jacobian and the Hessian of
// the Lagrangian costs as much as a whole Ipopt solve at N = 25 (docs/PERFORMANCE.md), and
// the direct method did it once per start and per stage. Everything about a stage except its
// shape (U, T, N, the model constants, the objectives' forms: multi_uav_shape_key) is a
// parameter of the NLP (problems/model/multi_uav_stage_nlp.hpp), so one compiled problem serves
// every stage, start and energy budget of that shape: only the parameter values change
// (MultiUavStageNlp::parameters).
//
// Contract
//  - direct_stage_nlp(stage, hessian) returns this thread's cached problem for the key
//    (multi_uav_shape_key(stage), hessian), building it on first use, with its parameters set to
//    `stage`'s. The reference stays valid until the next call on the same thread (the cache may
//    be cleared when it holds many shapes).
//  - Results do not depend on the cache: the compiled functions are those a new build would
//    make (the same graphs), and every evaluation reads only x and the parameters.
//  - One cache per thread (a CompiledNlp is one thread's): no locking, no sharing.
//
// The SCA subproblem (problems/model/multi_uav_sca_problem.hpp) likewise: building P2'''(m)'s
// graphs and compiling them was 7.4% of an SCA mission (docs/PERFORMANCE.md), once per stage
// design. Its stage data, linearisation point and curvature are parameters, so one
// MultiUavScaProblem of a shape is rebound to each new stage and start
// (MultiUavScaProblem::rebind: initial point and parameter values as a new build would have
// them) and ScaSolver sets all its parameters before every inner solve.
//  - sca_stage_problem(stage, start, options, hessian) returns this thread's problem for the key
//    (multi_uav_shape_key(stage), options.proximal (exact), options.crb_curvature, hessian),
//    rebound to `stage` and `start`. Shared: an entry still held by a caller survives the cache
//    starting afresh, and one that is in use (a caller up the stack holds it) is not handed out
//    again: a new, uncached problem is built instead.
//  - Designs do not depend on it (tests/solve_engine_speed_test.cpp: bitwise the same).
#pragma once

#include <memory>
#include <vector>

#include "isac/problems/model/multi_uav_sca_problem.hpp"
#include "isac/problems/model/multi_uav_stage_nlp.hpp"
#include "isac/problems/nlp/nlp.hpp"

namespace isac {

struct CachedDirectNlp {
  MultiUavStageNlp problem;  // converts paths and variables; its own parameter values are stale
  CompiledNlp compiled;      // parameters: the last stage's
};

CachedDirectNlp& direct_stage_nlp(const MultiUavStage& stage, bool hessian);

// A new compiled problem for `stage` (what the cache builds; DesignOptions::reuse_compiled_nlp
// false uses one per design).
std::unique_ptr<CachedDirectNlp> build_direct_stage_nlp(const MultiUavStage& stage, bool hessian);

// Compiled problems built so far on this thread (for tests: a second design of the same shape
// adds none).
int direct_stage_nlp_builds();

struct CachedScaProblem {
  CachedScaProblem(const MultiUavStage& stage, const std::vector<std::vector<Vec2>>& start,
                   const MultiUavScaOptions& options, bool hessian)
      : problem(stage, start, options), compiled(problem.subproblem(), {.hessian = hessian}) {}
  MultiUavScaProblem problem;  // rebound to the last stage
  CompiledNlp compiled;        // of problem.subproblem(); ScaSolver sets its parameters
};

std::shared_ptr<CachedScaProblem> sca_stage_problem(const MultiUavStage& stage,
                                                    const std::vector<std::vector<Vec2>>& start,
                                                    const MultiUavScaOptions& options,
                                                    bool hessian);

// A new problem for `stage` (what the cache builds). DesignOptions::reuse_compiled_nlp false
// does not come here: ScaDesigner then builds a MultiUavScaProblem and lets ScaSolver compile
// it, the path from before the cache.
std::unique_ptr<CachedScaProblem> build_sca_stage_problem(
    const MultiUavStage& stage, const std::vector<std::vector<Vec2>>& start,
    const MultiUavScaOptions& options, bool hessian);

// SCA problems built so far on this thread by the cache (for tests, as direct_stage_nlp_builds).
int sca_stage_problem_builds();

}  // namespace isac
