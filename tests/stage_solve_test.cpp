// The stage solve engine (issue 8): the failures measured at 910c651 must not come back.
//
//  - The reproducers: `isac mission --seed 3992596847233833366` (SCA stage 2 ended
//    Inner_Solver_Failed: Maximum_Iterations_Exceeded) and `isac mission --method direct --seed
//    10451216379200822465` (stage 3, budget 6852 J: Maximum_Iterations_Exceeded, then
//    Search_Direction_Becomes_Too_Small).
//  - A seeded sample of late, energy-tight stages (the last stages of missions at 10-35 kJ),
//    designed by every method: success, exact feasibility, no fall-back, no SCA iteration limit.
//  - The pieces: primal-dual warm starts through NlpSolver, the start families of multistart and
//    design.starts, the replay of a mission's stage problems.
// Nothing here times anything (bench/stage_solve_bench.cpp measures).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "fixtures.hpp"
#include "isac/design/stage_design.hpp"
#include "isac/estimation/mission.hpp"
#include "isac/problems/model/fleet_stage.hpp"
#include "isac/problems/model/isac_model.hpp"
#include "isac/problems/model/propulsion.hpp"
#include "isac/problems/model/start_paths.hpp"
#include "isac/problems/scenario/scenario_io.hpp"
#include "isac/solvers/allocator_tuning.hpp"
#include "isac/solvers/ipopt_solver.hpp"
#include "test_problems.hpp"

namespace isac {
namespace {

using test::contains;
using test::default_constants;

namespace tp = test_problems;

// Every stage of a mission reported success, kept a feasible design and did not stop at the
// SCA iteration cap.
void expect_clean(const MissionResult& r, const std::string& what) {
  EXPECT_FALSE(r.solver_failure) << what;
  for (std::size_t i = 0; i < r.stages.size(); ++i) {
    const StageDesign& d = r.stages[i].design;
    EXPECT_TRUE(d.success) << what << " stage " << i + 1 << ": " << d.status;
    EXPECT_FALSE(d.fell_back) << what << " stage " << i + 1 << ": " << d.status;
    EXPECT_FALSE(contains(d.status, "Iteration_Limit")) << what << " stage " << i + 1;
    EXPECT_TRUE(d.metrics.feasible) << what << " stage " << i + 1;
    EXPECT_LE(r.stages[i].energy_j[0],
              r.stages[i].energy_budgets_j[0] * (1 + kFeasibilityTolerance))
        << what << " stage " << i + 1;
  }
}

MissionResult fly(const std::string& method, std::uint64_t seed, double energy_j = 35000.0,
                  Approach approach = Approach::tradeoff) {
  Scenario sc = default_scenario();
  sc.uav.energy_j = energy_j;
  // The seeds reproduce failed stages of greedy missions (the default horizon until issue 21).
  sc.design.horizon = DesignHorizon::stage;
  MissionOptions o;
  o.approach = approach;
  o.eta = sc.design.eta;
  o.method = method;
  o.seed = seed;
  return run_mission(sc, o);
}

TEST(StageSolveReproducers, ScaMissionSeed3992596847233833366HasNoFailedStage) {
  const MissionResult r = fly("sca", 3992596847233833366ull);
  ASSERT_EQ(r.stages.size(), 3u);
  expect_clean(r, "sca seed 3992596847233833366");
}

TEST(StageSolveReproducers, DirectMissionSeed10451216379200822465HasNoFailedStage) {
  const MissionResult r = fly("direct", 10451216379200822465ull);
  ASSERT_GE(r.stages.size(), 3u);
  expect_clean(r, "direct seed 10451216379200822465");
}

// The last two stages of missions flown at several energies and approaches: the budgets that
// are tight (the stage after the first takes what is left; the last one is N_lst), replayed
// with every method.
std::vector<MultiUavStage> late_tight_stages() {
  std::vector<MultiUavStage> setups;
  const Scenario base = default_scenario();
  for (double energy : {10000.0, 20000.0, 35000.0}) {
    for (const Approach approach :
         {Approach::tradeoff, Approach::comm_only, Approach::sensing_only}) {
      for (std::uint64_t seed : {11ull, 12ull}) {
        Scenario sc = base;
        sc.uav.energy_j = energy;
        const MissionResult r = fly("sca", seed, energy, approach);
        const std::vector<MultiUavStage> all = stage_problems_of(sc, r);
        for (std::size_t m = all.size() >= 2 ? all.size() - 2 : 0; m < all.size(); ++m) {
          if (m > 0) setups.push_back(all[m]);  // stage 1 is not late
        }
      }
    }
  }
  return setups;
}

TEST(StageSolveSample, LateTightStagesSolveWithEveryMethod) {
  const std::vector<MultiUavStage> setups = late_tight_stages();
  ASSERT_GE(setups.size(), 15u);  // 10 kJ missions have one stage only
  int tight = 0;
  for (const MultiUavStage& s : setups) {
    tight +=
        s.energy_budgets_j[0] < 1.5 * least_stage_energy_j(default_scenario().uav, s.n_waypoints);
  }
  EXPECT_GE(tight, 5) << "the sample should hold energy-tight stages";
  for (const std::string& method : stage_designer_names()) {
    const auto designer = make_stage_designer(method);
    for (std::size_t i = 0; i < setups.size(); ++i) {
      const StageDesign d = designer->design(setups[i]);
      const std::string what =
          method + " case " + std::to_string(i) + " (N = " + std::to_string(setups[i].n_waypoints) +
          ", E_m = " + std::to_string(setups[i].energy_budgets_j[0]) + " J): " + d.status;
      EXPECT_TRUE(d.success) << what;
      EXPECT_FALSE(d.fell_back) << what;
      EXPECT_FALSE(contains(d.status, "Iteration_Limit")) << what;
      const MultiUavStageMetrics m = evaluate_multi_uav_stage(setups[i], d.paths);
      EXPECT_TRUE(m.feasible) << what << ", violation " << m.max_relative_violation;
      EXPECT_LE(m.energy_j[0], setups[i].energy_budgets_j[0] * (1 + kFeasibilityTolerance)) << what;
    }
  }
}

TEST(StageProblemsOf, ReplaysTheMissionsOwnStageProblems) {
  // The greedy stages (MissionHorizon.StageProblemsOfReplayThePlans replays the horizon's plans).
  Scenario sc = default_scenario();
  sc.design.horizon = DesignHorizon::stage;
  const MissionResult r = fly("direct", 5);
  const std::vector<MultiUavStage> setups = stage_problems_of(sc, r);
  ASSERT_EQ(setups.size(), r.stages.size());
  const auto designer = make_stage_designer("direct");
  std::size_t offset = 0;
  for (std::size_t m = 0; m < setups.size(); ++m) {
    EXPECT_EQ(setups[m].energy_budgets_j[0], r.stages[m].energy_budgets_j[0]);
    EXPECT_EQ(static_cast<std::size_t>(setups[m].earlier_waypoints), offset);
    // Designs are deterministic: the replay gives the flown path bit for bit.
    const StageDesign d = designer->design(setups[m]);
    ASSERT_EQ(static_cast<int>(d.waypoints().size()), r.stages[m].waypoints);
    for (std::size_t i = 0; i < d.waypoints().size(); ++i) {
      EXPECT_EQ(d.waypoints()[i][0], r.uavs[0].waypoints[offset + i][0]);
      EXPECT_EQ(d.waypoints()[i][1], r.uavs[0].waypoints[offset + i][1]);
    }
    offset += d.waypoints().size();
  }
  EXPECT_TRUE(stage_problems_of(sc, fly("sca", 1, 35000.0, Approach::straight)).empty());
}

TEST(WarmStart, FromItsOwnSolutionIpoptConvergesAtOnceToTheSamePoint) {
  const CompiledNlp nlp(tp::hs071());
  const SolveResult cold = IpoptSolver().solve(nlp, {});
  ASSERT_TRUE(cold.success) << describe(cold);
  const WarmStart warm{cold.x, cold.lambda, cold.z_lower, cold.z_upper};
  const SolveResult again = IpoptSolver().solve_warm(nlp, warm);
  ASSERT_TRUE(again.success) << describe(again);
  EXPECT_LT(again.iterations, cold.iterations);
  EXPECT_LE(again.iterations, 3);
  for (std::size_t i = 0; i < 4; ++i) EXPECT_NEAR(again.x[i], tp::kHs071X[i], 1e-6);
  EXPECT_NEAR(again.lambda[0], tp::kHs071Lambda[0], 1e-5);
}

TEST(WarmStart, WrongSizesThrowNamingTheEntry) {
  const CompiledNlp nlp(tp::hs071());
  const SolveResult cold = IpoptSolver().solve(nlp, {});
  WarmStart warm{cold.x, {1.0}, cold.z_lower, cold.z_upper};
  try {
    IpoptSolver().solve_warm(nlp, warm);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(contains(e.what(), "lambda has 1 entries")) << e.what();
  }
}

TEST(WarmStart, ScaWithWarmStartsReachesTheSameDesignInFewerInnerIterations) {
  const Scenario sc = default_scenario();
  const MultiUavStage setup = first_fleet_stage(sc);
  DesignOptions cold;
  cold.sca.warm_start = false;
  const StageDesign a = make_stage_designer("sca", cold)->design(setup);
  const StageDesign b = make_stage_designer("sca")->design(setup);
  ASSERT_TRUE(a.success && b.success) << a.status << " / " << b.status;
  EXPECT_NEAR(b.metrics.objective, a.metrics.objective, 1e-4 * std::abs(a.metrics.objective));
  EXPECT_LT(b.inner_iterations, a.inner_iterations);
}

// Every start family keeps the speed limit and the box and fits the budget, tight or not.
TEST(StartFamilies, EveryPathIsFeasibleForLooseAndTightBudgets) {
  const Scenario sc = default_scenario();
  for (int n : {10, 25, 80}) {
    for (double factor : {1.001, 1.2, 3.0}) {
      MultiUavStage s = first_fleet_stage(sc);
      s.n_waypoints = n;
      s.energy_budgets_j[0] = factor * least_stage_energy_j(sc.uav, n);
      for (const Vec2& start : {sc.uav.base, Vec2{1400.0, 1400.0}, Vec2{250.0, 1250.0}}) {
        s.starts = {start};
        for (const Vec2& estimate : {Vec2{1200.0, 700.0}, Vec2{0.0, 0.0}, Vec2{1500.0, 1500.0}}) {
          s.target_estimates[0] = estimate;
          for (const std::string& f : start_families()) {
            const std::vector<Vec2> path = fleet_start_paths(s, f).paths[0];
            for (std::size_t i = 1; i < path.size(); ++i) {
              EXPECT_FALSE(path[i] == path[i - 1] && f == "loop") << f << ": a standing waypoint";
            }
            const MultiUavStageMetrics m = evaluate_multi_uav_stage(s, {path});
            EXPECT_TRUE(m.feasible)
                << f << " n " << n << " factor " << factor << " estimate (" << estimate[0] << ", "
                << estimate[1] << "): violation " << m.max_relative_violation;
          }
        }
        s.target_estimates[0] = sc.scene.target_guess;
        for (const std::string& f : start_families()) {
          const std::vector<Vec2> path = fleet_start_paths(s, f).paths[0];
          ASSERT_EQ(static_cast<int>(path.size()), n) << f;
          const MultiUavStageMetrics m = evaluate_multi_uav_stage(s, {path});
          EXPECT_TRUE(m.feasible) << f << " n " << n << " factor " << factor << " start ("
                                  << start[0] << ", " << start[1] << "): violation "
                                  << m.max_relative_violation;
        }
      }
    }
  }
  EXPECT_THROW(fleet_start_paths(first_fleet_stage(sc), "spiral"), std::invalid_argument);
}

TEST(Multistart, KeepsTheBestStartAndNamesEveryOutcome) {
  const Scenario sc = default_scenario();
  MultiUavStage setup = first_fleet_stage(sc);
  setup.energy_budgets_j[0] = 10000.0;
  DesignOptions several;
  several.starts = {"straight", "user", "loop"};
  DesignOptions one;
  one.starts = {"straight"};
  const StageDesign single = make_stage_designer("direct", one)->design(setup);
  const auto multi = make_stage_designer("direct", several);
  EXPECT_EQ(multi->name(), "direct[straight,user,loop]");
  const StageDesign best = multi->design(setup);
  ASSERT_TRUE(best.success) << best.status;
  EXPECT_LE(best.metrics.objective, single.metrics.objective);
  for (const char* f : {"straight: ", "user: ", "loop: "}) EXPECT_TRUE(contains(best.status, f));
  EXPECT_TRUE(contains(best.status, "kept " + best.start));
  EXPECT_GE(best.inner_iterations, single.inner_iterations);
}

// Direct's auto starts: the user start alone for one UAV, weighted, paper scaling, eta < 1 on
// stages of at most 25 waypoints (where it was measured), both starts on longer ones (the
// mission horizon's plans: stage_design.cpp, kSingleStartMaxWaypoints).
TEST(Multistart, DirectRunsTheUserStartAloneOnlyUpTo25Waypoints) {
  const auto direct = make_stage_designer("direct");
  for (const int n : {25, 26}) {
    SCOPED_TRACE(n);
    MultiUavStage stage = test::first_stage(n, 0.5);
    stage.energy_budgets_j[0] = 20000.0;
    const StageDesign d = direct->design(stage);
    ASSERT_TRUE(d.success) << d.status;
    EXPECT_TRUE(contains(d.status, "user: ")) << d.status;
    EXPECT_EQ(contains(d.status, "straight: "), n > 25) << d.status;
  }
}

TEST(Multistart, BadStartListsAreRefusedByNameAndAsAScenarioKey) {
  DesignOptions o;
  o.starts = {"straight", "spiral"};
  try {
    make_stage_designer("sca", o);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(contains(e.what(), "'spiral' is not one of: straight,user,estimate,loop"))
        << e.what();
  }
  o.starts = {};  // the method's default
  EXPECT_EQ(make_stage_designer("sca", o)->name(), "sca");
  EXPECT_EQ(make_stage_designer("direct", o)->name(), "direct[straight,user]");
  for (const auto& [assignment, message] : std::vector<std::pair<std::string, std::string>>{
           {"design.starts=\"straight,spiral\"", "has 'spiral', which is not allowed"},
           {"design.starts=\"user,user\"", "names 'user' twice"},
           {"design.starts=\" , \"", "is empty"},
           {"design.starts=\"auto,user\"", "mixes \"auto\""}}) {
    try {
      load_scenario("", {assignment});
      ADD_FAILURE() << assignment << " accepted";
    } catch (const ScenarioError& e) {
      EXPECT_TRUE(contains(e.what(), message)) << e.what();
      EXPECT_TRUE(contains(e.what(), "design.starts")) << e.what();
    }
  }
  EXPECT_EQ(split_list(load_scenario("", {"design.starts=\"straight, loop\""}).design.starts),
            (std::vector<std::string>{"straight", "loop"}));
}

TEST(AllocatorTuning, AppliesOnceAtMost) {
  tune_allocator_for_solvers();  // may have run already (an earlier solve in this process)
  EXPECT_FALSE(tune_allocator_for_solvers());
}

}  // namespace
}  // namespace isac
