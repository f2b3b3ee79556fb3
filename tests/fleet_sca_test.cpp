// SCA for several UAVs (design/fleet_sca.hpp, problems/model/multi_uav_sca_problem.hpp): with one
// UAV it is the single-UAV SCA; with two UAVs and a binding separation every iterate keeps the
// separation under the exact model and J never increases; SCA and the direct NLP agree on a
// two-UAV stage; the exact evaluation of a later stage is the single-UAV one; the subproblem's
// derivatives pass the checker.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "fixtures.hpp"
#include "isac/design/stage_design.hpp"
#include "isac/problems/model/fleet_paths.hpp"
#include "isac/problems/model/fleet_stage.hpp"
#include "isac/problems/model/multi_uav_sca_problem.hpp"
#include "isac/problems/model/multi_uav_stage_nlp.hpp"
#include "isac/problems/model/start_paths.hpp"
#include "isac/problems/nlp/nlp_checker.hpp"
#include "isac/solvers/ipopt_solver.hpp"

namespace isac {
namespace {

using test::default_constants;
using test::mirrored;
using test::relative;

// The one stage designer, by method name (the fleet tests' former design_fleet_stage).
struct Method {
  std::string method = "direct";
  DesignOptions design;
};
StageDesign design_with(const MultiUavStage& stage, const Method& m) {
  return make_stage_designer(m.method, m.design)->design(stage);
}

// The SCA designer from given start paths; `trace`, when given, receives the SCA run of the
// same subproblem with the designer's hints (every iterate's J and metrics).
StageDesign sca_from(const MultiUavStage& stage, const std::vector<std::vector<Vec2>>& paths,
                     ScaResult* trace = nullptr) {
  MultiUavStage from = stage;
  from.initial_paths = paths;
  const StageDesign d = ScaDesigner(DesignOptions{}).design(from);
  if (trace) {
    const MultiUavScaProblem problem(stage, paths);
    SolveHints hints;
    hints.objective_scale = std::clamp(1.0 / problem.objective_magnitude(), 1e-4, 1e6);
    hints.initial_barrier = 1e-3;
    hints.zero_initial_multipliers = true;
    const IpoptSolver solver(DesignOptions::default_solver_options());
    *trace = ScaSolver(ScaOptions{}).solve(problem, solver, hints);
  }
  return d;
}

// Two UAVs from bases 500 m apart towards users 100 m apart, the target on the axis: both
// head for the axis, and the 300 m separation binds. The start paths are the single-UAV "user"
// paths kept on their side of the axis (clipped to x <= Lx/2 - 160 m: a projection, so no step
// gets longer), hence separated.
struct TwoUavCase {
  MultiUavStage stage;
  std::vector<std::vector<Vec2>> paths;
};

TwoUavCase two_uav_case(TargetObjective target_objective, int n_targets) {
  const Scenario sc = default_scenario();
  const ModelConstants k = ModelConstants::from(sc);
  const double lx = k.lx;
  UavConstants left = k.uav(), right = k.uav();
  left.user = {700.0, 1200.0};
  right.user = mirrored(left.user, lx);
  const int n = 10;
  TwoUavCase c;
  MultiUavStage& stage = c.stage;
  stage.scene = k.scene();
  stage.uavs = {left, right};
  stage.starts = {{500.0, 100.0}, mirrored({500.0, 100.0}, lx)};
  stage.energy_budgets_j = {12000.0, 12000.0};
  stage.target_estimates = {{lx / 2.0, 450.0}};
  if (n_targets == 2) stage.target_estimates.push_back({lx / 2.0, 900.0});
  stage.n_waypoints = n;
  stage.eta = 0.8;
  stage.min_separation_m = 300.0;
  stage.target_objective = target_objective;
  const UavStageStart s{stage.starts[0], n, 12000.0, stage.target_estimates[0]};
  std::vector<Vec2> path_left = start_path(ModelConstants(k.scene(), left), s, "user"), path_right;
  for (Vec2& p : path_left) p[0] = std::min(p[0], lx / 2.0 - 160.0);
  for (const Vec2& p : path_left) path_right.push_back(mirrored(p, lx));
  c.paths = {path_left, path_right};
  return c;
}

TEST(FleetSca, TwoUavsKeepABindingSeparationAndJNeverIncreases) {
  const TwoUavCase c = two_uav_case(TargetObjective::sum, 1);
  const MultiUavScaProblem problem(c.stage, c.paths);
  const MultiUavStageMetrics start = problem.evaluate(c.paths);
  ASSERT_TRUE(start.feasible) << start.max_relative_violation;  // the test's premise
  ScaResult trace;
  const StageDesign d = sca_from(c.stage, c.paths, &trace);
  ASSERT_TRUE(d.success) << d.status;
  EXPECT_EQ(d.status, "Converged");
  EXPECT_GT(d.iterations, 1);
  EXPECT_GT(d.inner_iterations, d.iterations);
  EXPECT_LT(d.metrics.objective, start.objective);
  const double d_min = c.stage.min_separation_m;
  double closest = kInfinity;
  for (int i = 0; i < c.stage.n_waypoints; ++i) {
    const double dist =
        std::hypot(d.paths[0][i][0] - d.paths[1][i][0], d.paths[0][i][1] - d.paths[1][i][1]);
    EXPECT_GE(dist, d_min * (1.0 - 1e-9)) << "slot " << i + 1;
    closest = std::min(closest, dist);
  }
  EXPECT_DOUBLE_EQ(closest, d.metrics.min_distance_m);
  EXPECT_LT(closest, d_min * (1.0 + 1e-3));  // the separation binds
  EXPECT_TRUE(problem.evaluate(d.paths).feasible);
  EXPECT_TRUE(d.metrics.feasible);
  EXPECT_LE(d.metrics.max_relative_violation, kFeasibilityTolerance);
  // Every iterate: the separation under the exact model (the line search accepts only
  // exactly feasible points, and the linearised bound is below ||.||^2), J monotone.
  ASSERT_GE(trace.history.size(), 3u);
  for (std::size_t l = 1; l < trace.history.size(); ++l) {
    EXPECT_LE(trace.history[l].objective, trace.history[l - 1].objective) << "iteration " << l;
    EXPECT_GE(trace.history[l].metrics.at("min_distance_m"), d_min * (1.0 - 1e-9)) << l;
  }
  EXPECT_DOUBLE_EQ(trace.history.front().objective, start.objective);
  EXPECT_DOUBLE_EQ(trace.history.back().objective, d.metrics.objective);
  // Mirror-symmetric data, a mirror-symmetric design (SCA's iterates keep the symmetry).
  for (int i = 0; i < c.stage.n_waypoints; ++i) {
    const Vec2 m = mirrored(d.paths[0][i], c.stage.scene.lx);
    EXPECT_NEAR(d.paths[1][i][0], m[0], 1e-3) << i;
    EXPECT_NEAR(d.paths[1][i][1], m[1], 1e-3) << i;
  }
}

TEST(FleetSca, WorstOfTwoTargetsIsMonotoneAndSeparated) {
  const TwoUavCase c = two_uav_case(TargetObjective::worst, 2);
  ScaResult trace;
  const StageDesign d = sca_from(c.stage, c.paths, &trace);
  ASSERT_TRUE(d.success) << d.status;
  ASSERT_EQ(d.metrics.crb_m2.size(), 2u);
  const double worst = std::max(d.metrics.crb_m2[0], d.metrics.crb_m2[1]);
  double rates = d.metrics.rate_avg_bps[0] + d.metrics.rate_avg_bps[1];
  EXPECT_NEAR(
      d.metrics.objective,
      // the rate term is the mean over the two UAVs (MultiUavStage's objective)
      c.stage.eta * worst - (1.0 - c.stage.eta) / (2.0 * c.stage.scene.bandwidth_hz) * rates,
      1e-12 * std::abs(d.metrics.objective));
  EXPECT_GE(d.metrics.min_distance_m, c.stage.min_separation_m * (1.0 - 1e-9));
  for (std::size_t l = 1; l < trace.history.size(); ++l) {
    EXPECT_LE(trace.history[l].objective, trace.history[l - 1].objective) << "iteration " << l;
  }
  EXPECT_LT(d.metrics.objective, trace.history.front().objective);
}

TEST(FleetSca, AgreesWithTheDirectNlpOnATwoUavStage) {
  const TwoUavCase c = two_uav_case(TargetObjective::sum, 1);
  const StageDesign sca = sca_from(c.stage, c.paths);
  ASSERT_TRUE(sca.success) << sca.status;
  // The exact NLP (problems/model/multi_uav_stage_nlp.hpp) solved by Ipopt from the same start.
  const MultiUavStageNlp direct(c.stage, c.paths);
  const CompiledNlp compiled(direct.nlp());
  const SolveResult r = IpoptSolver(DesignOptions::default_solver_options())
                            .solve(compiled, direct.variables(c.paths));
  ASSERT_TRUE(r.success) << describe(r);
  const MultiUavStageMetrics exact = evaluate_multi_uav_stage(c.stage, direct.waypoints(r.x));
  ASSERT_TRUE(exact.feasible);
  // Both are local solutions of the same stage from the same start; 1e-6 relative on J
  // (measured 4e-9: both stop at the same KKT point within their tolerances; docs/MULTI_UAV.md).
  EXPECT_LT(relative(sca.metrics.objective, exact.objective), 1e-6)
      << "sca " << sca.metrics.objective << ", direct " << exact.objective;
}

TEST(FleetSca, DesignFleetStageDispatchesScaAndAgreesWithDirect) {
  // Through design_fleet_stage, both methods from the fleet start family "straight"
  // (problems/model/fleet_paths.hpp: pushed apart where they meet the separation).
  const TwoUavCase c = two_uav_case(TargetObjective::sum, 1);
  Method o;
  o.design.starts = {"straight"};
  o.method = "sca";
  const StageDesign sca = design_with(c.stage, o);
  o.method = "direct";
  const StageDesign direct = design_with(c.stage, o);
  ASSERT_TRUE(sca.success) << sca.status;
  ASSERT_TRUE(direct.success) << direct.status;
  EXPECT_EQ(sca.method, "sca");
  EXPECT_EQ(sca.start, "straight");
  EXPECT_TRUE(sca.metrics.feasible);
  EXPECT_GE(sca.metrics.min_distance_m, c.stage.min_separation_m * (1.0 - 1e-9));
  EXPECT_GT(sca.iterations, 1);
  EXPECT_LT(relative(sca.metrics.objective, direct.metrics.objective), 1e-6)  // measured 4e-9
      << "sca " << sca.metrics.objective << ", direct " << direct.metrics.objective;
  o.method = "sca";
  o.design.starts = {"straight", "spiral"};
  try {
    design_with(c.stage, o);
    FAIL() << "accepted start family spiral";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'spiral' is not one of: straight,user,estimate,loop"),
              std::string::npos)
        << e.what();
  }
}

TEST(FleetSca, MovingUsersAndAnEarlierStageAgreeWithDirect) {
  // A later stage (earlier FIM, earlier rates) with users that move during it: the SCA's
  // parameters (user_track, earlier FIMs with the prior, the running rate) mean what the
  // exact NLP's mean, so both methods reach the same design from the same start family.
  TwoUavCase c = two_uav_case(TargetObjective::sum, 1);
  MultiUavStage& s = c.stage;
  const UavConstants& u0 = s.uavs[0];
  s.earlier_fims = {
      fim_of_points(s.scene, u0, {{600.0, 300.0}, {650.0, 350.0}}, s.target_estimates[0])};
  s.earlier_rate_sums_bps = {4.0e7, 3.5e7};
  s.earlier_waypoints = 10;
  for (const UavConstants& u : s.uavs) {
    std::vector<Vec2> track;
    const double dir = u.user[0] < s.scene.lx / 2.0 ? -1.0 : 1.0;  // the users drift apart
    for (int i = 0; i < s.n_waypoints; ++i) track.push_back({u.user[0] + dir * 8.0 * i, u.user[1]});
    s.user_tracks.push_back(track);
  }
  Method o;
  o.design.starts = {"straight"};
  o.method = "sca";
  const StageDesign sca = design_with(s, o);
  o.method = "direct";
  const StageDesign direct = design_with(s, o);
  ASSERT_TRUE(sca.success) << sca.status;
  ASSERT_TRUE(direct.success) << direct.status;
  EXPECT_TRUE(sca.metrics.feasible);
  EXPECT_LT(relative(sca.metrics.objective, direct.metrics.objective), 1e-6)  // measured 4e-9
      << "sca " << sca.metrics.objective << ", direct " << direct.metrics.objective;
  // The tracks matter: the same stage with fixed users has another optimum (measured 1.6e-3
  // relative apart).
  MultiUavStage fixed = s;
  fixed.user_tracks.clear();
  EXPECT_GT(relative(design_with(fixed, o).metrics.objective, direct.metrics.objective), 1e-4);
}

TEST(FleetSca, CrossingUavsOfAFleetScenarioKeepTheSeparation) {
  // examples/two_uav_stage.cpp's fleet: each UAV serves the user on the far side, so their
  // paths cross and the 100 m separation binds; stage 1 from first_fleet_stage.
  Scenario sc = default_scenario();
  FleetUavParams a, b;
  static_cast<UavParams&>(a) = sc.uav;
  static_cast<UavParams&>(b) = sc.uav;
  a.base = {100.0, 100.0}, a.user = 0;
  b.base = {1400.0, 100.0}, b.user = 1;
  sc.fleet.uavs = {a, b};
  sc.fleet.users = {UserParams{{1300.0, 1200.0}, {0.0, 0.0}},
                    UserParams{{200.0, 1300.0}, {0.0, 0.0}}};
  sc.fleet.targets = {TargetParams{{1100.0, 650.0}, {1200.0, 700.0}},
                      TargetParams{{450.0, 950.0}, {400.0, 900.0}}};
  sc.design.min_separation_m = 100.0;
  const MultiUavStage stage = first_fleet_stage(sc);
  Method o;
  o.method = "sca";
  const StageDesign sca = design_with(stage, o);
  o.method = "direct";
  const StageDesign direct = design_with(stage, o);
  ASSERT_TRUE(sca.success) << sca.status;
  ASSERT_TRUE(direct.success) << direct.status;
  EXPECT_TRUE(sca.metrics.feasible);
  EXPECT_GE(sca.metrics.min_distance_m, stage.min_separation_m * (1.0 - 1e-9));
  EXPECT_LT(sca.metrics.min_distance_m, stage.min_separation_m * (1.0 + 1e-3));  // it binds
  EXPECT_LT(relative(sca.metrics.objective, direct.metrics.objective), 1e-6)
      << "sca " << sca.metrics.objective << ", direct " << direct.metrics.objective;
}

// 2 UAVs (different altitudes and users) x 2 targets, separation, the worst-CRB epigraph, an
// earlier stage and moving users: every term of the subproblem.
MultiUavStage checker_stage(const ModelConstants& k, std::vector<std::vector<Vec2>>& paths) {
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
  stage.target_objective = TargetObjective::worst;
  stage.earlier_fims = {fim_of_points(k, {{900.0, 500.0}}, {1200.0, 700.0}),
                        fim_of_points(k, {{900.0, 500.0}}, {400.0, 900.0})};
  stage.earlier_rate_sums_bps = {3e6, 2e6};
  stage.earlier_waypoints = 4;
  for (const UavConstants& u : stage.uavs) {
    std::vector<Vec2> track;
    for (int i = 0; i < stage.n_waypoints; ++i) track.push_back({u.user[0] + 5.0 * i, u.user[1]});
    stage.user_tracks.push_back(track);
  }
  UavStageStart s{stage.starts[0], 10, 9000.0, {1200.0, 700.0}};
  paths = {start_path(k, s, "straight")};
  s.start = stage.starts[1];
  paths.push_back(start_path(ModelConstants(k.scene(), other), s, "straight"));
  return stage;
}

// The reports of check_nlp on the subproblem linearised at a point off the start paths,
// checked at another one.
std::vector<CheckReport> subproblem_reports(double proximal, int& n_constraints,
                                            bool moving_targets = false,
                                            bool expected_crb = false) {
  const ModelConstants k = default_constants();
  std::vector<std::vector<Vec2>> paths;
  MultiUavStage stage = checker_stage(k, paths);
  if (expected_crb) {  // two samples per target, each its own earlier FIM (a robust design)
    stage.target_track_samples = 2;
    stage.robust_criterion = RobustCriterion::expected_crb;
    const std::size_t slots = hover_indices(stage.n_waypoints, k.mu).size();
    for (std::size_t j = 0; j < stage.target_estimates.size(); ++j) {
      const Vec2& t = stage.target_estimates[j];
      std::vector<Vec2> tracks;
      for (const double offset : {-60.0, 80.0})
        for (std::size_t i = 0; i < slots; ++i) tracks.push_back({t[0] + offset, t[1] - offset});
      stage.target_tracks.push_back(tracks);
      stage.earlier_sample_fims.push_back(
          {scaled(stage.earlier_fims[j], 0.5), scaled(stage.earlier_fims[j], 1.5)});
    }
  }
  if (moving_targets) {  // each hovering slot sees the targets elsewhere (issue 22)
    for (const Vec2& t : stage.target_estimates) {
      std::vector<Vec2> track;
      for (std::size_t i = 0; i < hover_indices(stage.n_waypoints, k.mu).size(); ++i)
        track.push_back(
            {t[0] + 40.0 * static_cast<double>(i), t[1] - 25.0 * static_cast<double>(i)});
      stage.target_tracks.push_back(track);
    }
    // Target 0's velocity estimated: the posterior CRB of its state (moving_target.hpp).
    MultiUavStage::TargetState state;
    state.estimated = true;
    state.earlier.p = {1e-5, 2e-5, 1e-6};
    state.earlier.q = {1e-4, 1e-4, 0.0};
    state.earlier.r = {0.5, 0.4, 0.01};
    for (std::size_t i = 0; i < stage.target_tracks[0].size(); ++i)
      state.slot_times_s.push_back(30.0 + 8.5 * static_cast<double>(i));
    state.crb_time_s = 90.0;
    stage.target_states = {state, MultiUavStage::TargetState{}};
  }
  const MultiUavScaProblem problem(stage, paths, {.proximal = proximal, .crb_curvature = true});
  CompiledNlp c(problem.subproblem());
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> z = problem.initial_point(), x = z;
  for (std::size_t i = 0; i < z.size(); ++i) z[i] += 0.05 * u(rng), x[i] += 0.05 * u(rng);
  c.set_parameters(problem.subproblem_parameters(z));
  std::vector<double> lambda(static_cast<std::size_t>(c.m()));
  for (double& l : lambda) l = u(rng);
  n_constraints = c.m();
  return check_nlp(c, x, lambda, 1.0, 1e-4);
}

void expect_passed(const CheckReport& r) {
  EXPECT_TRUE(r.passed) << r.what << ": max rel error " << r.max_rel_error << " at (" << r.worst.row
                        << ", " << r.worst.col << "): " << r.worst.value << " vs "
                        << r.worst.reference;
  EXPECT_EQ(r.pattern_errors, 0) << r.what;
  EXPECT_GT(r.entries_checked, 0) << r.what;
}

TEST(FleetSca, SubproblemDerivativesPassTheChecker) {
  int m = 0;
  const std::vector<CheckReport> reports = subproblem_reports(0.0, m);
  ASSERT_EQ(reports.size(), 6u);  // with the Hessian
  for (const CheckReport& r : reports) expect_passed(r);
  // Per UAV speed, (51a), (51b) per slot and the energy; 10 separations; 2 epigraph rows.
  EXPECT_EQ(m, 2 * (3 * 10 + 1) + 10 + 2);
}

TEST(FleetSca, SubproblemWithMovingTargetsPassesTheChecker) {
  int m = 0;
  const std::vector<CheckReport> reports = subproblem_reports(0.0, m, true);
  ASSERT_EQ(reports.size(), 6u);
  for (const CheckReport& r : reports) expect_passed(r);
}

// design.robust_criterion = expected-crb: the mean of the samples' CRB~s, linearised with its
// curvature, for 2 UAVs x 2 targets (worst).
TEST(FleetSca, SubproblemWithTheExpectedCrbPassesTheChecker) {
  int m = 0;
  const std::vector<CheckReport> reports = subproblem_reports(0.0, m, false, true);
  ASSERT_EQ(reports.size(), 6u);
  for (const CheckReport& r : reports) expect_passed(r);
}

TEST(FleetSca, SubproblemWithProximalTermPassesTheChecker) {
  // The proximal term rho (x - z)^2 has parameters inside the Hessian (z, and rho): both
  // references, finite differences and AutoDiff (check_nlp seeds the parameters' derivative
  // vectors with zeros since the AutoDiff reference once lost these entries).
  int m = 0;
  const std::vector<CheckReport> reports = subproblem_reports(0.1, m);
  ASSERT_EQ(reports.size(), 6u);
  for (const CheckReport& r : reports) expect_passed(r);
}

TEST(FleetSca, BadStagesAreNamedErrors) {
  const TwoUavCase c = two_uav_case(TargetObjective::sum, 1);
  MultiUavStage bad = c.stage;
  bad.eta = 1.5;
  try {
    MultiUavScaProblem p(bad, c.paths);
    FAIL() << "accepted eta = 1.5";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("eta = 1.5"), std::string::npos) << e.what();
  }
  bad = c.stage;
  bad.earlier_fims = {Fim<double>{}, Fim<double>{}};
  EXPECT_THROW(MultiUavScaProblem(bad, c.paths), std::invalid_argument);
  bad = c.stage;
  bad.user_tracks = {std::vector<Vec2>(3)};
  EXPECT_THROW(MultiUavScaProblem(bad, c.paths), std::invalid_argument);
  EXPECT_THROW(MultiUavScaProblem(c.stage, {c.paths[0]}), std::invalid_argument);
}

}  // namespace
}  // namespace isac

// ---- Every scaling, and the constrained objectives (issue 19: one SCA subproblem for U >= 1)

namespace isac {
namespace {

TEST(FleetSca, TwoUavRateFloorAndCrbCapAreMetByTheDesign) {
  // From separated start paths that meet the bound, every SCA iterate is feasible for the exact
  // model, the bound included (the floor on the rate models is conservative; the exact cap is
  // checked by the line search): the design meets it and improves the objective.
  TwoUavCase c = two_uav_case(TargetObjective::sum, 1);
  const MultiUavStageMetrics start = evaluate_multi_uav_stage(c.stage, c.paths);
  ASSERT_TRUE(start.feasible);
  MultiUavStage floor = c.stage;
  floor.objective = DesignObjective::rate_floor;
  floor.rate_floor_bps = 0.999 * start.rate_mean_bps;
  MultiUavStage cap = c.stage;
  cap.objective = DesignObjective::crb_cap;
  cap.crb_cap_m2 = 1.001 * start.sensing_m2;
  for (const MultiUavStage& stage : {floor, cap}) {
    SCOPED_TRACE(stage.objective);
    const MultiUavStageMetrics m0 = evaluate_multi_uav_stage(stage, c.paths);
    ASSERT_TRUE(m0.feasible) << m0.max_relative_violation;
    const StageDesign d = sca_from(stage, c.paths);
    ASSERT_TRUE(d.success) << d.status;
    const MultiUavStageMetrics m = evaluate_multi_uav_stage(stage, d.paths);
    EXPECT_TRUE(m.feasible) << m.max_relative_violation;
    EXPECT_TRUE(m.constraint_met) << m.constraint_violation;
    EXPECT_LT(m.objective, m0.objective);
    EXPECT_GE(m.min_distance_m, stage.min_separation_m * (1.0 - kFeasibilityTolerance));
  }
}

}  // namespace
}  // namespace isac
