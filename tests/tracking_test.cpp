// The tracker of a moving target (estimation/tracking.hpp): a still target is today's MLE bit for
// bit; its estimates against an independent brute-force likelihood on a dense grid (issue 22
// item 6); its information against a finite-difference Gaussian FIM; its efficiency against the
// CRB over a Monte Carlo.
#include "isac/estimation/tracking.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "fixtures.hpp"
#include "isac/design/design_cache.hpp"
#include "isac/design/stage_design.hpp"
#include "isac/estimation/measurements.hpp"
#include "isac/estimation/mission.hpp"
#include "isac/estimation/mle.hpp"
#include "isac/problems/model/fleet.hpp"
#include "isac/problems/model/fleet_stage.hpp"
#include "isac/problems/model/isac_model.hpp"
#include "isac/problems/model/moving_target.hpp"
#include "isac/problems/model/target_design.hpp"
#include "isac/problems/scenario/scenario.hpp"
#include "isac/problems/scenario/scenario_io.hpp"

namespace isac {
namespace {

constexpr double kAltitudeSq = 200.0 * 200.0;

// The default scene with the range noise `noise_factor` times larger in standard deviation (so
// that a brute-force grid of a few metres resolves the likelihood).
SceneConstants noisy_scene(double noise_factor) {
  SceneConstants s = SceneConstants::from(default_scenario());
  s.range_noise_coeff *= noise_factor * noise_factor;
  s.gamma /= noise_factor * noise_factor;
  return s;
}

ModelConstants constants_of(const SceneConstants& s) {
  UavConstants u;
  u.altitude_sq = kAltitudeSq;
  return ModelConstants(s, u);
}

using test::circle;
using Hovers = test::TimedPoints;

std::vector<UavMeasurements> one_uav(const std::vector<RangeMeasurement>& ms) {
  return {{kAltitudeSq, ms}};
}

// The cost of tracking.hpp's top, written out from its formula alone (no code shared with the
// tracker): the weighted range residuals at the target's position at each measurement's time,
// sigma at the measured range, plus the prior's quadratic terms.
double independent_cost(const SceneConstants& s, const std::vector<RangeMeasurement>& ms,
                        const TargetPrior& prior, double px, double py, double vx, double vy) {
  double c = 0.0;
  for (const RangeMeasurement& m : ms) {
    const double tx = px + vx * m.time_s, ty = py + vy * m.time_s;
    const double d = std::sqrt(kAltitudeSq + (m.hover_point[0] - tx) * (m.hover_point[0] - tx) +
                               (m.hover_point[1] - ty) * (m.hover_point[1] - ty));
    const double sigma = std::sqrt(s.range_noise_coeff) * m.range_m * m.range_m;
    c += (m.range_m - d) * (m.range_m - d) / (sigma * sigma);
  }
  if (prior.position_std_m > 0.0) {
    const double ex = px - prior.position_m[0], ey = py - prior.position_m[1];
    c += (ex * ex + ey * ey) / (prior.position_std_m * prior.position_std_m);
  }
  if (prior.velocity_std_mps > 0.0) {
    const double ex = vx - prior.velocity_mps[0], ey = vy - prior.velocity_mps[1];
    c += (ex * ex + ey * ey) / (prior.velocity_std_mps * prior.velocity_std_mps);
  }
  return c;
}

TEST(Tracking, AStillTargetIsTodaysMleBitForBit) {
  const SceneConstants s = SceneConstants::from(default_scenario());
  const ModelConstants k = constants_of(s);
  const Hovers h = circle({500.0, 900.0}, 350.0, 9, 12.0);
  std::mt19937_64 rng(7);
  const std::vector<RangeMeasurement> ms =
      measure_ranges(k, h.points, h.times, TargetMotion{{420.0, 1010.0}, {0.0, 0.0}}, rng);
  const AreaParams area{s.lx, s.ly};
  const MleResult mle = estimate_target_fused(s, one_uav(ms), area);
  TargetPrior still;
  still.position_m = {1200.0, 700.0};  // a guess, unused without a position std
  const TrackEstimate track = estimate_track(s, one_uav(ms), still, area);
  EXPECT_EQ(track.position_m, mle.estimate);
  EXPECT_EQ(track.grid_position_m, mle.grid_estimate);
  EXPECT_EQ(track.cost, mle.cost);
  EXPECT_EQ(track.velocity_mps, (Vec2{0.0, 0.0}));
  EXPECT_EQ(track.position_at(1e3), mle.estimate);
  // The times of a still target's ranges change nothing: the same draws as without them.
  std::mt19937_64 rng2(7);
  const std::vector<RangeMeasurement> untimed = measure_ranges(k, h.points, {420.0, 1010.0}, rng2);
  ASSERT_EQ(untimed.size(), ms.size());
  for (std::size_t i = 0; i < ms.size(); ++i) EXPECT_EQ(untimed[i].range_m, ms[i].range_m);
}

TEST(Tracking, AMovingTargetIsWhereItsTrackPutsItWhenMeasured) {
  const SceneConstants s = SceneConstants::from(default_scenario());
  const ModelConstants k = constants_of(s);
  const Hovers h = circle({500.0, 900.0}, 350.0, 5, 20.0);
  const TargetMotion target{{420.0, 1010.0}, {3.0, -2.0}};
  std::mt19937_64 rng(1);
  const std::vector<RangeMeasurement> ms = measure_ranges(k, h.points, h.times, target, rng);
  for (std::size_t i = 0; i < ms.size(); ++i) {
    const Vec2 at{420.0 + 3.0 * h.times[i], 1010.0 - 2.0 * h.times[i]};
    const double d = slant_range(k, h.points[i][0], h.points[i][1], at[0], at[1]);
    EXPECT_NEAR(ms[i].range_m, d, 6.0 * ms[i].sigma_m);
    EXPECT_EQ(ms[i].time_s, h.times[i]);
  }
  EXPECT_THROW(measure_ranges(k, h.points, {1.0}, target, rng), std::invalid_argument);
}

// A known velocity: the estimate is where the independent cost is least among a fine grid
// about it, and it recovers the truth within a few CRB standard deviations.
TEST(Tracking, AKnownVelocityIsTrackedAtTheLikelihoodsMinimum) {
  const SceneConstants s = noisy_scene(100.0);
  const ModelConstants k = constants_of(s);
  const Hovers h = circle({600.0, 600.0}, 300.0, 10, 15.0);
  const TargetMotion target{{550.0, 640.0}, {2.5, 1.0}};
  std::mt19937_64 rng(3);
  const std::vector<RangeMeasurement> ms = measure_ranges(k, h.points, h.times, target, rng);
  TargetPrior prior;
  prior.velocity_mps = target.velocity_mps;
  const TrackEstimate e = estimate_track(s, one_uav(ms), prior, {1500.0, 1500.0});
  EXPECT_TRUE(e.converged);
  const double at_estimate =
      independent_cost(s, ms, prior, e.position_m[0], e.position_m[1], 2.5, 1.0);
  EXPECT_NEAR(e.cost, at_estimate, 1e-9 * at_estimate);
  for (int i = -10; i <= 10; ++i)
    for (int j = -10; j <= 10; ++j) {
      if (i == 0 && j == 0) continue;
      EXPECT_GE(independent_cost(s, ms, prior, e.position_m[0] + 0.05 * i,
                                 e.position_m[1] + 0.05 * j, 2.5, 1.0),
                at_estimate * (1.0 - 1e-12))
          << i << ", " << j;
    }
  std::vector<TimedHover> th;
  for (std::size_t i = 0; i < h.points.size(); ++i)
    th.push_back({h.points[i], h.times[i], kAltitudeSq});
  const double crb = position_crb_m2(track_information(s, th, target), false, 0.0);
  EXPECT_LT(std::pow(e.position_m[0] - 550.0, 2) + std::pow(e.position_m[1] - 640.0, 2),
            25.0 * crb);
}

// Issue 22 item 6: the estimated state against a dense brute-force grid of the independent cost
// over the whole (small) area and the velocity prior's +-3 sigma box. The tracker's cost is at
// most the grid's least (it refines continuously from a grid of its own), its estimate lies in
// the brute-force minimum's cell neighbourhood, and no point of a fine grid about it is lower.
TEST(Tracking, AnEstimatedVelocityMatchesABruteForceLikelihoodGrid) {
  const SceneConstants s = noisy_scene(300.0);
  const ModelConstants k = constants_of(s);
  const AreaParams area{400.0, 400.0};
  struct Case {
    TargetMotion truth;
    std::uint64_t seed;
  };
  const std::vector<Case> cases = {{{{180.0, 220.0}, {1.5, -0.8}}, 1},
                                   {{{90.0, 300.0}, {-0.5, 1.2}}, 2},
                                   {{{260.0, 140.0}, {0.8, 0.4}}, 3}};
  for (const Case& c : cases) {
    const Hovers h = circle({200.0, 200.0}, 260.0, 12, 8.0);
    std::mt19937_64 rng(c.seed);
    const std::vector<RangeMeasurement> ms = measure_ranges(k, h.points, h.times, c.truth, rng);
    TargetPrior prior;
    prior.position_m = {200.0, 200.0};
    prior.position_std_m = 300.0;
    prior.velocity_mps = {0.5, 0.0};
    prior.velocity_std_mps = 1.0;
    const TrackEstimate e = estimate_track(s, one_uav(ms), prior, area);
    const double tracked = independent_cost(s, ms, prior, e.position_m[0], e.position_m[1],
                                            e.velocity_mps[0], e.velocity_mps[1]);
    EXPECT_NEAR(e.cost, tracked, 1e-9 * tracked);
    // The brute force: p0 on a 5 m grid of the area, v on a 0.25 m/s grid of +-3 sigma.
    double best = std::numeric_limits<double>::infinity();
    double bp[4] = {0, 0, 0, 0};
    for (int a = 0; a <= 24; ++a)
      for (int b = 0; b <= 24; ++b) {
        const double vx = -2.5 + 0.25 * a, vy = -3.0 + 0.25 * b;
        for (int i = 0; i <= 80; ++i)
          for (int j = 0; j <= 80; ++j) {
            const double cost = independent_cost(s, ms, prior, 5.0 * i, 5.0 * j, vx, vy);
            if (cost < best) best = cost, bp[0] = 5.0 * i, bp[1] = 5.0 * j, bp[2] = vx, bp[3] = vy;
          }
      }
    SCOPED_TRACE(::testing::Message()
                 << "seed " << c.seed << ": brute force (" << bp[0] << ", " << bp[1] << ", "
                 << bp[2] << ", " << bp[3] << ") cost " << best << "; tracker (" << e.position_m[0]
                 << ", " << e.position_m[1] << ", " << e.velocity_mps[0] << ", "
                 << e.velocity_mps[1] << ") cost " << tracked);
    EXPECT_LE(tracked, best * (1.0 + 1e-12));
    // The position of the minimum's neighbourhood moves v t along the valley: 2 cells of
    // velocity times the mean time (52 s) plus 2 cells of position.
    EXPECT_LT(std::hypot(e.position_m[0] - bp[0], e.position_m[1] - bp[1]), 10.0 + 0.5 * 52.0);
    EXPECT_LT(std::hypot(e.velocity_mps[0] - bp[2], e.velocity_mps[1] - bp[3]), 0.5);
    // Locally least: a fine grid (0.2 m, 0.005 m/s) about the estimate.
    for (int i = -2; i <= 2; ++i)
      for (int j = -2; j <= 2; ++j)
        for (int a = -2; a <= 2; ++a)
          for (int b = -2; b <= 2; ++b) {
            if (i == 0 && j == 0 && a == 0 && b == 0) continue;
            const double px = e.position_m[0] + 0.2 * i, py = e.position_m[1] + 0.2 * j;
            if (px < 0.0 || py < 0.0 || px > area.lx_m || py > area.ly_m) continue;
            EXPECT_GE(independent_cost(s, ms, prior, px, py, e.velocity_mps[0] + 0.005 * a,
                                       e.velocity_mps[1] + 0.005 * b),
                      tracked * (1.0 - 1e-12));
          }
  }
}

// The information against the Gaussian FIM of the range model, by finite differences of the
// mean range d_k(theta) (MODEL.md: mu = d, sigma^2 = coeff d^4, so FIM = sum (1/sigma^2 +
// 8 / d^2) grad d grad d^T).
TEST(Tracking, InformationIsTheGaussianFimOfTheMovingState) {
  const SceneConstants s = noisy_scene(1.0);
  const Hovers h = circle({700.0, 800.0}, 320.0, 7, 11.0);
  const TargetMotion target{{650.0, 760.0}, {-1.2, 2.1}};
  std::vector<TimedHover> th;
  for (std::size_t i = 0; i < h.points.size(); ++i)
    th.push_back({h.points[i], h.times[i], kAltitudeSq});
  const Eigen::Matrix4d f = track_information(s, th, target);
  Eigen::Matrix4d expected = Eigen::Matrix4d::Zero();
  for (const TimedHover& hv : th) {
    auto range = [&](const Eigen::Vector4d& x) {
      const double tx = x[0] + x[2] * hv.time_s, ty = x[1] + x[3] * hv.time_s;
      return std::sqrt(kAltitudeSq + std::pow(hv.point[0] - tx, 2) + std::pow(hv.point[1] - ty, 2));
    };
    const Eigen::Vector4d x0(650.0, 760.0, -1.2, 2.1);
    Eigen::Vector4d grad;
    for (int i = 0; i < 4; ++i) {
      Eigen::Vector4d e = Eigen::Vector4d::Zero();
      e[i] = 1e-4;
      grad[i] = (range(x0 + e) - range(x0 - e)) / 2e-4;
    }
    const double d = range(x0);
    const double w = 1.0 / (s.range_noise_coeff * std::pow(d, 4)) + 8.0 / (d * d);
    expected += w * grad * grad.transpose();
  }
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      EXPECT_NEAR(f(i, j), expected(i, j),
                  1e-6 * std::abs(expected(i, i) * expected(j, j)) /
                      std::sqrt(std::abs(expected(i, i) * expected(j, j))))
          << i << ", " << j;
  // A still state (v known) is the position block: reported_crb of the 2 x 2 FIM.
  std::vector<Vec2> moved;
  for (const TimedHover& hv : th)
    moved.push_back({hv.point[0] + 1.2 * hv.time_s, hv.point[1] - 2.1 * hv.time_s});
  UavConstants u;
  u.altitude_sq = kAltitudeSq;
  EXPECT_DOUBLE_EQ(position_crb_m2(f, false, 50.0),
                   reported_crb(fim_of_points(s, u, moved, target.position)));
  // Fewer points than the state has parameters: singular without a prior, finite with one.
  const std::vector<TimedHover> three(th.begin(), th.begin() + 3);
  const Eigen::Matrix4d f3 = track_information(s, three, target);
  EXPECT_TRUE(std::isinf(position_crb_m2(f3, true, 0.0)));
  TargetPrior prior;
  prior.velocity_std_mps = 1.0;
  EXPECT_TRUE(std::isfinite(position_crb_m2(f3 + prior_information(prior), true, 0.0)));
}

// The design's posterior CRB (problems/model/moving_target.hpp, a Schur complement in 2 x 2
// blocks, for numbers and expressions) against the tracker's (a pivoted 4 x 4 LDL^T solve).
TEST(Tracking, TheDesignsPosteriorCrbIsTheTrackersAtEveryTime) {
  const SceneConstants s = noisy_scene(1.0);
  const Hovers h = circle({700.0, 800.0}, 320.0, 7, 11.0);
  const TargetMotion target{{650.0, 760.0}, {-1.2, 2.1}};
  TargetPrior prior;
  prior.position_std_m = 200.0;
  prior.velocity_std_mps = 2.0;
  std::vector<TimedHover> th;
  StateInformation<double> blocks;
  blocks.p = {1.0 / (200.0 * 200.0), 1.0 / (200.0 * 200.0), 0.0};
  blocks.r = {0.25, 0.25, 0.0};
  UavConstants u;
  u.altitude_sq = kAltitudeSq;
  for (std::size_t i = 0; i < h.points.size(); ++i) {
    th.push_back({h.points[i], h.times[i], kAltitudeSq});
    const Vec2 at = target.at(h.times[i]);
    add_hover(blocks, fim_of_hover_point(s, u, h.points[i][0], h.points[i][1], at[0], at[1]),
              h.times[i]);
  }
  const Eigen::Matrix4d j = track_information(s, th, target) + prior_information(prior);
  for (double t : {0.0, 20.0, 77.0, 300.0}) {
    const double eigen = position_crb_m2(j, true, t);
    EXPECT_NEAR(position_crb_at(blocks, t), eigen, 1e-9 * eigen) << "t = " << t;
  }
}

// A known velocity's position prior enters the design's information (its CRB~ is then the
// posterior CRB of p0, item 3): stage 1 starts from the prior's 1 / s_p^2, and its CRB~ at
// the straight start path is that of the prior plus the path's FIM. A plain target adds none.
// The default system with one still target at (600, 900) m guessed at (700, 800) m, with the
// prior's stds of position and velocity.
Scenario scenario_with_prior(double position_std_m, double velocity_std_mps) {
  Scenario sc = default_scenario();
  TargetParams t;
  t.position = {600.0, 900.0};
  t.guess = {700.0, 800.0};
  t.prior_position_std_m = position_std_m;
  t.prior_velocity_std_mps = velocity_std_mps;
  sc.fleet.targets = {t};
  return sc;
}

TEST(TargetDesign, AKnownVelocitysPositionPriorIsInTheDesignsInformation) {
  Scenario sc = scenario_with_prior(50.0, 0.0);
  const MultiUavStage with = first_fleet_stage(sc);
  ASSERT_EQ(with.earlier_fims.size(), 1u);
  EXPECT_DOUBLE_EQ(with.earlier_fims[0].a, 1.0 / 2500.0);
  EXPECT_DOUBLE_EQ(with.earlier_fims[0].b, 1.0 / 2500.0);
  EXPECT_EQ(with.earlier_fims[0].c, 0.0);
  EXPECT_DOUBLE_EQ(with.earlier_fims[0].det, 1.0 / (2500.0 * 2500.0));
  sc.fleet.targets[0].prior_position_std_m = 0.0;
  const MultiUavStage without = first_fleet_stage(sc);
  EXPECT_TRUE(without.earlier_fims.empty());
  const std::vector<Vec2> path = test::straight_path(without);
  const double crb_with = evaluate_multi_uav_stage(with, {path}).sensing_m2;
  const double crb_without = evaluate_multi_uav_stage(without, {path}).sensing_m2;
  EXPECT_LT(crb_with, crb_without);
}

// With process noise the design's earlier information about the state is what the path's
// model leaves of the old ranges (problems/model/process_noise.hpp): as the noise vanishes it is
// the constant-velocity information, and with noise it is less (the difference is positive
// semidefinite), so the design knows that old ranges say less about where the target is now.
TEST(TargetDesign, ProcessNoiseDiscountsTheEarlierRangesInTheDesign) {
  const Scenario sc = scenario_with_prior(300.0, 2.0);
  const TargetParams t = sc.fleet.targets[0];
  TargetKnowledge k;
  k.scene = SceneConstants::from(sc);
  k.uavs = {UavConstants::from(sc)};
  const Hovers h = circle({650.0, 800.0}, 300.0, 6, 20.0);
  k.hovers.resize(1);
  for (std::size_t i = 0; i < h.points.size(); ++i)
    k.hovers[0].push_back({h.points[i], h.times[i], k.uavs[0].altitude_sq});
  k.tracks = {{{640.0, 880.0}, {1.0, -0.5}}};
  k.earlier_waypoints = 75;  // flown at 126.5 s, after the last hover (120 s)
  auto earlier = [&](double accel) {
    TargetParams with = t;
    with.accel_noise_mps2 = accel;
    k.priors = {prior_of(with)};
    MultiUavStage st = first_fleet_stage(sc);
    design_targets(k, 25, st);
    const StateInformation<double>& e = st.target_states.at(0).earlier;
    Eigen::Matrix4d m;
    m << e.p.a, e.p.c, e.q.a, e.q.c, e.p.c, e.p.b, e.q.c, e.q.b, e.q.a, e.q.c, e.r.a, e.r.c, e.q.c,
        e.q.b, e.r.c, e.r.b;
    return m;
  };
  const Eigen::Matrix4d cv = earlier(0.0), tiny = earlier(1e-7), noisy = earlier(0.1);
  // Block by block (the velocity block, t^2 times the position's, would hide the position's).
  for (int r : {0, 2})
    for (int c : {0, 2})
      EXPECT_LT(((tiny - cv).block<2, 2>(r, c).norm()), (1e-5 * cv.block<2, 2>(r, c).norm()))
          << "block (" << r << ", " << c << ")";
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> less(cv - noisy);
  EXPECT_GT(less.eigenvalues().minCoeff(), -1e-9 * cv.norm());
  EXPECT_GT(less.eigenvalues().maxCoeff(), 1e-3 * cv.norm());  // and really less
}

// Efficiency: over 400 runs the mean squared error of the position at the last measurement
// comes within the Monte Carlo's spread of the CRB at the truth (a weak prior).
TEST(Tracking, ErrorAttainsThePosteriorCrb) {
  const SceneConstants s = noisy_scene(30.0);
  const ModelConstants k = constants_of(s);
  const Hovers h = circle({700.0, 700.0}, 300.0, 10, 12.0);
  const TargetMotion truth{{650.0, 720.0}, {2.0, -1.0}};
  TargetPrior prior;
  prior.position_m = {700.0, 700.0};
  prior.position_std_m = 1000.0;
  prior.velocity_mps = {0.0, 0.0};
  prior.velocity_std_mps = 5.0;
  std::vector<TimedHover> th;
  for (std::size_t i = 0; i < h.points.size(); ++i)
    th.push_back({h.points[i], h.times[i], kAltitudeSq});
  const double t_end = h.times.back();
  const double crb =
      position_crb_m2(track_information(s, th, truth) + prior_information(prior), true, t_end);
  ASSERT_TRUE(std::isfinite(crb));
  const int runs = 400;
  double sse = 0.0;
  std::mt19937_64 rng(11);
  for (int r = 0; r < runs; ++r) {
    const std::vector<RangeMeasurement> ms = measure_ranges(k, h.points, h.times, truth, rng);
    const TrackEstimate e = estimate_track(s, one_uav(ms), prior, {1500.0, 1500.0});
    const Vec2 at = e.position_at(t_end), real = truth.at(t_end);
    sse += std::pow(at[0] - real[0], 2) + std::pow(at[1] - real[1], 2);
  }
  const double ratio = sse / runs / crb;
  RecordProperty("mse_over_crb", std::to_string(ratio));
  std::printf("MSE / posterior CRB over %d runs: %.3f\n", runs, ratio);
  // 2 x 400 squared Gaussian components: the ratio's standard error is about 5%.
  EXPECT_GT(ratio, 0.8);
  EXPECT_LT(ratio, 1.25);
}

// ---- Missions with a moving target -------------------------------------------------------------

namespace mission_cases {

Scenario moving_scenario(double vx, double vy, double velocity_std) {
  Scenario s = default_scenario();          // 35 kJ: 15 hovering points over 3 stages (at 15 kJ one
                                            // stage's 5 leave the velocity to the prior)
  s.design.horizon = DesignHorizon::stage;  // those 3 greedy stages (the test below that
                                            // tracks through the horizon's re-plans says so)
  TargetParams t;
  t.position = {300.0, 1200.0};
  t.guess = {700.0, 800.0};
  t.velocity_mps = {vx, vy};
  t.prior_position_std_m = 800.0;
  t.prior_velocity_std_mps = velocity_std;
  s.fleet.targets = {t};
  return s;
}

}  // namespace mission_cases

// A mission's (first) target ends tracked: a finite CRB and a squared error below 25 times it
// (within five standard deviations).
void expect_within_five_sigma(const MissionResult& r, const std::string& label = "") {
  ASSERT_TRUE(std::isfinite(r.targets[0].crb_m2)) << label;
  EXPECT_LT(r.targets[0].estimate_error_m * r.targets[0].estimate_error_m,
            25.0 * r.targets[0].crb_m2)
      << label;
}

TEST(TrackingMission, AMovingTargetIsTrackedToTheEndOfTheMission) {
  Scenario s = mission_cases::moving_scenario(2.0, -1.5, 3.0);
  s.design.horizon = DesignHorizon::mission;  // the default: the track through every re-plan
  MissionOptions o;
  o.seed = 5;
  const MissionResult r = run_mission(s, o);
  ASSERT_EQ(r.targets.size(), 1u);
  const MissionTarget& t = r.targets[0];
  EXPECT_TRUE(t.tracked);
  EXPECT_TRUE(t.prior.estimates_velocity());
  // Positions at the end of the mission: the truth moved by v t_end.
  const double t_end = waypoint_time_s(SceneConstants::from(s), r.metrics.waypoints);
  EXPECT_NEAR(t.true_position[0], 300.0 + 2.0 * t_end, 1e-9);
  EXPECT_NEAR(t.true_position[1], 1200.0 - 1.5 * t_end, 1e-9);
  ASSERT_TRUE(std::isfinite(t.crb_m2));
  EXPECT_LE(t.posterior_crb_m2, t.crb_m2);  // the prior only adds information
  EXPECT_LT(t.estimate_error_m * t.estimate_error_m, 25.0 * t.crb_m2);
  EXPECT_NEAR(t.estimated_velocity_mps[0], 2.0, 0.5);
  EXPECT_NEAR(t.estimated_velocity_mps[1], -1.5, 0.5);
  // Every stage records the track it was designed with: the prior's mean first.
  ASSERT_FALSE(r.stages.empty());
  EXPECT_EQ(r.stages[0].target_tracks_before.at(0).position, (Vec2{700.0, 800.0}));
  EXPECT_EQ(r.stages[0].target_tracks_before.at(0).velocity_mps, (Vec2{0.0, 0.0}));
  // The stage problems replay from the record (stage_problems_of uses the recorded tracks): each
  // rebuilt stage is the problem the mission designed, key for key (the mission's designs fill a
  // cache; designing the rebuilt stages with it only hits).
  MissionOptions cached = o;
  cached.cache = std::make_shared<DesignCache>();
  const MissionResult again = run_mission(s, cached);
  ASSERT_EQ(again.stages.size(), r.stages.size());
  const std::size_t designed = cached.cache->size();
  const std::vector<MultiUavStage> rebuilt = stage_problems_of(s, again);
  ASSERT_EQ(rebuilt.size(), r.stages.size());
  const auto designer = make_stage_designer(o.method, o.design);
  const int hits = cached.cache->hits();
  for (const MultiUavStage& st : rebuilt) {
    EXPECT_FALSE(st.target_tracks.empty());
    EXPECT_EQ(st.target_states.size(), 1u);
    cached.cache->design(*designer, st);
  }
  EXPECT_EQ(cached.cache->size(), designed);  // nothing new: every rebuilt key was designed
  EXPECT_EQ(cached.cache->hits(), hits + static_cast<int>(rebuilt.size()));
}

// Designing as if the target stood still (a known velocity of 0) while it drives: the tracker's
// model is wrong and its error is far above the CRB it believes in.
TEST(TrackingMission, IgnoringTheMotionCostsTheEstimate) {
  Scenario ignoring = mission_cases::moving_scenario(3.0, 0.0, 0.0);
  ignoring.fleet.targets[0].prior_position_std_m = 0.0;
  MissionOptions o;
  o.seed = 9;
  const MissionResult wrong = run_mission(ignoring, o);
  const MissionResult tracked = run_mission(mission_cases::moving_scenario(3.0, 0.0, 3.0), o);
  EXPECT_GT(wrong.targets[0].estimate_error_m, 10.0 * tracked.targets[0].estimate_error_m);
  EXPECT_GT(wrong.targets[0].estimate_error_m * wrong.targets[0].estimate_error_m,
            25.0 * wrong.targets[0].crb_m2);
}

// A still target given only a prior (no motion) is no longer plain, but with a known velocity of
// 0 and no position prior it is the plain target: the same mission, bit for bit.
TEST(TrackingMission, APlainTargetWrittenAsAnArrayIsTheSingleUavMission) {
  Scenario array = default_scenario();
  array.uav.energy_j = 12000.0;
  Scenario single = array;
  array.fleet.targets = {TargetParams{single.scene.target, single.scene.target_guess}};
  MissionOptions o;
  o.seed = 3;
  const MissionResult a = run_mission(array, o), b = run_mission(single, o);
  EXPECT_EQ(a.targets[0].estimate, b.targets[0].estimate);
  EXPECT_EQ(a.targets[0].crb_m2, b.targets[0].crb_m2);
  EXPECT_EQ(a.metrics.rate_mean_bps, b.metrics.rate_mean_bps);
  EXPECT_FALSE(a.targets[0].tracked);
}

// design.robust: the mean information over points of the posterior, for a moving target (the
// cubature points of the 4 state parameters, K = 8, and 5 draws) and a still one with a prior
// (K = 4): missions run and end near the truth.
TEST(TrackingMission, RobustDesignsRunForMovingAndStillTargets) {
  for (int k : {8, 5}) {
    Scenario s = mission_cases::moving_scenario(2.0, -1.5, 3.0);
    s.design.robust = k;
    MissionOptions o;
    o.seed = 6;
    const MissionResult r = run_mission(s, o);
    expect_within_five_sigma(r, std::to_string(k));
    EXPECT_EQ(stage_problems_of(s, r).at(1).target_track_samples, k);
  }
  Scenario still = mission_cases::moving_scenario(0.0, 0.0, 0.0);
  still.fleet.targets[0].prior_position_std_m = 500.0;
  still.design.robust = 4;
  MissionOptions o;
  o.seed = 7;
  const MissionResult r = run_mission(still, o);
  expect_within_five_sigma(r);
}

// design.robust_criterion = expected-crb (a still target with a prior, K = 4 cubature points):
// both methods fly the mission; every stage after the first holds each point's own earlier
// information, whose mean is the mean-information design's earlier FIM.
TEST(TrackingMission, ExpectedCrbDesignsRunWithEachPointsOwnEarlierInformation) {
  Scenario s = mission_cases::moving_scenario(0.0, 0.0, 0.0);
  s.fleet.targets[0].prior_position_std_m = 500.0;
  s.design.robust = 4;
  s.design.robust_criterion = RobustCriterion::expected_crb;
  validate_scenario(s);
  for (const char* method : {"direct", "sca"}) {
    MissionOptions o;
    o.method = method;
    o.seed = 7;
    const MissionResult r = run_mission(s, o);
    expect_within_five_sigma(r, method);
    const MultiUavStage second = stage_problems_of(s, r).at(1);
    EXPECT_EQ(second.robust_criterion, RobustCriterion::expected_crb) << method;
    ASSERT_EQ(second.earlier_sample_fims.size(), 1u) << method;
    ASSERT_EQ(second.earlier_sample_fims[0].size(), 4u) << method;
    ASSERT_EQ(second.earlier_fims.size(), 1u) << method;
    Fim<double> mean;
    double spread = 0.0;  // the points see the earlier hovering points differently
    for (const Fim<double>& f : second.earlier_sample_fims[0]) {
      mean.a += f.a / 4.0, mean.b += f.b / 4.0, mean.c += f.c / 4.0;
      spread = std::max(spread, std::abs(f.a - second.earlier_sample_fims[0][0].a));
    }
    EXPECT_GT(spread, 1e-3 * second.earlier_fims[0].a) << method;
    EXPECT_NEAR(mean.a, second.earlier_fims[0].a, 1e-12 * second.earlier_fims[0].a) << method;
    EXPECT_NEAR(mean.b, second.earlier_fims[0].b, 1e-12 * second.earlier_fims[0].b) << method;
    EXPECT_NEAR(mean.c, second.earlier_fims[0].c,
                1e-12 * (second.earlier_fims[0].a + second.earlier_fims[0].b))
        << method;
    // The design cache tells apart stages that differ only in a point's earlier information or
    // in the criterion.
    MultiUavStage other_point = second, other_criterion = second;
    other_point.earlier_sample_fims[0][1].a *= 1.01;
    other_criterion.robust_criterion = RobustCriterion::mean_information;
    other_criterion.earlier_sample_fims.clear();
    EXPECT_NE(design_key(method, second), design_key(method, other_point)) << method;
    EXPECT_NE(design_key(method, second), design_key(method, other_criterion)) << method;
  }
}

// The expected CRB is refused where it would be ignored (no robust points) and where it is not
// built (a target whose velocity is estimated), naming the key.
TEST(TrackingMission, ExpectedCrbIsRefusedWithoutPointsOrWithAnEstimatedVelocity) {
  Scenario none = mission_cases::moving_scenario(0.0, 0.0, 0.0);
  none.design.robust_criterion = RobustCriterion::expected_crb;
  Scenario velocity = mission_cases::moving_scenario(2.0, -1.5, 3.0);
  velocity.design.robust = 8;
  velocity.design.robust_criterion = RobustCriterion::expected_crb;
  for (const auto& [scenario, says] :
       {std::pair{none, "set design.robust > 0"}, std::pair{velocity, "target[0]"}}) {
    try {
      validate_scenario(scenario);
      ADD_FAILURE() << "no error: " << says;
    } catch (const ScenarioError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("design.robust_criterion = \"expected-crb\""), std::string::npos) << what;
      EXPECT_NE(what.find(says), std::string::npos) << what;
    }
  }
}

// Two UAVs: one fused track from both UAVs' ranges.
TEST(TrackingMission, TwoUavsFuseOneTrack) {
  Scenario s = mission_cases::moving_scenario(-1.0, 2.0, 3.0);
  FleetUavParams a, b;
  static_cast<UavParams&>(a) = s.uav;
  static_cast<UavParams&>(b) = s.uav;
  b.base = {1400.0, 100.0};
  s.fleet.uavs = {a, b};
  MissionOptions o;
  o.seed = 4;
  const MissionResult r = run_mission(s, o);
  ASSERT_EQ(r.uavs.size(), 2u);
  expect_within_five_sigma(r);
}

}  // namespace
}  // namespace isac
