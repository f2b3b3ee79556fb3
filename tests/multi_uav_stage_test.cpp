// The minimal multi-UAV stage (problems/multi_uav_stage_nlp.hpp): with one UAV and one target
// it is the single-UAV direct NLP (objective and constraints to 1e-9 relative); a
// mirror-symmetric two-UAV scene gives a mirror-symmetric design that keeps its separation;
// its derivatives pass the checker.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "isac/problems/direct_stage_nlp.hpp"
#include "isac/problems/multi_uav_stage_nlp.hpp"
#include "isac/problems/nlp_checker.hpp"
#include "isac/solvers/ipopt_solver.hpp"
#include "isac/solvers/stage_design.hpp"

namespace isac {
namespace {

double relative(double a, double b) { return std::abs(a - b) / std::max(std::abs(b), 1e-300); }

TEST(MultiUavStage, OneUavIsTheSingleUavDirectNlp) {
  const Scenario sc = default_scenario();
  const ModelConstants k = ModelConstants::from(sc);
  const StageSetup setup = first_stage_setup(sc);  // paper scaling, eta 0.8, N = 25
  const std::vector<Vec2> path = initial_stage_path(k, setup);
  const DirectStageNlp single(k, setup, path);
  MultiUavStage stage;
  stage.scene = k.scene();
  stage.uavs = {k.uav()};
  stage.starts = {setup.start};
  stage.energy_budgets_j = {setup.energy_budget_j};
  stage.target_estimates = {setup.target_estimate};
  stage.n_waypoints = setup.n_waypoints;
  stage.eta = setup.eta;
  stage.min_separation_m = 0.0;
  const MultiUavStageNlp multi(stage, {path});
  const CompiledNlp a(single.nlp()), b(multi.nlp());
  ASSERT_EQ(a.n(), b.n());
  ASSERT_EQ(a.m(), b.m());
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 0.02);
  std::vector<double> x = single.nlp().x_start();
  for (int trial = 0; trial < 4; ++trial) {
    EXPECT_LT(relative(b.objective(x.data()), a.objective(x.data())), 1e-9) << trial;
    std::vector<double> ga(static_cast<std::size_t>(a.m())), gb(ga.size());
    a.constraints(x.data(), ga.data());
    b.constraints(x.data(), gb.data());
    for (std::size_t i = 0; i < ga.size(); ++i) {
      EXPECT_NEAR(gb[i], ga[i], 1e-9 * std::max(1.0, std::abs(ga[i]))) << i;
    }
    for (double& v : x) v += noise(rng);
  }
}

// Mirror x -> Lx - x.
Vec2 mirrored(const Vec2& p, double lx) { return {lx - p[0], p[1]}; }

TEST(MultiUavStage, MirrorSymmetricSceneGivesAMirrorSymmetricDesign) {
  const Scenario sc = default_scenario();
  const ModelConstants k = ModelConstants::from(sc);
  const double lx = k.lx;
  UavConstants left = k.uav(), right = k.uav();
  left.user = {700.0, 1200.0};
  right.user = mirrored(left.user, lx);
  const int n = 10;
  // Bases 150 m apart, users 100 m apart, the target on the axis within reach: both UAVs head
  // for the axis and the 200 m separation binds.
  MultiUavStage stage;
  stage.scene = k.scene();
  stage.uavs = {left, right};
  stage.starts = {{675.0, 100.0}, mirrored({675.0, 100.0}, lx)};
  stage.energy_budgets_j = {12000.0, 12000.0};
  stage.target_estimates = {{lx / 2.0, 450.0}};
  stage.n_waypoints = n;
  stage.eta = 0.8;
  stage.min_separation_m = 200.0;
  // A start path towards the user for the left UAV, and its mirror image for the right one.
  StageSetup s;
  s.start = stage.starts[0];
  s.n_waypoints = n;
  s.energy_budget_j = 12000.0;
  s.target_estimate = stage.target_estimates[0];
  ModelConstants kl(k.scene(), left);
  std::vector<Vec2> path_left = start_path(kl, s, "user"), path_right;
  for (const Vec2& p : path_left) path_right.push_back(mirrored(p, lx));
  const MultiUavStageNlp problem(stage, {path_left, path_right});
  const CompiledNlp c(problem.nlp());
  ASSERT_EQ(c.m(), 2 * (n + 1) + n);  // speed and energy per UAV, separation per slot
  const SolveResult r =
      IpoptSolver(DesignOptions::default_solver_options()).solve(c, problem.nlp().x_start());
  ASSERT_TRUE(r.success) << describe(r);
  EXPECT_LE(c.max_violation(r.x.data()), 1e-7);
  EXPECT_LT(c.objective(r.x.data()), c.objective(problem.nlp().x_start().data()));
  const std::vector<std::vector<Vec2>> w = problem.waypoints(r.x);
  double moved = 0.0;
  for (int i = 0; i < n; ++i) {
    const Vec2 m = mirrored(w[0][i], lx);
    EXPECT_NEAR(w[1][i][0], m[0], 1e-4) << "waypoint " << i + 1;
    EXPECT_NEAR(w[1][i][1], m[1], 1e-4) << "waypoint " << i + 1;
    EXPECT_GE(std::hypot(w[0][i][0] - w[1][i][0], w[0][i][1] - w[1][i][1]), 200.0 * (1 - 1e-7));
    moved = std::max(moved, std::hypot(w[0][i][0] - path_left[i][0], w[0][i][1] - path_left[i][1]));
  }
  EXPECT_GT(moved, 1.0);  // the design is not the start path
  double closest = kInfinity;
  for (int i = 0; i < n; ++i) {
    closest = std::min(closest, std::hypot(w[0][i][0] - w[1][i][0], w[0][i][1] - w[1][i][1]));
  }
  EXPECT_LT(closest, 200.0 * (1.0 + 1e-4));  // the separation binds
}

TEST(MultiUavStage, DerivativesPassTheChecker) {
  const Scenario sc = default_scenario();
  const ModelConstants k = ModelConstants::from(sc);
  UavConstants other = k.uav();
  other.user = {200.0, 1300.0};
  other.altitude_sq = 150.0 * 150.0;
  MultiUavStage stage;
  stage.scene = k.scene();
  stage.uavs = {k.uav(), other};
  stage.starts = {{100.0, 100.0}, {1400.0, 200.0}};
  stage.energy_budgets_j = {9000.0, 9000.0};
  stage.target_estimates = {{1200.0, 700.0}, {400.0, 900.0}};
  stage.n_waypoints = 10;
  stage.eta = 0.6;
  stage.min_separation_m = 150.0;
  StageSetup s;
  s.n_waypoints = 10;
  s.energy_budget_j = 9000.0;
  s.target_estimate = {1200.0, 700.0};
  s.start = stage.starts[0];
  const std::vector<Vec2> a = initial_stage_path(k, s);
  s.start = stage.starts[1];
  const std::vector<Vec2> b = initial_stage_path(ModelConstants(k.scene(), other), s);
  const MultiUavStageNlp problem(stage, {a, b});
  const CompiledNlp c(problem.nlp());
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> lambda(static_cast<std::size_t>(c.m()));
  for (double& l : lambda) l = u(rng);
  for (const CheckReport& r : check_nlp(c, problem.nlp().x_start(), lambda, 1.0, 1e-4)) {
    EXPECT_TRUE(r.passed) << r.what << ": " << r.max_rel_error;
    EXPECT_GT(r.entries_checked, 0) << r.what;
  }
}

TEST(MultiUavStage, MismatchedSizesAreNamedErrors) {
  const ModelConstants k = ModelConstants::from(default_scenario());
  MultiUavStage stage;
  stage.scene = k.scene();
  stage.uavs = {k.uav(), k.uav()};
  stage.starts = {{100.0, 100.0}, {1400.0, 100.0}};
  stage.energy_budgets_j = {9000.0, 9000.0};
  stage.target_estimates = {{750.0, 700.0}};
  stage.n_waypoints = 2;
  stage.eta = 0.5;
  stage.min_separation_m = 100.0;
  const std::vector<Vec2> two{{110.0, 110.0}, {120.0, 120.0}};
  try {
    MultiUavStageNlp bad(stage, {two, {{1390.0, 110.0}}});
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("start path of uav[1] has 1 waypoints, expected "
                                         "n_waypoints = 2"),
              std::string::npos)
        << e.what();
  }
  stage.min_separation_m = -1.0;
  EXPECT_THROW(MultiUavStageNlp(stage, {two, two}), std::invalid_argument);
  stage.min_separation_m = 0.0;
  stage.energy_budgets_j.pop_back();
  EXPECT_THROW(MultiUavStageNlp(stage, {two, two}), std::invalid_argument);
}

}  // namespace
}  // namespace isac
