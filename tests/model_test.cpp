// The ISAC model against the check values of ../shared/MODEL.md: propulsion power (Table I),
// the default scenario's straight path (energy and mean rate), the closed-form CRB of hovering
// points on a circle, the singular FIM (clarification 10), and the claim of isac_model.hpp that
// the one templated model gives the same numbers as doubles and as compiled expressions.
#include "fixtures.hpp"
#include "isac/problems/model/isac_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "isac/expr/function.hpp"
#include "isac/problems/model/fleet_stage.hpp"
#include "isac/problems/model/multi_uav_stage_nlp.hpp"
#include "isac/problems/model/propulsion.hpp"
#include "isac/problems/model/start_paths.hpp"

namespace isac {
namespace {

using test::default_constants;
using test::relative;

using expr::Expr;

constexpr double kPi = std::numbers::pi;

// K points on a circle of radius r around c, equally spaced, starting at angle phase.
std::vector<Vec2> circle(const Vec2& c, double r, int count, double phase = 0.0) {
  std::vector<Vec2> p;
  for (int i = 0; i < count; ++i) {
    const double a = phase + 2.0 * kPi * i / count;
    p.push_back({c[0] + r * std::cos(a), c[1] + r * std::sin(a)});
  }
  return p;
}

// The first stage of the default scenario: from the base towards the midpoint of the initial
// estimate and the user (clarification 2).
MultiUavStage default_first_stage(int n) {
  Scenario s = default_scenario();
  s.design.n_stage = n;
  return first_fleet_stage(s);
}

// ---------------------------------------------------------------------------------------------
// Propulsion power, Table I.

TEST(Propulsion, TableOneReferenceValues) {
  const PropulsionParams p = default_scenario().uav.power;
  EXPECT_NEAR(propulsion_power_w(p, 0.0), 168.6, 1e-3);
  EXPECT_NEAR(propulsion_power_w(p, 10.0), 126.165, 1e-3);
  EXPECT_NEAR(propulsion_power_w(p, 20.0), 178.446, 1e-3);
  EXPECT_NEAR(propulsion_power_w(p, 30.0), 356.451, 1e-3);
  EXPECT_DOUBLE_EQ(propulsion_power_w(p, 0.0), default_constants().hover_power_w());
}

TEST(Propulsion, MinimumPowerAndLeastStageEnergy) {
  const UavParams uav = default_scenario().uav;
  double v_best = 0.0;
  const double p_min = min_propulsion_power_w(uav.power, uav.vmax_mps, &v_best);
  EXPECT_NEAR(p_min, 126.14, 5e-3);
  EXPECT_NEAR(v_best, 10.2, 0.05);
  // Clarification 6: E_min = Tf N min P + Th floor(N / mu) P(0).
  EXPECT_NEAR(least_stage_energy_j(uav, 25), 1.5 * 25 * p_min + 5 * 168.6, 1e-6);
  EXPECT_NEAR(least_stage_energy_j(uav, 7), 1.5 * 7 * p_min + 1 * 168.6, 1e-6);
}

// ---------------------------------------------------------------------------------------------
// The default scenario's straight path (eq. 60 with clarification 2).

TEST(StraightPath, DefaultScenarioEnergyAndRate) {
  const ModelConstants k = default_constants();
  const MultiUavStage setup = default_first_stage(25);
  const std::vector<Vec2> path = test::straight_path(setup);
  ASSERT_EQ(path.size(), 25u);
  const int n_hover = static_cast<int>(hover_indices(25, k.mu).size());
  EXPECT_EQ(n_hover, 5);
  EXPECT_NEAR(path_energy_j(k, setup.starts[0], path, n_hover), 7534.72, 0.01);
  EXPECT_NEAR(rate_sum_bps(k, path) / 25.0 / 6.0475e6, 1.0, 1e-4);
  // Every segment is Vstr Tf = 30 m long (the midpoint is 1430 m away: never reached).
  Vec2 prev = setup.starts[0];
  for (const Vec2& s : path) {
    EXPECT_NEAR(std::hypot(s[0] - prev[0], s[1] - prev[1]), 30.0, 1e-9);
    prev = s;
  }
}

TEST(StraightPath, HoverIndicesAreEveryMuthWaypoint) {
  EXPECT_EQ(hover_indices(25, 5), (std::vector<int>{4, 9, 14, 19, 24}));
  EXPECT_EQ(hover_indices(7, 5), (std::vector<int>{4}));
  EXPECT_TRUE(hover_indices(4, 5).empty());
}

// ---------------------------------------------------------------------------------------------
// CRB (eqs. 22-28).

TEST(Crb, FivePointsOnACircleMatchTheCheckValueAndTheClosedForm) {
  const ModelConstants k = default_constants();
  const Vec2 target = default_scenario().scene.target;
  const double r = 300.0;
  const int count = 5;
  const Fim<double> f = fim_of_points(k, circle(target, r, count, 0.3), target);
  const double crb = reported_crb(f);
  EXPECT_NEAR(crb, 0.0097876, 5e-8);
  // Closed form: Ta = Tb = K w r^2 / 2, Tc = 0, so CRB = 4 / (K w r^2), w from the model.
  const double d2 = k.altitude_sq + r * r;
  const double w = k.gamma / (d2 * d2 * d2) + 8.0 / (d2 * d2);
  EXPECT_LT(relative(crb, 4.0 / (count * w * r * r)), 1e-12);
  EXPECT_LT(relative(crb_of_fim(f), crb), 1e-12);
}

TEST(Crb, ReportedCrbIsInfiniteWhenTheFimIsSingular) {
  const ModelConstants k = default_constants();
  const Vec2 t{700.0, 800.0};
  // Rank 1: two points in line with the target, a single point, no point at all.
  EXPECT_TRUE(std::isinf(reported_crb(fim_of_points(k, {{900.0, 800.0}, {400.0, 800.0}}, t))));
  EXPECT_TRUE(std::isinf(reported_crb(fim_of_points(k, {{900.0, 900.0}}, t))));
  EXPECT_TRUE(std::isinf(reported_crb(Fim<double>{})));
  // Points on a line through the target (a straight start aimed at the target).
  std::vector<Vec2> line;
  for (int i = 1; i <= 5; ++i) line.push_back({t[0] - 100.0 * i, t[1] - 75.0 * i});
  line.push_back({t[0] + 200.0, t[1] + 150.0});
  EXPECT_TRUE(std::isinf(reported_crb(fim_of_points(k, line, t))));
  // Three points around the target: finite and positive.
  const double crb = reported_crb(fim_of_points(k, circle(t, 250.0, 3), t));
  EXPECT_TRUE(std::isfinite(crb));
  EXPECT_GT(crb, 0.0);
}

TEST(Crb, TwoPointsNotInLineWithTheTargetGiveAFiniteCrb) {
  // MODEL.md clarification 10 counts "fewer than three hovering points" as singular, but the
  // FIM sum_k w_k u_k u_k^T of two points whose directions u_k from the target are not
  // parallel has rank 2: the CRB is finite (two range circles meet in two points, so the MLE
  // is ambiguous, but the local bound exists). Only one point, or points in line with the
  // target, make it singular.
  const ModelConstants k = default_constants();
  const Vec2 t{700.0, 800.0};
  const double crb = reported_crb(fim_of_points(k, {{1000.0, 800.0}, {700.0, 1100.0}}, t));
  EXPECT_TRUE(std::isfinite(crb));
  EXPECT_GT(crb, 0.0);
}

TEST(Crb, DesignPriorIsNegligibleInNormalGeometryAndBoundedWhenSingular) {
  const ModelConstants k = default_constants();
  const double l = std::max(k.lx, k.ly);
  EXPECT_DOUBLE_EQ(k.prior_information, 1.0 / (l * l));
  const Vec2 t = default_scenario().scene.target_guess;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> radius(100.0, 600.0), angle(0.0, 2.0 * kPi);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Vec2> pts;
    for (int i = 0; i < 5; ++i) {
      const double r = radius(rng), a = angle(rng);
      pts.push_back({t[0] + r * std::cos(a), t[1] + r * std::sin(a)});
    }
    const Fim<double> f = fim_of_points(k, pts, t);
    const double exact = reported_crb(f);
    ASSERT_TRUE(std::isfinite(exact)) << "trial " << trial;
    EXPECT_LT(relative(crb_of_fim(with_design_prior(k, f)), exact), 1e-6) << "trial " << trial;
  }
  // The paper's default geometry: five points on a circle around the target.
  const Fim<double> f = fim_of_points(k, circle(t, 300.0, 5), t);
  EXPECT_LT(relative(crb_of_fim(with_design_prior(k, f)), reported_crb(f)), 1e-6);

  // Singular: no points, one point, points in line with the target.
  std::vector<Vec2> line;
  for (int i = 1; i <= 5; ++i) line.push_back({t[0] - 90.0 * i, t[1] - 60.0 * i});
  for (const std::vector<Vec2>& pts :
       {std::vector<Vec2>{}, std::vector<Vec2>{{t[0] + 300.0, t[1]}}, line}) {
    const double crb = crb_of_fim(with_design_prior(k, fim_of_points(k, pts, t)));
    EXPECT_TRUE(std::isfinite(crb)) << pts.size() << " points";
    EXPECT_GT(crb, 0.0);
    EXPECT_LE(crb, 2.0 * l * l * (1.0 + 1e-12)) << pts.size() << " points";
  }
  // No information at all: exactly the prior's 2 L^2.
  EXPECT_NEAR(crb_of_fim(with_design_prior(k, Fim<double>{})), 2.0 * l * l, 1e-6);
}

// ---------------------------------------------------------------------------------------------
// One model for numbers and expressions: the templates with T = Expr, compiled, reproduce the
// T = double values (so the designed problem and the evaluation cannot drift apart).

TEST(TemplatedModel, CompiledExpressionsEqualDoubles) {
  const ModelConstants k = default_constants();
  const Vec2 t = default_scenario().scene.target;
  const int count = 5;
  const std::vector<Expr> x = expr::variables("x", 2 * count);
  const std::vector<Expr> tgt = expr::parameters("t", 2);
  Fim<Expr> f;
  std::vector<Expr> rates;
  for (int i = 0; i < count; ++i) {
    f += fim_of_hover_point(k, x[2 * i], x[2 * i + 1], tgt[0], tgt[1]);
    rates.push_back(rate_bps(k, x[2 * i], x[2 * i + 1]));
  }
  const Expr v2 = expr::Expr::variable("v2");
  const PropulsionParams& pw = k.power;
  const expr::Function fn(
      "model", {{"x", x}, {"t", tgt}, {"v2", {v2}}},
      {expr::FunctionOutput::scalar("crb", crb_of_fim(f)),
       expr::FunctionOutput::scalar("crb_prior", crb_of_fim(with_design_prior(k, f))),
       expr::FunctionOutput::dense("rates", rates),
       expr::FunctionOutput::scalar("power", propulsion_power_from_speed_sq(pw, v2, 0.0)),
       expr::FunctionOutput::scalar(
           "power_smoothed", propulsion_power_from_speed_sq(pw, v2, k.cubic_smoothing_mps))});

  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> pos(0.0, 1500.0), speed(0.5, 30.0);
  for (int trial = 0; trial < 10; ++trial) {
    std::vector<Vec2> pts;
    std::vector<double> xv;
    for (int i = 0; i < count; ++i) {
      pts.push_back({pos(rng), pos(rng)});
      xv.push_back(pts.back()[0]);
      xv.push_back(pts.back()[1]);
    }
    const double v = speed(rng);
    const auto out = fn({xv, {t[0], t[1]}, {v * v}});
    const Fim<double> fd = fim_of_points(k, pts, t);
    EXPECT_LT(relative(out[0][0], crb_of_fim(fd)), 1e-12) << "trial " << trial;
    EXPECT_LT(relative(out[1][0], crb_of_fim(with_design_prior(k, fd))), 1e-12);
    for (int i = 0; i < count; ++i) {
      EXPECT_LT(relative(out[2][i], rate_bps(k, pts[i][0], pts[i][1])), 1e-13);
    }
    EXPECT_LT(relative(out[3][0], propulsion_power_w(pw, v)), 1e-13);
    // The smoothed V^3 of clarification 5 is an upper bound, within 1.5 eps^2 V of V^3.
    const double smoothing_gap = out[4][0] - out[3][0];
    EXPECT_GE(smoothing_gap, 0.0);
    EXPECT_LE(smoothing_gap, 0.5 * pw.d0 * pw.rho * pw.s * pw.a * 1.5 * 1e-6 * v + 1e-12);
  }
  // At V = 0 the expression stays finite and equals P(0).
  EXPECT_NEAR(fn({std::vector<double>(2 * count, 100.0), {t[0], t[1]}, {0.0}})[4][0],
              k.hover_power_w(), 1e-9);
}

TEST(TemplatedModel, DirectProblemObjectiveEqualsEvaluation) {
  // The stage problem's compiled objective and energy constraint against the exact evaluation
  // at random paths, with earlier stages as data.
  const ModelConstants k = default_constants();
  MultiUavStage setup = default_first_stage(25);
  setup = test::after_flight(setup, test::straight_path(setup));
  setup.n_waypoints = 10;
  for (const ObjectiveScaling scaling : {ObjectiveScaling::paper, ObjectiveScaling::reference}) {
    setup.scaling = scaling;
    const std::vector<Vec2> start = test::straight_path(setup);
    const MultiUavStageNlp problem(setup, {start});
    const CompiledNlp nlp(problem.nlp());
    std::mt19937_64 rng(11);
    std::normal_distribution<double> noise(0.0, 5.0);
    for (int trial = 0; trial < 5; ++trial) {
      std::vector<Vec2> path = start;
      for (Vec2& s : path) s = {s[0] + noise(rng), s[1] + noise(rng)};
      const std::vector<double> x = problem.variables({path});
      const MultiUavStageMetrics m = evaluate_multi_uav_stage(setup, {path});
      EXPECT_LT(relative(nlp.objective(x.data()), m.objective), 1e-12) << scaling;
      std::vector<double> g(static_cast<std::size_t>(nlp.m()));
      nlp.constraints(x.data(), g.data());
      const double energy = g.back() * kEnergyScaleJ + setup.energy_budgets_j[0];
      EXPECT_GE(energy, m.energy_j[0] - 1e-9);  // the smoothed energy bounds the exact one
      // ... by at most Tf sum_n c 1.5 eps^2 V_n, c = 0.5 D0 rho s A (clarification 5).
      const PropulsionParams& p = k.power;
      const double eps = k.cubic_smoothing_mps;
      const double gap = setup.n_waypoints * k.flight_s * 0.5 * p.d0 * p.rho * p.s * p.a * 1.5 *
                         eps * eps * k.vmax_mps;
      EXPECT_LT(energy - m.energy_j[0], gap);
    }
  }
}

}  // namespace
}  // namespace isac
