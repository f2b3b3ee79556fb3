// The multi-UAV stage NLP (problems/model/multi_uav_stage_nlp.hpp): with one UAV and one target it
// is the single-UAV direct NLP (objective and constraints to 1e-9 relative), also for a later
// stage with earlier data; one compiled NLP serves every stage of its shape; moving users,
// a shared user and the worst-CRB epigraph are what the model says; a mirror-symmetric
// two-UAV scene gives a mirror-symmetric design that keeps its separation; the derivatives
// pass the checker; bad sizes are named errors.
#include <fmt/format.h>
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
#include "isac/problems/model/multi_uav_stage_nlp.hpp"
#include "isac/problems/model/start_paths.hpp"
#include "isac/problems/nlp/nlp_checker.hpp"
#include "isac/solvers/ipopt_solver.hpp"

namespace isac {
namespace {

// Every check of the derivative checker passes at x, and checks something.
void expect_checks_pass(const CompiledNlp& c, const std::vector<double>& x,
                        const std::vector<double>& lambda) {
  for (const CheckReport& r : check_nlp(c, x, lambda, 1.0, 1e-4)) {
    EXPECT_TRUE(r.passed) << r.what << ": " << r.max_rel_error;
    EXPECT_GT(r.entries_checked, 0) << r.what;
  }
}
using test::first_stage;

using test::default_constants;
using test::mirrored;
using test::relative;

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
  const UavStageStart s{stage.starts[0], n, 12000.0, stage.target_estimates[0]};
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
  UavStageStart s{stage.starts[0], 10, 9000.0, {1200.0, 700.0}};
  const std::vector<Vec2> a = start_path(k, s, "straight");
  s.start = stage.starts[1];
  const std::vector<Vec2> b = start_path(ModelConstants(k.scene(), other), s, "straight");
  const MultiUavStageNlp problem(stage, {a, b});
  const CompiledNlp c(problem.nlp());
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> lambda(static_cast<std::size_t>(c.m()));
  for (double& l : lambda) l = u(rng);
  expect_checks_pass(c, problem.nlp().x_start(), lambda);
}

TEST(MultiUavStage, MismatchedSizesAreNamedErrors) {
  const ModelConstants k = default_constants();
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

// ---- Earlier stages, worst CRB, moving and shared users, parameters (issue 10, deliverable 2)

// A later single-UAV stage: stage 1's straight path flown, the second stage from its end.
MultiUavStage later_stage(const ModelConstants& k, int n_first, int n_second) {
  MultiUavStage first = first_stage();
  first.n_waypoints = n_first;
  const std::vector<Vec2> flown = test::straight_path(first);
  MultiUavStage s = first;
  s.target_estimates[0] = {1100.0, 800.0};  // a new estimate after stage 1
  s = test::after_flight(s, flown);
  s.n_waypoints = n_second;
  const int n_hover = static_cast<int>(hover_indices(n_first, k.mu).size());
  s.energy_budgets_j[0] =
      first.energy_budgets_j[0] - path_energy_j(k, first.starts[0], flown, n_hover);
  return s;
}

// f and g of two compiled NLPs agree to `tol` relative at x and at noisy points around it.
void expect_same_functions(const CompiledNlp& a, const CompiledNlp& b, std::vector<double> x,
                           double tol) {
  ASSERT_EQ(a.n(), b.n());
  ASSERT_EQ(a.m(), b.m());
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, 0.02);
  for (int trial = 0; trial < 4; ++trial) {
    EXPECT_LT(relative(b.objective(x.data()), a.objective(x.data())), tol) << trial;
    std::vector<double> ga(static_cast<std::size_t>(a.m())), gb(ga.size());
    a.constraints(x.data(), ga.data());
    b.constraints(x.data(), gb.data());
    for (std::size_t i = 0; i < ga.size(); ++i) {
      EXPECT_NEAR(gb[i], ga[i], tol * std::max(1.0, std::abs(ga[i]))) << i;
    }
    for (double& v : x) v += noise(rng);
  }
}

// A stage with earlier stages: the NLP's objective at a path is the exact evaluation's (no
// energy in J), and the evaluation's numbers are those of the earlier data plus the path's.
TEST(MultiUavStage, OneUavWithEarlierStagesEvaluatesItsEarlierData) {
  const ModelConstants k = default_constants();
  const MultiUavStage stage = later_stage(k, 25, 20);
  ASSERT_EQ(stage.earlier_waypoints, 25);
  const std::vector<Vec2> path = test::straight_path(stage);
  const MultiUavStageNlp multi(stage, {path});
  const CompiledNlp b(multi.nlp());
  const MultiUavStageMetrics mm = evaluate_multi_uav_stage(stage, {path});
  const double rate = (stage.earlier_rate_sums_bps[0] + rate_sum_bps(k, path)) /
                      static_cast<double>(stage.earlier_waypoints + path.size());
  EXPECT_LT(relative(mm.rate_avg_bps[0], rate), 1e-12);
  std::vector<Vec2> hovers;
  for (int i : hover_indices(static_cast<int>(path.size()), k.mu)) hovers.push_back(path[i]);
  Fim<double> fim = stage.earlier_fims[0];
  fim += fim_of_points(k, hovers, stage.target_estimates[0]);
  EXPECT_LT(relative(mm.crb_m2[0], crb_of_fim(with_design_prior(k, fim))), 1e-12);
  EXPECT_LT(relative(b.objective(multi.variables({path}).data()), mm.objective), 1e-12);
}

TEST(MultiUavStage, OneCompiledNlpServesEveryStageOfItsShape) {
  const ModelConstants k = default_constants();
  const MultiUavStage first = [] {
    MultiUavStage s = first_stage();
    s.n_waypoints = 20;
    return s;
  }();
  const MultiUavStage later = later_stage(k, 25, 20);
  MultiUavStage a = first, b = later;
  a.earlier_fims.clear(), a.earlier_rate_sums_bps.clear(), a.earlier_waypoints = 0;
  a.min_separation_m = b.min_separation_m = 0.0;
  a.eta = 0.3;  // the weights are parameters too
  EXPECT_EQ(multi_uav_shape_key(a), multi_uav_shape_key(b));
  const std::vector<Vec2> path = test::straight_path(later);
  const MultiUavStageNlp built_a(a, {path}), built_b(b, {path});
  CompiledNlp reused(built_a.nlp());
  reused.set_parameters(built_a.parameters(b));
  expect_same_functions(CompiledNlp(built_b.nlp()), reused, built_b.nlp().x_start(), 1e-15);
  // Another shape is refused by name.
  MultiUavStage c = b;
  c.target_objective = TargetObjective::worst;
  try {
    built_a.parameters(c);
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("shape"), std::string::npos) << e.what();
  }
}

// Two UAVs, two targets, earlier stages: the scene of the checker test below.
MultiUavStage two_by_two(const ModelConstants& k) {
  UavConstants other = k.uav();
  other.user = {200.0, 1300.0};
  other.altitude_sq = 150.0 * 150.0;
  MultiUavStage stage;
  stage.scene = k.scene();
  stage.uavs = {k.uav(), other};
  stage.starts = {{300.0, 300.0}, {1300.0, 400.0}};
  stage.energy_budgets_j = {7000.0, 7000.0};
  stage.target_estimates = {{1200.0, 700.0}, {400.0, 900.0}};
  stage.n_waypoints = 8;
  stage.eta = 0.6;
  stage.min_separation_m = 150.0;
  stage.earlier_fims = {fim_of_points(k.scene(), k.uav(), {{200.0, 200.0}, {300.0, 250.0}},
                                      stage.target_estimates[0]),
                        fim_of_points(k.scene(), other, {{1400.0, 300.0}, {1300.0, 350.0}},
                                      stage.target_estimates[1])};
  stage.earlier_rate_sums_bps = {3.0e7, 2.5e7};
  stage.earlier_waypoints = 10;
  return stage;
}

std::vector<std::vector<Vec2>> straight_paths(const MultiUavStage& stage) {
  std::vector<std::vector<Vec2>> paths;
  for (std::size_t u = 0; u < stage.uavs.size(); ++u) {
    const UavStageStart s{stage.starts[u], stage.n_waypoints, stage.energy_budgets_j[u],
                          stage.target_estimates[0]};
    paths.push_back(start_path(ModelConstants(stage.scene, stage.uavs[u]), s, "straight"));
  }
  return paths;
}

TEST(MultiUavStage, ShapeKeyHoldsEveryConstantOfEveryUav) {
  const ModelConstants k = default_constants();
  const MultiUavStage a = two_by_two(k);
  MultiUavStage b = a;
  b.uavs[1].power.parasite_exponent = 2;  // once missed by a hand-written key
  EXPECT_NE(multi_uav_shape_key(a), multi_uav_shape_key(b));
  b = a;
  b.uavs[1].vmax_mps = 25.0;
  EXPECT_NE(multi_uav_shape_key(a), multi_uav_shape_key(b));
  b = a;
  b.scene.hover_s = 2.0;
  EXPECT_NE(multi_uav_shape_key(a), multi_uav_shape_key(b));
  // Parameters do not change the shape: starts, budgets, estimates, earlier data, eta, d_min.
  b = a;
  b.starts[1] = {1000.0, 500.0};
  b.energy_budgets_j[0] = 5000.0;
  b.target_estimates[1] = {500.0, 1000.0};
  b.earlier_fims.clear();
  b.earlier_waypoints = 30;
  b.eta = 0.2;
  b.min_separation_m = 60.0;
  EXPECT_EQ(multi_uav_shape_key(a), multi_uav_shape_key(b));
}

TEST(MultiUavStage, MovingUserRatesUseTheUserOfEachSlot) {
  const ModelConstants k = default_constants();
  MultiUavStage fixed = two_by_two(k);
  const std::vector<std::vector<Vec2>> paths = straight_paths(fixed);
  // Tracks that stand at the fixed users: the same functions as without tracks.
  MultiUavStage standing = fixed;
  for (const UavConstants& u : fixed.uavs) {
    standing.user_tracks.push_back(std::vector<Vec2>(fixed.n_waypoints, u.user));
  }
  EXPECT_NE(multi_uav_shape_key(fixed), multi_uav_shape_key(standing));
  const MultiUavStageNlp a(fixed, paths), b(standing, paths);
  ASSERT_EQ(b.user_track_blocks().size(), 2u);
  EXPECT_EQ(b.user_track_blocks()[1].name, "uav1.user_track");  // uav[1], 0-based
  expect_same_functions(CompiledNlp(a.nlp()), CompiledNlp(b.nlp()), a.nlp().x_start(), 1e-14);
  // A moving user: the objective is the sum of the rates to the user where it is at each slot.
  MultiUavStage moving = fixed;
  moving.user_tracks.assign(2, {});
  for (int i = 0; i < fixed.n_waypoints; ++i) {
    moving.user_tracks[0].push_back({1300.0 - 40.0 * i, 1200.0});
    moving.user_tracks[1].push_back({200.0, 1300.0 - 30.0 * i});
  }
  const MultiUavStageNlp c(moving, paths);
  const double j = CompiledNlp(c.nlp()).objective(c.variables(paths).data());
  double rates = 0.0;
  for (std::size_t u = 0; u < 2; ++u) {
    double sum = moving.earlier_rate_sums_bps[u];
    for (int i = 0; i < fixed.n_waypoints; ++i) {
      UavConstants at = moving.uavs[u];
      at.user = moving.user_tracks[u][i];
      sum += rate_sum_bps(moving.scene, at, {paths[u][i]});
    }
    rates += sum / (moving.earlier_waypoints + moving.n_waypoints);
  }
  const MultiUavStageMetrics m = evaluate_multi_uav_stage(moving, paths);
  const double expected =
      // the rate term is the mean over the UAVs (MultiUavStage's objective)
      moving.eta * (m.crb_m2[0] + m.crb_m2[1]) -
      (1.0 - moving.eta) / (static_cast<double>(moving.uavs.size()) * k.bandwidth_hz) * rates;
  EXPECT_LT(relative(j, expected), 1e-12);
  EXPECT_LT(relative(m.objective, expected), 1e-12);
  // And it differs from the fixed users' objective (the track is used).
  EXPECT_GT(relative(j, CompiledNlp(a.nlp()).objective(a.variables(paths).data())), 1e-6);
}

TEST(MultiUavStage, ASharedUserReceivesTheSumOfBothUavsRates) {
  const ModelConstants k = default_constants();
  MultiUavStage stage = two_by_two(k);
  stage.uavs[1].user = stage.uavs[0].user;  // both serve user 0, each on its own channel
  stage.earlier_rate_sums_bps.clear();
  stage.earlier_waypoints = 0;
  const std::vector<std::vector<Vec2>> paths = straight_paths(stage);
  const MultiUavStageNlp problem(stage, paths);
  const double j = CompiledNlp(problem.nlp()).objective(problem.variables(paths).data());
  // What the user receives: UAV 1's mean rate plus UAV 2's, each from its own altitude.
  const double n = stage.n_waypoints;
  const double received = rate_sum_bps(k.scene(), stage.uavs[0], paths[0]) / n +
                          rate_sum_bps(k.scene(), stage.uavs[1], paths[1]) / n;
  const MultiUavStageMetrics m = evaluate_multi_uav_stage(stage, paths);
  EXPECT_LT(relative(m.rate_avg_bps[0] + m.rate_avg_bps[1], received), 1e-12);
  const double expected =
      // the rate term is the mean over the two UAVs: half of what the user receives
      stage.eta * (m.crb_m2[0] + m.crb_m2[1]) -
      (1.0 - stage.eta) / (2.0 * k.bandwidth_hz) * received;
  EXPECT_LT(relative(j, expected), 1e-12);
}

TEST(MultiUavStage, WorstCrbIsAnEpigraphVariable) {
  const ModelConstants k = default_constants();
  MultiUavStage stage = two_by_two(k);
  stage.target_objective = TargetObjective::worst;
  const std::vector<std::vector<Vec2>> paths = straight_paths(stage);
  const MultiUavStageNlp problem(stage, paths);
  ASSERT_TRUE(problem.worst_crb_block().has_value());
  EXPECT_EQ(problem.worst_crb_block()->name, "worst_crb");
  EXPECT_EQ(problem.nlp().n_variables(), 2 * 2 * stage.n_waypoints + 1);
  const CompiledNlp c(problem.nlp());
  // The start sets t to the largest CRB~: the epigraph rows are <= 0 there, one of them 0, and
  // J is the exact evaluation's.
  const std::vector<double> x = problem.variables(paths);
  const MultiUavStageMetrics m = evaluate_multi_uav_stage(stage, paths);
  EXPECT_EQ(problem.worst_crb_block()->of(x)[0], std::max(m.crb_m2[0], m.crb_m2[1]));
  EXPECT_LT(relative(c.objective(x.data()), m.objective), 1e-12);
  std::vector<double> g(static_cast<std::size_t>(c.m()));
  c.constraints(x.data(), g.data());
  const std::vector<std::string>& names = problem.nlp().constraint_names();
  int epigraph_rows = 0;
  double largest = -kInfinity;
  for (std::size_t i = 0; i < g.size(); ++i) {
    if (names[i].rfind("worst_crb_", 0) != 0) continue;
    ++epigraph_rows;
    EXPECT_LE(g[i], 1e-12 * m.crb_m2[0]) << names[i];
    largest = std::max(largest, g[i]);
  }
  EXPECT_EQ(epigraph_rows, 2);
  EXPECT_NEAR(largest, 0.0, 1e-12 * std::max(m.crb_m2[0], m.crb_m2[1]));
}

TEST(MultiUavStage, DerivativesPassTheCheckerWithEarlierStagesWorstCrbAndTracks) {
  const ModelConstants k = default_constants();
  MultiUavStage stage = two_by_two(k);
  stage.target_objective = TargetObjective::worst;
  stage.user_tracks.assign(2, {});
  for (int i = 0; i < stage.n_waypoints; ++i) {
    stage.user_tracks[0].push_back({1300.0 - 25.0 * i, 1200.0 - 10.0 * i});
    stage.user_tracks[1].push_back({200.0 + 15.0 * i, 1300.0});
  }
  const MultiUavStageNlp problem(stage, straight_paths(stage));
  const CompiledNlp c(problem.nlp());
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> lambda(static_cast<std::size_t>(c.m()));
  for (double& l : lambda) l = u(rng);
  std::vector<double> x = problem.nlp().x_start();
  for (double& v : x) v += 0.01 * u(rng);
  const std::vector<CheckReport> reports = check_nlp(c, x, lambda, 1.0, 1e-4);
  EXPECT_EQ(reports.size(), 6u);
  for (const CheckReport& r : reports) {
    EXPECT_TRUE(r.passed) << r.what << ": " << r.max_rel_error;
    EXPECT_GT(r.entries_checked, 0) << r.what;
  }
}

// Moving targets (issue 22): each hovering slot sees every target at its track's position. The
// NLP passes the checker; a track that stands at the estimate gives the still stage's CRB; one
// that moves gives the CRB of the moved positions, and the NLP's objective agrees with the
// evaluation.
TEST(MultiUavStage, MovingTargetTracksPassTheCheckerAndMoveTheCrb) {
  const ModelConstants k = default_constants();
  MultiUavStage stage = two_by_two(k);
  stage.n_waypoints = 12;  // 2 hovering slots
  const std::vector<std::vector<Vec2>> paths = straight_paths(stage);
  const std::size_t slots = hover_indices(stage.n_waypoints, k.mu).size();
  ASSERT_EQ(slots, 2u);
  MultiUavStage standing = stage;
  for (const Vec2& t : stage.target_estimates)
    standing.target_tracks.push_back(std::vector<Vec2>(slots, t));
  const std::vector<double> still = evaluate_multi_uav_stage(stage, paths).crb_m2;
  const std::vector<double> stood = evaluate_multi_uav_stage(standing, paths).crb_m2;
  ASSERT_EQ(still.size(), 2u);
  EXPECT_DOUBLE_EQ(stood[0], still[0]);
  EXPECT_DOUBLE_EQ(stood[1], still[1]);
  MultiUavStage moving = stage;
  moving.target_tracks = {{{1200.0, 700.0}, {1100.0, 760.0}}, {{400.0, 900.0}, {460.0, 980.0}}};
  const std::vector<double> moved = evaluate_multi_uav_stage(moving, paths).crb_m2;
  EXPECT_NE(moved[0], still[0]);
  // The evaluation by hand: the earlier FIM with the prior, then slot k against track[k].
  const std::vector<int> hovers = hover_indices(stage.n_waypoints, k.mu);
  Fim<double> f = with_design_prior(k.scene(), moving.earlier_fims[0]);
  for (std::size_t u = 0; u < 2; ++u)
    for (std::size_t slot = 0; slot < slots; ++slot)
      f += fim_of_hover_point(k.scene(), moving.uavs[u], paths[u][hovers[slot]][0],
                              paths[u][hovers[slot]][1], moving.target_tracks[0][slot][0],
                              moving.target_tracks[0][slot][1]);
  EXPECT_DOUBLE_EQ(moved[0], crb_of_fim(f));
  // The NLP: the checker passes and its objective at the paths is the evaluation's.
  const MultiUavStageNlp problem(moving, paths);
  const CompiledNlp c(problem.nlp());
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> lambda(static_cast<std::size_t>(c.m()));
  for (double& l : lambda) l = u(rng);
  std::vector<double> x = problem.nlp().x_start();
  for (double& v : x) v += 0.01 * u(rng);
  expect_checks_pass(c, x, lambda);
  MultiUavStage bad = moving;
  bad.target_tracks[1].pop_back();
  EXPECT_THROW(MultiUavStageNlp(bad, paths), std::invalid_argument);

  // Target 0's velocity estimated: its CRB~ is the posterior CRB of its state at the stage's end.
  MultiUavStage bayes = moving;
  MultiUavStage::TargetState state;
  state.estimated = true;
  state.earlier.p = {1e-6, 1e-6, 0.0};
  state.earlier.r = {0.25, 0.25, 0.0};
  state.slot_times_s = {120.0, 128.5};
  state.crb_time_s = 140.0;
  bayes.target_states = {state, MultiUavStage::TargetState{}};
  StateInformation<double> info = state.earlier;
  for (std::size_t u = 0; u < 2; ++u)
    for (std::size_t slot = 0; slot < slots; ++slot)
      add_hover(info,
                fim_of_hover_point(k.scene(), bayes.uavs[u], paths[u][hovers[slot]][0],
                                   paths[u][hovers[slot]][1], bayes.target_tracks[0][slot][0],
                                   bayes.target_tracks[0][slot][1]),
                state.slot_times_s[slot]);
  const std::vector<double> posterior = evaluate_multi_uav_stage(bayes, paths).crb_m2;
  EXPECT_DOUBLE_EQ(posterior[0], position_crb_at(info, 140.0));
  EXPECT_DOUBLE_EQ(posterior[1], moved[1]);  // target 1 keeps the position-only CRB~
  EXPECT_GT(posterior[0], 0.0);
  const MultiUavStageNlp bayes_problem(bayes, paths);
  const CompiledNlp cb(bayes_problem.nlp());
  std::vector<double> lb(static_cast<std::size_t>(cb.m()));
  for (double& l : lb) l = u(rng);
  expect_checks_pass(cb, x, lb);
  // The NLP's objective at the paths is the evaluation's (weighted, paper scaling, sum).
  const std::vector<double> x0 = bayes_problem.variables(paths);
  const double f0 = cb.objective(x0.data());
  const MultiUavStageMetrics m = evaluate_multi_uav_stage(bayes, paths);
  double rate = 0.0;
  for (double r : m.rate_avg_bps) rate += r / 2.0;
  EXPECT_NEAR(
      f0,
      bayes.eta * (posterior[0] + posterior[1]) - (1.0 - bayes.eta) * rate / k.scene().bandwidth_hz,
      1e-9 * std::abs(f0));
  MultiUavStage no_prior = bayes;
  no_prior.target_states[0].earlier.r = {0.0, 0.0, 0.0};
  EXPECT_THROW(MultiUavStageNlp(no_prior, paths), std::invalid_argument);

  // Robust (design.robust): two tracks per target, the information their mean.
  MultiUavStage robust = moving;
  robust.target_track_samples = 2;
  robust.target_tracks = {{{1200.0, 700.0}, {1100.0, 760.0}, {1250.0, 650.0}, {1150.0, 700.0}},
                          {{400.0, 900.0}, {460.0, 980.0}, {380.0, 950.0}, {420.0, 1000.0}}};
  Fim<double> mean = with_design_prior(k.scene(), robust.earlier_fims[0]);
  for (int sample = 0; sample < 2; ++sample)
    for (std::size_t uav = 0; uav < 2; ++uav)
      for (std::size_t slot = 0; slot < slots; ++slot)
        mean += scaled(fim_of_hover_point(k.scene(), robust.uavs[uav], paths[uav][hovers[slot]][0],
                                          paths[uav][hovers[slot]][1],
                                          robust.target_tracks[0][2 * sample + slot][0],
                                          robust.target_tracks[0][2 * sample + slot][1]),
                       0.5);
  EXPECT_DOUBLE_EQ(evaluate_multi_uav_stage(robust, paths).crb_m2[0], crb_of_fim(mean));
  const MultiUavStageNlp robust_problem(robust, paths);
  const CompiledNlp cr(robust_problem.nlp());
  std::vector<double> lr(static_cast<std::size_t>(cr.m()));
  for (double& l : lr) l = u(rng);
  for (const CheckReport& r : check_nlp(cr, x, lr, 1.0, 1e-4)) {
    EXPECT_TRUE(r.passed) << r.what << ": " << r.max_rel_error;
  }
  const double f_robust = cr.objective(robust_problem.variables(paths).data());
  const MultiUavStageMetrics mr = evaluate_multi_uav_stage(robust, paths);
  EXPECT_NEAR(f_robust,
              robust.eta * (mr.crb_m2[0] + mr.crb_m2[1]) -
                  (1.0 - robust.eta) * 0.5 * (mr.rate_avg_bps[0] + mr.rate_avg_bps[1]) /
                      k.scene().bandwidth_hz,
              1e-9 * std::abs(f_robust));

  // The expected CRB (design.robust_criterion = expected-crb): each sample its own earlier FIM
  // (here 0.5 and 1.5 times the robust stage's, so their mean is its), the CRB~ the mean of the
  // samples' CRB~s, which by Jensen (tr F^-1 is convex) is at least the CRB~ of their mean
  // information, the robust stage's.
  MultiUavStage expected = robust;
  expected.robust_criterion = RobustCriterion::expected_crb;
  for (const Fim<double>& e : robust.earlier_fims)
    expected.earlier_sample_fims.push_back({scaled(e, 0.5), scaled(e, 1.5)});
  const MultiUavStageMetrics me = evaluate_multi_uav_stage(expected, paths);
  for (std::size_t j = 0; j < 2; ++j) {
    double sum = 0.0;
    for (int sample = 0; sample < 2; ++sample) {
      Fim<double> f = with_design_prior(k.scene(), expected.earlier_sample_fims[j][sample]);
      for (std::size_t uav = 0; uav < 2; ++uav)
        for (std::size_t slot = 0; slot < slots; ++slot)
          f += fim_of_hover_point(k.scene(), expected.uavs[uav], paths[uav][hovers[slot]][0],
                                  paths[uav][hovers[slot]][1],
                                  expected.target_tracks[j][2 * sample + slot][0],
                                  expected.target_tracks[j][2 * sample + slot][1]);
      sum += crb_of_fim(f);
    }
    EXPECT_NEAR(me.crb_m2[j], sum / 2.0, 1e-14 * sum) << j;
    EXPECT_GT(me.crb_m2[j], mr.crb_m2[j] * (1.0 + 1e-9)) << j;  // strictly: the samples differ
  }
  const MultiUavStageNlp expected_problem(expected, paths);
  EXPECT_NE(multi_uav_shape_key(expected), multi_uav_shape_key(robust));
  const CompiledNlp ce(expected_problem.nlp());
  std::vector<double> le(static_cast<std::size_t>(ce.m()));
  for (double& l : le) l = u(rng);
  expect_checks_pass(ce, x, le);
  const double f_expected = ce.objective(expected_problem.variables(paths).data());
  EXPECT_NEAR(f_expected,
              expected.eta * (me.crb_m2[0] + me.crb_m2[1]) -
                  (1.0 - expected.eta) * 0.5 * (me.rate_avg_bps[0] + me.rate_avg_bps[1]) /
                      k.scene().bandwidth_hz,
              1e-9 * std::abs(f_expected));
  MultiUavStage short_samples = expected;
  short_samples.earlier_sample_fims[1].pop_back();
  EXPECT_THROW(MultiUavStageNlp(short_samples, paths), std::invalid_argument);
  EXPECT_THROW(evaluate_multi_uav_stage(short_samples, paths), std::invalid_argument);
  MultiUavStage with_state = expected;
  with_state.target_states = bayes.target_states;
  EXPECT_THROW(MultiUavStageNlp(with_state, paths), std::invalid_argument);

  robust.target_tracks[0].pop_back();
  EXPECT_THROW(MultiUavStageNlp(robust, paths), std::invalid_argument);
}

// A stage shorter than mu has no hovering slot: a state target's CRB~ is then its earlier
// information's (the last stage of a mission can be that short).
TEST(MultiUavStage, AStateTargetWithoutHoveringSlotsKeepsItsEarlierInformation) {
  const ModelConstants k = default_constants();
  MultiUavStage stage = two_by_two(k);
  stage.n_waypoints = 3;
  ASSERT_TRUE(hover_indices(stage.n_waypoints, k.mu).empty());
  stage.target_tracks = {{}, {}};
  MultiUavStage::TargetState state;
  state.estimated = true;
  state.earlier.p = {2e-4, 3e-4, 1e-5};
  state.earlier.q = {1e-3, 2e-3, 0.0};
  state.earlier.r = {0.3, 0.4, 0.01};
  state.crb_time_s = 50.0;
  stage.target_states = {state, MultiUavStage::TargetState{}};
  const std::vector<std::vector<Vec2>> paths = straight_paths(stage);
  EXPECT_DOUBLE_EQ(evaluate_multi_uav_stage(stage, paths).crb_m2[0],
                   position_crb_at(state.earlier, 50.0));
  const MultiUavStageNlp problem(stage, paths);
  const CompiledNlp c(problem.nlp());
  const double f = c.objective(problem.variables(paths).data());
  EXPECT_TRUE(std::isfinite(f));

  // The expected CRB there: the mean over the samples of each one's earlier CRB~ (a mission's
  // last, short stage with design.robust_criterion = expected-crb).
  MultiUavStage expected = two_by_two(k);
  expected.n_waypoints = 3;
  expected.target_track_samples = 2;
  expected.target_tracks = {{}, {}};
  expected.robust_criterion = RobustCriterion::expected_crb;
  const Fim<double> one{2e-4, 3e-4, 1e-5, 2e-4 * 3e-4 - 1e-10};
  const Fim<double> two{5e-4, 1e-4, -2e-5, 5e-4 * 1e-4 - 4e-10};
  expected.earlier_sample_fims = {{one, two}, {two, two}};
  const MultiUavStageMetrics m = evaluate_multi_uav_stage(expected, paths);
  const double crb_one = crb_of_fim(with_design_prior(k.scene(), one));
  const double crb_two = crb_of_fim(with_design_prior(k.scene(), two));
  EXPECT_NEAR(m.crb_m2[0], 0.5 * (crb_one + crb_two), 1e-14 * crb_one);
  EXPECT_NEAR(m.crb_m2[1], crb_two, 1e-14 * crb_two);
  const MultiUavStageNlp expected_problem(expected, paths);
  const CompiledNlp ce(expected_problem.nlp());
  EXPECT_NEAR(ce.objective(expected_problem.variables(paths).data()),
              expected.eta * (m.crb_m2[0] + m.crb_m2[1]) -
                  (1.0 - expected.eta) * 0.5 * (m.rate_avg_bps[0] + m.rate_avg_bps[1]) /
                      k.scene().bandwidth_hz,
              1e-9 * std::abs(m.objective));
}

TEST(MultiUavStage, BadEarlierDataTracksAndObjectiveAreNamedErrors) {
  const ModelConstants k = default_constants();
  const MultiUavStage good = two_by_two(k);
  const std::vector<std::vector<Vec2>> paths = straight_paths(good);
  const auto expect_error = [&](MultiUavStage s, const std::string& needle) {
    try {
      MultiUavStageNlp bad(s, paths);
      ADD_FAILURE() << "no error for " << needle;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  MultiUavStage s = good;
  s.earlier_fims.pop_back();
  expect_error(
      s,
      "earlier_fims has 1 entries, expected none (no earlier information) or one per target (2)");
  s = good;
  s.earlier_rate_sums_bps = {1.0, 2.0, 3.0};
  expect_error(s, "earlier_rate_sums_bps has 3 entries");
  s = good;
  s.earlier_rate_sums_bps[1] = -1.0;
  expect_error(s, "earlier_rate_sums_bps[1] = -1: expected >= 0");
  s = good;
  s.earlier_waypoints = -2;
  expect_error(s, "earlier_waypoints = -2: expected >= 0");
  s = good;
  s.user_tracks = {std::vector<Vec2>(8), std::vector<Vec2>(7)};
  expect_error(s, "user_tracks[1] has 7 positions, expected n_waypoints = 8");
  s = good;
  s.user_tracks = {std::vector<Vec2>(8)};
  expect_error(s, "user_tracks has 1 entries");
  s = good;
  s.eta = 1.5;
  expect_error(s, "eta = 1.5: expected in [0, 1]");
  s = good;
  s.energy_budgets_j[0] = 0.0;
  expect_error(s, "energy_budgets_j[0] = 0: expected > 0");
  s = good;
  s.vstr_mps = {20.0};
  expect_error(s, "vstr_mps has 1 entries");
  s = good;
  s.target_estimates.clear();
  s.earlier_fims.clear();
  expect_error(s, "target_estimates is empty");
}

TEST(MultiUavStage, FirstStageOfAScenario) {
  // The single-UAV keys: one UAV from the base with all its energy, at the guess.
  const Scenario sc = default_scenario();
  const MultiUavStage one = first_fleet_stage(sc);
  ASSERT_EQ(one.uavs.size(), 1u);
  EXPECT_EQ(one.starts[0], sc.uav.base);
  EXPECT_EQ(one.energy_budgets_j[0], sc.uav.energy_j);
  EXPECT_EQ(one.target_estimates, std::vector<Vec2>{sc.scene.target_guess});
  EXPECT_EQ(one.n_waypoints, sc.design.n_stage);
  EXPECT_EQ(one.eta, sc.design.eta);
  EXPECT_EQ(one.vstr_mps, std::vector<double>{sc.uav.vstr_mps});
  EXPECT_TRUE(one.user_tracks.empty());
  EXPECT_EQ(one.uavs[0].user, ModelConstants::from(sc).user);
  // A fleet with a moving user: tracks at the waypoints' times.
  Scenario f = sc;
  FleetUavParams a, b;
  static_cast<UavParams&>(a) = sc.uav;
  static_cast<UavParams&>(b) = sc.uav;
  a.user = 0, b.user = 1, b.base = {1400.0, 100.0};
  f.fleet.uavs = {a, b};
  f.fleet.users = {UserParams{{1300.0, 1200.0}, {0.0, 0.0}},
                   UserParams{{200.0, 1300.0}, {2.0, -1.0}}};
  f.fleet.targets = {TargetParams{{200.0, 1300.0}, {1200.0, 700.0}}};
  f.design.min_separation_m = 80.0;
  const MultiUavStage two = first_fleet_stage(f);
  ASSERT_EQ(two.user_tracks.size(), 2u);
  EXPECT_EQ(two.starts[1], (Vec2{1400.0, 100.0}));
  EXPECT_EQ(two.min_separation_m, 80.0);
  EXPECT_EQ(two.user_tracks[0].front(), (Vec2{1300.0, 1200.0}));  // a fixed user stands
  // Waypoint 6 is at 6 Tf + 1 Th (a hover after waypoint 5) = 10 s.
  EXPECT_EQ(two.user_tracks[1][5], (Vec2{200.0 + 2.0 * 10.0, 1300.0 - 10.0}));
  EXPECT_NO_THROW(MultiUavStageNlp(
      two, std::vector<std::vector<Vec2>>(2, std::vector<Vec2>(two.n_waypoints, {750.0, 750.0}))));
}
}  // namespace
}  // namespace isac

// ---- Every objective and scaling (issue 19: one stage model for U >= 1)

namespace isac {
namespace {

struct ObjectiveCase {
  DesignObjective objective;
  ObjectiveScaling scaling;
};

std::vector<ObjectiveCase> every_objective() {
  return {{DesignObjective::weighted, ObjectiveScaling::paper},
          {DesignObjective::weighted, ObjectiveScaling::reference},
          {DesignObjective::weighted, ObjectiveScaling::log},
          {DesignObjective::rate_floor, ObjectiveScaling::paper},
          {DesignObjective::crb_cap, ObjectiveScaling::paper},
          {DesignObjective::rate_floor, ObjectiveScaling::log},
          {DesignObjective::crb_cap, ObjectiveScaling::reference}};
}

// The single-UAV stage of `c` after a flown first stage, with a floor and cap that bind.
MultiUavStage later_stage_with(const ModelConstants& k, const ObjectiveCase& c) {
  MultiUavStage s = later_stage(k, 25, 20);
  s.objective = c.objective;
  s.scaling = c.scaling;
  s.rate_floor_bps = 7.5e6;
  s.crb_cap_m2 = 0.05;
  return s;
}

TEST(MultiUavStage, OneUavTakesEveryObjectiveAndScaling) {
  // The stage model at U = T = 1 covers every objective and scaling: the floor's or cap's
  // violation is 1 - R / R_min or C / C_max - 1, and the NLP's objective at the path is the
  // exact J.
  const ModelConstants k = default_constants();
  for (const ObjectiveCase& c : every_objective()) {
    SCOPED_TRACE(fmt::format("{} / {}", c.objective, c.scaling));
    const MultiUavStage setup = later_stage_with(k, c);
    const std::vector<Vec2> path = test::straight_path(setup);
    const MultiUavStage stage = setup;
    EXPECT_EQ(stage.objective, c.objective);
    EXPECT_EQ(stage.scaling, c.scaling);
    const MultiUavStageNlp multi(stage, {path});
    const MultiUavStageMetrics mm = evaluate_multi_uav_stage(stage, {path});
    const double violation =
        c.objective == DesignObjective::rate_floor ? 1.0 - mm.rate_mean_bps / stage.rate_floor_bps
        : c.objective == DesignObjective::crb_cap  ? mm.sensing_m2 / stage.crb_cap_m2 - 1.0
                                                   : 0.0;
    EXPECT_NEAR(mm.constraint_violation, violation, 1e-12);
    EXPECT_EQ(mm.constraint_met, violation <= kFeasibilityTolerance);
    EXPECT_EQ(mm.sensing_m2, mm.crb_m2[0]);
    EXPECT_EQ(mm.rate_mean_bps, mm.rate_avg_bps[0]);
    const CompiledNlp nlp(multi.nlp());
    EXPECT_LT(relative(nlp.objective(multi.variables({path}, stage).data()), mm.objective), 1e-12);
  }
}

TEST(MultiUavStage, FleetObjectivesAreTheMeanRateAndTheSumOrWorstCrb) {
  // Two UAVs, two targets: R is the mean of the UAVs' rates, C the sum or the largest CRB~;
  // the floor binds R, the cap C (every target's CRB~ for "worst"), as docs/MULTI_UAV.md says.
  const ModelConstants k = default_constants();
  for (const TargetObjective target_objective : {TargetObjective::sum, TargetObjective::worst}) {
    MultiUavStage stage = two_by_two(k);
    stage.target_objective = target_objective;
    const std::vector<std::vector<Vec2>> paths = straight_paths(stage);
    const MultiUavStageMetrics plain = evaluate_multi_uav_stage(stage, paths);
    const double c = target_objective == TargetObjective::worst
                         ? std::max(plain.crb_m2[0], plain.crb_m2[1])
                         : plain.crb_m2[0] + plain.crb_m2[1];
    const double r = (plain.rate_avg_bps[0] + plain.rate_avg_bps[1]) / 2.0;
    EXPECT_DOUBLE_EQ(plain.sensing_m2, c);
    EXPECT_DOUBLE_EQ(plain.rate_mean_bps, r);
    EXPECT_DOUBLE_EQ(plain.objective, 0.6 * c - 0.4 * r / k.bandwidth_hz);
    MultiUavStage log = stage;
    log.scaling = ObjectiveScaling::log;
    EXPECT_DOUBLE_EQ(evaluate_multi_uav_stage(log, paths).objective,
                     0.6 * std::log(c) - 0.4 * std::log(r));
    MultiUavStage floor = stage;
    floor.objective = DesignObjective::rate_floor;
    floor.rate_floor_bps = 2.0 * r;
    const MultiUavStageMetrics missed = evaluate_multi_uav_stage(floor, paths);
    EXPECT_DOUBLE_EQ(missed.objective, c);
    EXPECT_NEAR(missed.constraint_violation, 0.5, 1e-12);
    EXPECT_FALSE(missed.constraint_met);
    EXPECT_FALSE(missed.feasible);
    // A floor of 0 asks nothing: met, not infeasible (a newcomer's try found 1 - R / 0 = -inf
    // turned into an infinite violation).
    floor.rate_floor_bps = 0.0;
    EXPECT_TRUE(evaluate_multi_uav_stage(floor, paths).constraint_met);
    EXPECT_TRUE(evaluate_multi_uav_stage(floor, paths).feasible);
    MultiUavStage cap = stage;
    cap.objective = DesignObjective::crb_cap;
    cap.crb_cap_m2 = 2.0 * c;
    const MultiUavStageMetrics met = evaluate_multi_uav_stage(cap, paths);
    EXPECT_DOUBLE_EQ(met.objective, -r * 2.0 / (2.0 * k.bandwidth_hz));
    EXPECT_NEAR(met.constraint_violation, -0.5, 1e-12);
    EXPECT_TRUE(met.constraint_met);
    // The reference scaling's refs are the straight start paths' C and R: J = 0 there when
    // the stage's paths are those (up to rounding), since eta C / C - (1 - eta) R / R + ... is
    // eta - (1 - eta) at the refs themselves.
    MultiUavStage reference = stage;
    reference.scaling = ObjectiveScaling::reference;
    const std::vector<std::vector<Vec2>> straight = fleet_start_paths(stage, "straight").paths;
    EXPECT_NEAR(evaluate_multi_uav_stage(reference, straight).objective, 0.6 - 0.4, 1e-12);
  }
}

TEST(MultiUavStage, DerivativesPassTheCheckerForEveryObjectiveAndScaling) {
  const ModelConstants k = default_constants();
  for (const TargetObjective target_objective : {TargetObjective::sum, TargetObjective::worst}) {
    for (const ObjectiveCase& c : every_objective()) {
      SCOPED_TRACE(fmt::format("{} {} / {}", target_objective, c.objective, c.scaling));
      MultiUavStage stage = two_by_two(k);
      stage.target_objective = target_objective;
      stage.objective = c.objective;
      stage.scaling = c.scaling;
      stage.rate_floor_bps = 7.5e6;
      stage.crb_cap_m2 = 0.5;
      const MultiUavStageNlp problem(stage, straight_paths(stage));
      const CompiledNlp compiled(problem.nlp());
      std::mt19937_64 rng(23);
      std::uniform_real_distribution<double> u(-1.0, 1.0);
      std::vector<double> lambda(static_cast<std::size_t>(compiled.m()));
      for (double& l : lambda) l = u(rng);
      std::vector<double> x = problem.nlp().x_start();
      for (double& v : x) v += 0.01 * u(rng);
      for (const CheckReport& r : check_nlp(compiled, x, lambda, 1.0, 1e-4)) {
        EXPECT_TRUE(r.passed) << r.what << ": " << r.max_rel_error;
      }
      // The floor or cap is one row (per target for a "worst" cap), named.
      int bound_rows = 0;
      for (const std::string& name : problem.nlp().constraint_names())
        bound_rows += name.starts_with("rate_floor") || name.starts_with("crb_cap");
      const int expected = c.objective == DesignObjective::weighted     ? 0
                           : c.objective == DesignObjective::rate_floor ? 1
                           : target_objective == TargetObjective::worst ? 2
                                                                        : 1;
      EXPECT_EQ(bound_rows, expected);
    }
  }
}

TEST(MultiUavStage, ObjectiveAndScalingAreValidatedAndInTheShape) {
  const ModelConstants k = default_constants();
  MultiUavStage stage = two_by_two(k);
  const std::string base = multi_uav_shape_key(stage);
  MultiUavStage reference = stage;
  reference.scaling = ObjectiveScaling::reference;  // other weights, the same graph
  EXPECT_EQ(multi_uav_shape_key(reference), base);
  MultiUavStage log = stage;
  log.scaling = ObjectiveScaling::log;
  EXPECT_NE(multi_uav_shape_key(log), base);
  MultiUavStage floor = stage;
  floor.objective = DesignObjective::rate_floor;
  EXPECT_NE(multi_uav_shape_key(floor), base);
  const auto error = [&](MultiUavStage s) -> std::string {
    try {
      check_multi_uav_stage(s);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  MultiUavStage bad = stage;
  bad.crb_cap_m2 = 0.0;
  EXPECT_NE(error(bad).find("crb_cap_m2 = 0"), std::string::npos) << error(bad);
  bad = stage;
  bad.rate_floor_bps = -1.0;
  EXPECT_NE(error(bad).find("rate_floor_bps = -1"), std::string::npos) << error(bad);
  bad = stage;
  bad.initial_paths = {{}};
  EXPECT_NE(error(bad).find("initial_paths has 1 entries"), std::string::npos) << error(bad);
}

}  // namespace
}  // namespace isac
