// The stage designers (SCA and direct) on the default scenario: monotone SCA, feasibility of
// both results under the exact model, direct polishing of the SCA result, the behaviour at the
// ends of the trade-off (eta = 0 flies to the user, eta = 1 spreads the hovering points around
// the target estimate), a late short stage with a budget near the least energy, and the
// "reference" objective scaling (clarification 3).
#include "isac/design/stage_design.hpp"
#include "fixtures.hpp"
#include "isac/problems/model/fleet_stage.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "isac/estimation/mission.hpp"
#include "isac/problems/model/propulsion.hpp"

namespace isac {
namespace {
using test::first_stage;

using test::default_constants;
using test::distance;

constexpr double kPi = std::numbers::pi;

double mean_distance(const std::vector<Vec2>& path, const Vec2& c) {
  double sum = 0.0;
  for (const Vec2& s : path) sum += distance(s, c);
  return sum / static_cast<double>(path.size());
}

// The smallest arc (degrees) that holds every direction from c to the points: 360 minus the
// largest gap between consecutive angles.
double angular_span_deg(const std::vector<Vec2>& points, const Vec2& c) {
  std::vector<double> a;
  for (const Vec2& p : points) a.push_back(std::atan2(p[1] - c[1], p[0] - c[0]));
  std::sort(a.begin(), a.end());
  double gap = a.front() + 2.0 * kPi - a.back();
  for (std::size_t i = 1; i < a.size(); ++i) gap = std::max(gap, a[i] - a[i - 1]);
  return (2.0 * kPi - gap) * 180.0 / kPi;
}

std::vector<Vec2> hovering_points(const ModelConstants& k, const std::vector<Vec2>& path) {
  std::vector<Vec2> h;
  for (int i : hover_indices(static_cast<int>(path.size()), k.mu)) h.push_back(path[i]);
  return h;
}

void expect_feasible(const ModelConstants& k, const MultiUavStage& setup, const StageDesign& d,
                     const std::string& what) {
  ASSERT_EQ(static_cast<int>(d.waypoints().size()), setup.n_waypoints) << what;
  const MultiUavStageMetrics m = evaluate_multi_uav_stage(setup, d.paths);
  EXPECT_TRUE(m.feasible) << what << ": violation " << m.max_relative_violation;
  // Ipopt may end a hair outside its constraint (constr_viol_tol, bound_relax_factor): the
  // mission keeps kEnergyMarginJ back from every stage budget for exactly this.
  EXPECT_LE(m.energy_j[0], setup.energy_budgets_j[0] + kEnergyMarginJ)
      << what << ": over by " << m.energy_j[0] - setup.energy_budgets_j[0] << " J";
  EXPECT_LE(m.max_speed_mps[0], k.vmax_mps * (1.0 + kFeasibilityTolerance)) << what;
  EXPECT_TRUE(d.metrics.feasible) << what;
  EXPECT_NEAR(d.metrics.objective, m.objective, 1e-12 * std::abs(m.objective)) << what;
}

void expect_monotone(const StageDesign& d, const std::string& what) {
  ASSERT_GE(d.objective_history.size(), 2u) << what;
  for (std::size_t i = 1; i < d.objective_history.size(); ++i) {
    EXPECT_LE(d.objective_history[i], d.objective_history[i - 1]) << what << ", iteration " << i;
  }
  EXPECT_EQ(d.objective_history.back(), d.metrics.objective) << what;
}

// ---------------------------------------------------------------------------------------------

class TradeoffDesign : public testing::TestWithParam<double> {};

TEST_P(TradeoffDesign, BothMethodsFeasibleAndDirectPolishesSca) {
  const ModelConstants k = default_constants();
  const double eta = GetParam();
  MultiUavStage setup = first_stage(25, eta);
  const std::string what = "eta " + std::to_string(eta);

  const StageDesign sca = make_stage_designer("sca")->design(setup);
  EXPECT_TRUE(sca.success) << what << ": " << sca.status;
  EXPECT_EQ(sca.method, "sca");
  EXPECT_GT(sca.iterations, 0);
  EXPECT_GE(sca.inner_iterations, sca.iterations);
  EXPECT_EQ(sca.objective_history.size(), static_cast<std::size_t>(sca.iterations) + 1);
  expect_monotone(sca, what + ", sca");
  expect_feasible(k, setup, sca, what + ", sca");
  // A real improvement over the straight start.
  EXPECT_LT(sca.objective_history.back(), sca.objective_history.front()) << what;

  const StageDesign direct = make_stage_designer("direct")->design(setup);
  EXPECT_TRUE(direct.success) << what << ": " << direct.status;
  EXPECT_FALSE(direct.fell_back) << what;
  expect_feasible(k, setup, direct, what + ", direct");
  EXPECT_LT(direct.metrics.objective, direct.objective_history.front()) << what;

  // Direct started from the SCA solution ends no worse than SCA.
  setup.initial_paths = {sca.waypoints()};
  const StageDesign polished = make_stage_designer("direct")->design(setup);
  EXPECT_TRUE(polished.success) << what << ": " << polished.status;
  expect_feasible(k, setup, polished, what + ", direct from sca");
  const double j_sca = sca.metrics.objective;
  EXPECT_LE(polished.metrics.objective, j_sca + 1e-9 * std::abs(j_sca)) << what;
  EXPECT_EQ(polished.objective_history.front(), j_sca) << what;
}

INSTANTIATE_TEST_SUITE_P(DefaultScenario, TradeoffDesign, testing::Values(0.5, 0.8));

// ---------------------------------------------------------------------------------------------
// The ends of the trade-off.

TEST(StageDesign, CommunicationOnlyHeadsForTheUser) {
  const ModelConstants k = default_constants();
  const MultiUavStage setup = first_stage(25, 0.0);
  const std::vector<Vec2> straight = test::straight_path(setup);
  for (const std::string method : {"sca", "direct"}) {
    const StageDesign d = make_stage_designer(method)->design(setup);
    EXPECT_TRUE(d.success) << method << ": " << d.status;
    expect_feasible(k, setup, d, method);
    const double start = distance(setup.starts[0], k.user);
    const double end = distance(d.waypoints().back(), k.user);
    // 25 waypoints at up to 45 m each cover 1125 m of the 1628 m to the user.
    EXPECT_LT(end, 0.4 * start) << method;
    EXPECT_LT(mean_distance(d.waypoints(), k.user), mean_distance(straight, k.user)) << method;
    // Distance to the user never increases along the path (it flies straight at it).
    for (std::size_t i = 1; i < d.waypoints().size(); ++i) {
      EXPECT_LE(distance(d.waypoints()[i], k.user), distance(d.waypoints()[i - 1], k.user) + 1e-6)
          << method << ", waypoint " << i + 1;
    }
  }
}

// Stage 2 of Algorithm 1 after a straight first stage of 25 waypoints (earlier waypoints and
// hovering points as data), with the estimate moved as an MLE update would.
MultiUavStage second_stage(const ModelConstants& k, int n, double eta) {
  const MultiUavStage first = first_stage(25, eta);
  const std::vector<Vec2> earlier = test::straight_path(first);
  MultiUavStage setup = test::after_flight(first, earlier);
  setup.n_waypoints = n;
  setup.energy_budgets_j[0] =
      first.energy_budgets_j[0] - path_energy_j(k, first.starts[0], earlier, 5);
  return setup;
}

TEST(StageDesign, SensingOnlySpreadsTheHoveringPointsAroundTheEstimate) {
  // From the base, 25 waypoints (at most 1125 m) do not even reach the estimate 1253 m away:
  // 40 waypoints do, with some to spare.
  const ModelConstants k = default_constants();
  const MultiUavStage setup = first_stage(40, 1.0);
  const std::vector<Vec2> straight = test::straight_path(setup);
  const double straight_span =
      angular_span_deg(hovering_points(k, straight), setup.target_estimates[0]);
  for (const std::string method : {"sca", "direct"}) {
    const StageDesign d = make_stage_designer(method)->design(setup);
    EXPECT_TRUE(d.success) << method << ": " << d.status;
    expect_feasible(k, setup, d, method);
    const double span =
        angular_span_deg(hovering_points(k, d.waypoints()), setup.target_estimates[0]);
    EXPECT_GT(span, 90.0) << method << " (straight path: " << straight_span << " degrees)";
    EXPECT_GT(span, straight_span) << method;
    // Much better localisation than the straight path.
    EXPECT_LT(d.metrics.sensing_m2, 0.5 * d.crb_history.front()) << method;
  }
}

// ---------------------------------------------------------------------------------------------
// A late, short stage whose budget is close to the least energy: the straight path at Vstr
// does not fit, the straight start path falls back to the power-minimising speed, and both methods
// still return feasible paths.

MultiUavStage late_stage(const ModelConstants& k, double budget_over_least) {
  MultiUavStage setup = second_stage(k, 7, 0.8);
  setup.target_estimates[0] = {1000.0, 900.0};  // as if the MLE had moved it
  setup.energy_budgets_j[0] = budget_over_least * least_stage_energy_j(default_scenario().uav, 7);
  return setup;
}

TEST(StageDesign, LateShortStageNearTheLeastEnergyStaysFeasible) {
  const ModelConstants k = default_constants();
  for (double factor : {1.001, 1.02}) {
    const MultiUavStage setup = late_stage(k, factor);
    const std::string what = "budget " + std::to_string(factor) + " E_min";
    // The straight path at Vstr would need more than the budget ...
    const double straight_energy = k.flight_s * 7 * propulsion_power_w(k.power, setup.vstr_mps[0]) +
                                   k.hover_s * k.hover_power_w();
    ASSERT_GT(straight_energy, setup.energy_budgets_j[0]) << what;
    // ... so the start path is the fallback one, and it fits.
    const std::vector<Vec2> start = test::straight_path(setup);
    ASSERT_EQ(start.size(), 7u);
    const MultiUavStageMetrics m0 = evaluate_multi_uav_stage(setup, {start});
    EXPECT_TRUE(m0.feasible) << what << ": energy " << m0.energy_j[0] << " of "
                             << setup.energy_budgets_j[0];
    for (const std::string method : {"sca", "direct"}) {
      const StageDesign d = make_stage_designer(method)->design(setup);
      expect_feasible(k, setup, d, what + ", " + method);
      EXPECT_LE(d.metrics.objective, m0.objective + 1e-9 * std::abs(m0.objective))
          << what << ", " << method << ": " << d.status;
    }
  }
}

TEST(StageDesign, FallbackPathFitsAtExactlyTheLeastEnergy) {
  // At E_m = E_min (clarification 6) only the power-minimising speed fits; the fallback path
  // flies it on every segment, including the back-and-forth once at the midpoint.
  const ModelConstants k = default_constants();
  MultiUavStage setup = late_stage(k, 1.0);
  for (int n : {3, 7, 40}) {
    setup.n_waypoints = n;
    // 1e-9 relative for the round-off of the golden-section minimum of P(V).
    setup.energy_budgets_j[0] = least_stage_energy_j(default_scenario().uav, n) * (1.0 + 1e-9);
    const std::vector<Vec2> path = test::straight_path(setup);
    ASSERT_EQ(static_cast<int>(path.size()), n);
    const MultiUavStageMetrics m = evaluate_multi_uav_stage(setup, {path});
    EXPECT_TRUE(m.feasible) << n << " waypoints: energy " << m.energy_j[0] << " of "
                            << setup.energy_budgets_j[0];
  }
}

// ---------------------------------------------------------------------------------------------

TEST(StageDesign, ReferenceScalingWorksForBothMethods) {
  const ModelConstants k = default_constants();
  MultiUavStage setup = first_stage(25, 0.5);
  setup.scaling = ObjectiveScaling::reference;
  const FleetObjectiveWeights w = objective_weights(setup);
  // The weights make the straight path's terms 0.5 and -0.5 (clarification 3).
  const MultiUavStageMetrics m0 = evaluate_multi_uav_stage(setup, {test::straight_path(setup)});
  EXPECT_NEAR(w.crb * m0.sensing_m2, 0.5, 1e-12);
  EXPECT_NEAR(w.rate * m0.rate_avg_bps[0], 0.5, 1e-12);
  EXPECT_NEAR(m0.objective, 0.0, 1e-12);
  for (const std::string method : {"sca", "direct"}) {
    const StageDesign d = make_stage_designer(method)->design(setup);
    EXPECT_TRUE(d.success) << method << ": " << d.status;
    expect_feasible(k, setup, d, method);
    EXPECT_LT(d.metrics.objective, -0.1) << method;
    if (method == "sca") expect_monotone(d, method);
  }
}

TEST(StageDesign, UnknownMethodAndBadSetupAreRejected) {
  EXPECT_THROW(make_stage_designer("newton"), std::invalid_argument);
  MultiUavStage setup = first_stage(0, 0.5);
  EXPECT_THROW(make_stage_designer("sca")->design(setup), std::invalid_argument);
  setup = first_stage(5, 0.5);
  setup.initial_paths = {{{100.0, 100.0}}};
  EXPECT_THROW(make_stage_designer("direct")->design(setup), std::invalid_argument);
}

}  // namespace
}  // namespace isac
