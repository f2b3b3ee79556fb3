// Named blocks and handles of Nlp (problems/nlp/nlp.hpp), and the stage blocks built on them
// (problems/model/trajectory_block.hpp, problems/model/sensing_block.hpp): values set and read by
// handle land where the handle says, wrong handles are named errors, and the single-UAV stage's
// parameters set by handle equal the exact model's numbers.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "fixtures.hpp"
#include "isac/problems/model/fleet_stage.hpp"
#include "isac/problems/model/multi_uav_stage_nlp.hpp"
#include "isac/problems/model/sensing_block.hpp"
#include "isac/problems/model/trajectory_block.hpp"
#include "isac/problems/nlp/nlp.hpp"

namespace isac {
namespace {

using expr::Expr;

TEST(NlpBlocks, HandlesAddressTheirOwnEntries) {
  Nlp nlp("blocks");
  const VariableBlock a = nlp.add_variables("a", 2, -1.0, 1.0, 0.25);
  const Expr lone = nlp.add_variable("lone", 0.0, 5.0, 3.0);
  const VariableBlock b =
      nlp.add_variables("b", {{"b_x", -2.0, 2.0, 1.0}, {"b_y", -3.0, 3.0, -1.0}});
  const ParameterBlock p = nlp.add_parameters("p", 3, 0.5);
  const ParameterBlock q = nlp.add_parameters("q", {"q_u", "q_v"}, {7.0, 8.0});
  EXPECT_EQ(a.first, 0);
  EXPECT_EQ(b.first, 3);
  EXPECT_EQ(q.first, 3);
  EXPECT_EQ(nlp.expr(b)[1].name(), "b_y");
  EXPECT_EQ(nlp.expr(a)[0].name(), "a1");
  EXPECT_EQ(nlp.x_start(), (std::vector<double>{0.25, 0.25, 3.0, 1.0, -1.0}));
  EXPECT_EQ(nlp.x_upper()[4], 3.0);

  // f = sum_i p_i a_1 + q_u b_x + q_v b_y + lone: each coefficient reaches its variable.
  const std::vector<Expr> av = nlp.expr(a), bv = nlp.expr(b), pv = nlp.expr(p), qv = nlp.expr(q);
  nlp.minimize(pv[0] * av[0] + pv[1] * av[1] + pv[2] * lone + qv[0] * bv[0] + qv[1] * bv[1]);
  CompiledNlp c(nlp);
  c.set(q, {2.0, -4.0});
  c.set(p, {1.0, 10.0, 100.0});
  std::vector<double> x{1.0, 2.0, 3.0, 4.0, 5.0};
  EXPECT_DOUBLE_EQ(c.objective(x.data()),
                   1.0 * 1.0 + 10.0 * 2.0 + 100.0 * 3.0 + 2.0 * 4.0 - 4.0 * 5.0);
  const std::span<const double> bx = b.of(x);
  ASSERT_EQ(bx.size(), 2u);
  EXPECT_EQ(bx[0], 4.0);
  EXPECT_EQ(bx[1], 5.0);
  b.of(x)[0] = -9.0;
  EXPECT_EQ(x[3], -9.0);

  ParameterValues v = nlp.parameter_values();
  EXPECT_EQ(v.get(q)[1], 8.0);
  v.set(p, {0.0, 0.0, 1.0});
  c.set_parameters(v);
  EXPECT_DOUBLE_EQ(c.objective(x.data()), 3.0 + 7.0 * -9.0 + 8.0 * 5.0);
  EXPECT_EQ(c.parameter_values().get(p)[2], 1.0);
}

TEST(NlpBlocks, WrongHandlesAndSizesAreNamedErrors) {
  Nlp nlp("named");
  const ParameterBlock p = nlp.add_parameters("p", 2);
  nlp.add_variables("w", 1, 0.0, 1.0, 0.5);
  CompiledNlp c(nlp);
  const auto message = [](auto&& f) {
    try {
      f();
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message([&] { c.set(p, {1.0}); }).find("block 'p' has 2 entries, got 1"),
            std::string::npos);
  const ParameterBlock stranger{"other", 0, 2};
  EXPECT_NE(message([&] {
              c.set(stranger, {1.0, 2.0});
            }).find("'other' [0, 2) is not one of"),
            std::string::npos);
  ParameterValues v = nlp.parameter_values();
  EXPECT_NE(message([&] {
              v.set(ParameterBlock{"p", 1, 1}, {1.0});
            }).find("'p' [1, 2)"),
            std::string::npos);
  const VariableBlock far{"far", 3, 2};
  std::vector<double> x(1);
  EXPECT_THROW(static_cast<void>(far.of(x)), std::out_of_range);
  EXPECT_THROW(nlp.add_variables("bad", {{"bad1", 1.0, 0.0, 0.5}}), std::invalid_argument);
  EXPECT_THROW(nlp.add_parameters("mismatch", {"a", "b"}, {1.0}), std::invalid_argument);
}

// The direct NLP's parameters set by handle hold the setup's numbers (read back by handle),
// and its objective at the start path is the exact model's J there.
TEST(StageBlocks, DirectStageParametersByHandleMatchTheSetup) {
  const Scenario sc = default_scenario();
  MultiUavStage setup = first_fleet_stage(sc);
  setup.n_waypoints = 10;
  setup.starts = {{300.0, 250.0}};
  setup.target_estimates[0] = {900.0, 1100.0};
  const std::vector<Vec2> path = test::straight_path(setup);
  const MultiUavStage stage = setup;
  const MultiUavStageNlp problem(stage, {path});
  CompiledNlp c(problem.nlp());
  const TrajectoryBlock& t = problem.trajectories()[0];
  const ParameterValues p = c.parameter_values();
  EXPECT_EQ(p.get(t.start_block())[1], 250.0);
  EXPECT_EQ(p.get(problem.sensing().target_block(0))[0], 900.0);
  EXPECT_EQ(p.get(t.energy_budget_block())[0], setup.energy_budgets_j[0]);
  EXPECT_EQ(p.get(t.inverse_waypoint_count_block())[0], 0.1);
  EXPECT_EQ(problem.parameters(stage).values(), c.parameters());

  const MultiUavStageMetrics m = evaluate_multi_uav_stage(stage, {path});
  const std::vector<double> x = problem.variables({path});
  EXPECT_NEAR(c.objective(x.data()), m.objective, 1e-12 * std::abs(m.objective));
  // Another stage of the same length through the same compiled problem, by handle.
  MultiUavStage other = setup;
  other.target_estimates[0] = {400.0, 600.0};
  c.set_parameters(problem.parameters(other).values());
  const MultiUavStageMetrics m2 = evaluate_multi_uav_stage(other, {path});
  EXPECT_NEAR(c.objective(x.data()), m2.objective, 1e-12 * std::abs(m2.objective));
  EXPECT_EQ(problem.waypoints(x)[0][3][0], path[3][0]);
}

// The FIM of a sensing block sums the hovering points of every trajectory block given, each
// with its own UAV's altitude: two blocks at once equal the numbers summed point by point.
TEST(StageBlocks, SensingSumsTheHoveringPointsOfSeveralTrajectories) {
  const Scenario sc = default_scenario();
  const SceneConstants scene = SceneConstants::from(sc);
  UavConstants low = UavConstants::from(sc), high = low;
  high.altitude_sq = 300.0 * 300.0;
  Nlp nlp("two_trajectories");
  const std::vector<Vec2> path_a{{100, 100}, {140, 120}, {180, 150}, {220, 170}, {260, 200}};
  const std::vector<Vec2> path_b{{900, 100}, {880, 140}, {860, 180}, {840, 220}, {820, 260}};
  const TrajectoryBlock a = TrajectoryBlock::add(nlp, scene, low, path_a, "uav1.");
  const TrajectoryBlock b = TrajectoryBlock::add(nlp, scene, high, path_b, "uav2.");
  const SensingBlock sensing = SensingBlock::add(nlp, scene, 2);
  nlp.minimize(sensing.crb(1, {a.hovers(), b.hovers()}));
  CompiledNlp c(nlp);
  const Vec2 target{600.0, 800.0};
  const Fim<double> prior = with_design_prior(scene, Fim<double>{});
  ParameterValues p = nlp.parameter_values();
  sensing.set(p, 0, {0.0, 0.0}, prior);
  sensing.set(p, 1, target, prior);
  c.set_parameters(p);
  Fim<double> expected = prior;
  expected += fim_of_points(scene, low, {path_a[4]}, target);
  expected += fim_of_points(scene, high, {path_b[4]}, target);
  const std::vector<double> x = nlp.x_start();
  EXPECT_NEAR(c.objective(x.data()), crb_of_fim(expected), 1e-12 * crb_of_fim(expected));
  EXPECT_NEAR(a.waypoints(x)[2][1], 150.0, 1e-12);
  EXPECT_NEAR(b.waypoints(x)[4][0], 820.0, 1e-12);
  EXPECT_EQ(nlp.expr(b.start_block())[0].name(), "uav2.start_x");
  // A target the block does not hold is a named error (it was std::vector's range check).
  try {
    sensing.set(p, 2, target, prior);
    FAIL() << "set target 2 of 2";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("target 2 does not exist: the block has 2 target(s)"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(sensing.set(p, -1, target, prior), std::invalid_argument);
}

}  // namespace
}  // namespace isac
