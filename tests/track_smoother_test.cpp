// Process noise (issue 22 items 1 and 2): the simulated truth (estimation/target_truth.hpp)
// against the model's moments; the smoother's parameterisation against the state recursion
// written out; its bound against an independent Kalman covariance recursion; its estimate at
// the least cost (finite differences of an independently written cost); and its efficiency over
// a Monte Carlo with the whole truth drawn from the prior (a Bayesian check).
#include "isac/estimation/track_smoother.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <vector>

#include "fixtures.hpp"
#include "isac/estimation/measurements.hpp"
#include "isac/estimation/mission.hpp"
#include "isac/estimation/target_truth.hpp"
#include "isac/estimation/tracking.hpp"
#include "isac/problems/model/fleet.hpp"
#include "isac/problems/model/isac_model.hpp"
#include "isac/problems/scenario/scenario.hpp"

namespace isac {
namespace {

constexpr double kAltitudeSq = 200.0 * 200.0;

SceneConstants scene() { return SceneConstants::from(default_scenario()); }

ModelConstants constants_of(const SceneConstants& s) {
  UavConstants u;
  u.altitude_sq = kAltitudeSq;
  return ModelConstants(s, u);
}

TargetParams noisy_target(double accel) {
  TargetParams t;
  t.position = {600.0, 700.0};
  t.velocity_mps = {2.0, -1.0};
  t.accel_noise_mps2 = accel;
  return t;
}

using test::circle;
using Hovers = test::TimedPoints;

TEST(TargetTruth, WithoutNoiseItIsTheConstantVelocityExactly) {
  const TargetParams t = noisy_target(0.0);
  TargetTruth truth(t, 5);
  const TargetMotion line{t.position, t.velocity_mps};
  for (const double time : {0.0, 3.5, 17.0, 120.25}) EXPECT_EQ(truth.at(time), line.at(time));
  EXPECT_TRUE(truth.drawn().empty());
}

// The path's moments at 10 s and 40 s against the model's: Var v = q t, Var p = q t^3 / 3,
// Cov(p, v) = q t^2 / 2 per axis (q = a^2 (1 s)), whether 40 s is drawn after 10 s or alone.
TEST(TargetTruth, ThePathHasTheModelsMoments) {
  const double a = 0.3, q = a * a;
  const int n = 4000;
  for (const bool via_10s : {true, false}) {
    double sp = 0.0, sv = 0.0, spv = 0.0, sp10 = 0.0;
    for (int i = 0; i < n; ++i) {
      TargetTruth truth(noisy_target(a), 1000 + i);
      if (via_10s) {  // draw 10 s first
        const TargetState x10 = truth.state_at(10.0);
        const double e = x10.position_m[0] - (600.0 + 2.0 * 10.0);
        sp10 += e * e;
      }
      const TargetState x = truth.state_at(40.0);
      const double ep = x.position_m[0] - (600.0 + 2.0 * 40.0), ev = x.velocity_mps[0] - 2.0;
      sp += ep * ep, sv += ev * ev, spv += ep * ev;
    }
    const double t = 40.0;
    // 4000 draws: a variance's relative standard error is sqrt(2 / n) ~ 2.2%; 10% is 4.5 of them.
    EXPECT_NEAR(sp / n, q * t * t * t / 3.0, 0.1 * q * t * t * t / 3.0) << via_10s;
    EXPECT_NEAR(sv / n, q * t, 0.1 * q * t) << via_10s;
    EXPECT_NEAR(spv / n, q * t * t / 2.0, 0.1 * q * t * t / 2.0) << via_10s;
    if (via_10s) {
      EXPECT_NEAR(sp10 / n, q * 1000.0 / 3.0, 0.1 * q * 1000.0 / 3.0);
    }
  }
}

TEST(TargetTruth, ItIsDrawnForwardOnly) {
  TargetTruth truth(noisy_target(0.2), 3);
  truth.advance_through({30.0, 10.0, 20.0});
  const Vec2 at20 = truth.at(20.0);
  EXPECT_EQ(truth.at(20.0), at20);  // a drawn time answers the same
  EXPECT_EQ(truth.drawn().size(), 3u);
  EXPECT_THROW(truth.at(15.0), std::logic_error);
  EXPECT_THROW(truth.advance_through({-1.0}), std::invalid_argument);
}

// The layout's linear position and velocity against the recursion x_j = F x_{j-1} + L_j z_j.
TEST(NoisyTrackLayout, ItIsTheStateRecursionWrittenOut) {
  TargetPrior prior;
  prior.velocity_std_mps = 1.0;
  prior.accel_noise_mps2 = 0.4;
  const std::vector<double> times{7.0, 3.0, 3.0, 12.5, 20.0};
  const NoisyTrackLayout layout(times, prior);
  ASSERT_EQ(layout.knots(), 4);  // 3, 7, 12.5, 20
  std::mt19937_64 rng(11);
  std::normal_distribution<double> unit;
  Eigen::VectorXd theta(layout.size());
  for (int i = 0; i < layout.size(); ++i) theta[i] = 5.0 * unit(rng);
  double p[2] = {theta[layout.p0(0)], theta[layout.p0(1)]};
  double v[2] = {theta[layout.v(0)], theta[layout.v(1)]};
  double last = 0.0;
  for (int j = 0; j < layout.knots(); ++j) {
    const double t = layout.knot_times()[j], dt = t - last;
    const double q = 0.4 * 0.4;
    // The Cholesky factor of q [dt^3/3 dt^2/2; dt^2/2 dt], by Eigen (not process_noise_factor).
    Eigen::Matrix2d cov;
    cov << q * dt * dt * dt / 3.0, q * dt * dt / 2.0, q * dt * dt / 2.0, q * dt;
    const Eigen::Matrix2d l = cov.llt().matrixL();
    for (int a = 0; a < 2; ++a) {
      const double zp = theta[layout.z(j, a, 0)], zv = theta[layout.z(j, a, 1)];
      p[a] += dt * v[a] + l(0, 0) * zp;
      v[a] += l(1, 0) * zp + l(1, 1) * zv;
    }
    const Vec2 lp = layout.position(theta, t), lv = layout.velocity(theta, t);
    for (int a = 0; a < 2; ++a) {
      EXPECT_NEAR(lp[a], p[a], 1e-9 * (1.0 + std::abs(p[a]))) << j;
      EXPECT_NEAR(lv[a], v[a], 1e-9 * (1.0 + std::abs(v[a]))) << j;
    }
    last = t;
  }
  // Past the last knot: the prediction.
  const Vec2 lp = layout.position(theta, 30.0);
  EXPECT_NEAR(lp[0], p[0] + 10.0 * v[0], 1e-9 * (1.0 + std::abs(p[0])));
  const Vec2 lv = layout.velocity(theta, 30.0);
  EXPECT_NEAR(lv[1], v[1], 1e-12 * (1.0 + std::abs(v[1])));  // constant past the last knot
  // A known velocity: no v parameters, the prior's velocity added; time 0 is p0 itself.
  TargetPrior known = prior;
  known.velocity_std_mps = 0.0;
  known.velocity_mps = {1.5, -0.5};
  const NoisyTrackLayout k(std::vector<double>{0.0, 4.0}, known);
  ASSERT_FALSE(k.velocity_estimated());
  ASSERT_EQ(k.knots(), 1);
  ASSERT_EQ(k.size(), 2 + 4);
  Eigen::VectorXd th = Eigen::VectorXd::Zero(k.size());
  th[k.p0(0)] = 10.0, th[k.p0(1)] = 20.0, th[k.z(0, 0, 1)] = 1.0;
  EXPECT_EQ(k.position(th, 0.0), (Vec2{10.0, 20.0}));
  const NoiseFactor l4 = process_noise_factor(0.4, 4.0);
  EXPECT_NEAR(k.position(th, 6.0)[0], 10.0 + 1.5 * 6.0 + 2.0 * l4.l22, 1e-12);
  EXPECT_NEAR(k.velocity(th, 6.0)[0], 1.5 + l4.l22, 1e-12);
  TargetPrior still;
  EXPECT_THROW(NoisyTrackLayout({1.0}, still), std::invalid_argument);
  std::vector<double> many;
  for (int i = 1; i <= kMaxNoiseKnots + 1; ++i) many.push_back(i);
  EXPECT_THROW(NoisyTrackLayout(many, prior), std::invalid_argument);
}

// The bound against the Kalman covariance recursion (predict P = F P F' + Q, update
// P = (P^-1 + H' B H)^-1 with every hover of that time), from the prior's covariance at time 0.
TEST(NoisyPositionCrb, ItIsTheKalmanRecursionsCovariance) {
  const SceneConstants s = scene();
  TargetPrior prior;
  prior.position_m = {500.0, 800.0};
  prior.position_std_m = 300.0;
  prior.velocity_std_mps = 2.0;
  prior.accel_noise_mps2 = 0.15;
  const TargetParams target = noisy_target(0.15);
  TargetTruth truth(target, 9);
  // Two UAVs at one time (the second at another altitude), then single hovers.
  std::vector<TimedHover> hovers = {{{300.0, 400.0}, 10.0, kAltitudeSq},
                                    {{900.0, 300.0}, 10.0, 150.0 * 150.0},
                                    {{1000.0, 900.0}, 25.0, kAltitudeSq},
                                    {{400.0, 1100.0}, 40.0, kAltitudeSq},
                                    {{650.0, 600.0}, 55.0, kAltitudeSq}};
  std::vector<Vec2> at;
  for (const TimedHover& h : hovers) at.push_back(truth.at(h.time_s));
  for (const double t_end : {55.0, 70.0}) {
    const NoisyCrb bound = noisy_position_crb(s, hovers, at, prior, t_end);
    // The recursion in the state (px, py, vx, vy).
    Eigen::Matrix4d p = Eigen::Matrix4d::Zero();
    p(0, 0) = p(1, 1) = 300.0 * 300.0;
    p(2, 2) = p(3, 3) = 2.0 * 2.0;
    double last = 0.0;
    auto predict = [&](double dt) {
      Eigen::Matrix4d f = Eigen::Matrix4d::Identity();
      f(0, 2) = f(1, 3) = dt;
      const double q = 0.15 * 0.15;
      Eigen::Matrix4d qm = Eigen::Matrix4d::Zero();
      for (int a = 0; a < 2; ++a) {
        qm(a, a) = q * dt * dt * dt / 3.0;
        qm(a, a + 2) = qm(a + 2, a) = q * dt * dt / 2.0;
        qm(a + 2, a + 2) = q * dt;
      }
      p = f * p * f.transpose() + qm;
    };
    for (std::size_t k = 0; k < hovers.size();) {
      const double t = hovers[k].time_s;
      predict(t - last);
      Eigen::Matrix4d info = p.inverse();
      for (; k < hovers.size() && hovers[k].time_s == t; ++k) {
        UavConstants u;
        u.altitude_sq = hovers[k].altitude_sq_m2;
        const Fim<double> b =
            fim_of_hover_point(s, u, hovers[k].point[0], hovers[k].point[1], at[k][0], at[k][1]);
        info(0, 0) += b.a, info(1, 1) += b.b, info(0, 1) += b.c, info(1, 0) += b.c;
      }
      p = info.inverse();
      last = t;
    }
    predict(t_end - last);
    const double kalman = p(0, 0) + p(1, 1);
    EXPECT_NEAR(bound.posterior_crb_m2, kalman, 1e-7 * kalman) << t_end;
    // The whole state's information (what the design reads), every block.
    const Eigen::Matrix4d info = noisy_state_information(s, hovers, at, prior, t_end);
    const Eigen::Matrix4d kalman_info = p.inverse();
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c)
        EXPECT_NEAR(info(r, c), kalman_info(r, c),
                    1e-6 * std::sqrt(kalman_info(r, r) * kalman_info(c, c)))
            << "t_end " << t_end << " (" << r << ", " << c << ")";
    // Without the prior on p0 and v: the limit of ever weaker priors (1e5 m, 1e5 m/s).
    TargetPrior weak = prior;
    weak.position_std_m = weak.velocity_std_mps = 1e5;
    const double limit = noisy_position_crb(s, hovers, at, weak, t_end).posterior_crb_m2;
    EXPECT_NEAR(bound.crb_m2, limit, 1e-4 * limit) << t_end;
    EXPECT_GT(bound.crb_m2, bound.posterior_crb_m2 * (1.0 + 1e-6)) << t_end;
  }
}

// The cost of track_smoother.hpp's top written out (no code shared with the smoother).
double independent_cost(const SceneConstants& s, const std::vector<RangeMeasurement>& ms,
                        const TargetPrior& prior, const NoisyTrackLayout& layout,
                        const Eigen::VectorXd& theta) {
  double c = 0.0;
  for (const RangeMeasurement& m : ms) {
    const Vec2 t = layout.position(theta, m.time_s);
    const double dx = m.hover_point[0] - t[0], dy = m.hover_point[1] - t[1];
    const double d = std::sqrt(kAltitudeSq + dx * dx + dy * dy);
    const double sigma = std::sqrt(s.range_noise_coeff) * m.range_m * m.range_m;
    c += (m.range_m - d) * (m.range_m - d) / (sigma * sigma);
  }
  for (int a = 0; a < 2; ++a) {
    if (prior.position_std_m > 0.0) {
      const double e = theta[layout.p0(a)] - prior.position_m[a];
      c += e * e / (prior.position_std_m * prior.position_std_m);
    }
    if (layout.velocity_estimated()) {
      const double e = theta[layout.v(a)] - prior.velocity_mps[a];
      c += e * e / (prior.velocity_std_mps * prior.velocity_std_mps);
    }
  }
  for (int j = 0; j < layout.knots(); ++j)
    for (int a = 0; a < 2; ++a)
      for (int c2 = 0; c2 < 2; ++c2) c += theta[layout.z(j, a, c2)] * theta[layout.z(j, a, c2)];
  return c;
}

struct Case {
  SceneConstants scene;
  TargetPrior prior;
  std::vector<RangeMeasurement> ranges;
  TargetTruth truth;
};

Case measured_case(std::uint64_t seed, double accel, bool velocity_estimated) {
  const SceneConstants s = scene();
  TargetParams target = noisy_target(accel);
  target.guess = {700.0, 600.0};
  target.prior_position_std_m = 200.0;
  target.prior_velocity_std_mps = velocity_estimated ? 2.0 : 0.0;
  target.guess_velocity_mps = velocity_estimated ? Vec2{0.0, 0.0} : target.velocity_mps;
  Case c{s, prior_of(target), {}, TargetTruth(target, seed)};
  const Hovers h = circle({650.0, 650.0}, 300.0, 12, 8.0);
  std::vector<Vec2> at;
  for (const double t : h.times) at.push_back(c.truth.at(t));
  std::mt19937_64 rng(seed);
  c.ranges = measure_ranges(constants_of(s), h.points, h.times, at, rng);
  return c;
}

// The smoother stops where the independently written cost is stationary (central differences
// in every parameter), lower than where it started, and near the true path.
TEST(SmoothTrack, ItEndsAtTheCostsMinimum) {
  for (const bool velocity_estimated : {true, false}) {
    Case c = measured_case(4, 0.2, velocity_estimated);
    const std::vector<UavMeasurements> by_uav{{kAltitudeSq, c.ranges}};
    const TrackEstimate est = estimate_track(c.scene, by_uav, c.prior, {1500.0, 1500.0});
    ASSERT_FALSE(est.smoothed.empty());
    std::vector<double> times;
    for (const RangeMeasurement& m : c.ranges) times.push_back(m.time_s);
    const NoisyTrackLayout layout(times, c.prior);
    // The smoother's run from the grid estimate (estimate_track starts it at the refined one).
    const SmoothedTrack path =
        smooth_track(c.scene, by_uav, c.prior, {est.grid_position_m, est.grid_velocity_mps});
    EXPECT_TRUE(path.converged);
    const Eigen::VectorXd& theta = path.theta;
    ASSERT_EQ(theta.size(), layout.size());
    for (int j = 0; j < layout.knots(); ++j)
      EXPECT_EQ(layout.position(theta, layout.knot_times()[j]), path.states[j].position_m);
    const double f0 = independent_cost(c.scene, c.ranges, c.prior, layout, theta);
    EXPECT_NEAR(smoothed_cost(c.scene, by_uav, layout, theta), f0, 1e-9 * f0);
    EXPECT_NEAR(path.cost, f0, 1e-6 * f0);
    // A local minimum: no coordinate step of 1e-3 (m, m/s or a whitened z) lowers the cost.
    for (int i = 0; i < layout.size(); ++i) {
      for (const double h : {1e-3, -1e-3}) {
        Eigen::VectorXd moved = theta;
        moved[i] += h;
        EXPECT_GE(independent_cost(c.scene, c.ranges, c.prior, layout, moved), f0 * (1.0 - 1e-12))
            << "parameter " << i << " step " << h << ", velocity estimated " << velocity_estimated;
      }
    }
    // And near the truth: within 5 posterior-CRB standard deviations at the last range.
    std::vector<TimedHover> timed;
    std::vector<Vec2> at;
    for (const RangeMeasurement& m : c.ranges) {
      timed.push_back({m.hover_point, m.time_s, kAltitudeSq});
      at.push_back(c.truth.at(m.time_s));
    }
    const double crb = noisy_position_crb(c.scene, timed, at, c.prior, 96.0).posterior_crb_m2;
    const Vec2 last = c.truth.at(96.0), hat = est.position_at(96.0);
    EXPECT_LT(std::hypot(hat[0] - last[0], hat[1] - last[1]), 5.0 * std::sqrt(crb))
        << "posterior CRB " << crb << " m^2";
  }
}

// A Bayesian check: the whole truth (p0, v and the path's noise) drawn from the prior the
// tracker assumes, a fresh seed per run; the mean squared error of the position at the last
// range against the mean posterior CRB at the true paths. For an efficient estimator the ratio
// is 1 (the posterior CRB at each truth, averaged, bounds from above the Van Trees bound).
// Measured (these seeds, 300 runs): 0.997 at 0.01 m/s^2, 0.962 at 0.03 (this test), 2.01 at
// 0.1; at 0.1 one run (of 300) has an error of 98 m: its MAP path costs 53.0 against the true
// path's 71.6, a second path that fits the 12 ranges better (one range per time fixes one
// direction of a 4-parameter state), so the posterior is bimodal and no estimator meets the
// bound; without that run the ratio is 0.93 (docs/MOVING_TARGETS.md "Process noise").
TEST(SmoothTrack, ItsErrorMeetsThePosteriorCrbOverAMonteCarlo) {
  const SceneConstants s = scene();
  const int runs = 300;
  // 0: the constant-velocity tracker (tracking.hpp) under the same Bayesian check.
  for (const double accel : {0.03, 0.0}) {
    double se = 0.0, crb = 0.0;
    for (int r = 0; r < runs; ++r) {
      std::mt19937_64 prior_rng(50000 + r);
      std::normal_distribution<double> unit;
      TargetParams target;
      target.guess = {650.0, 650.0};
      target.guess_velocity_mps = {1.0, -1.0};
      target.prior_position_std_m = 40.0;
      target.prior_velocity_std_mps = 1.0;
      target.accel_noise_mps2 = accel;
      target.position = {650.0 + 40.0 * unit(prior_rng), 650.0 + 40.0 * unit(prior_rng)};
      target.velocity_mps = {1.0 + unit(prior_rng), -1.0 + unit(prior_rng)};
      TargetTruth truth(target, 70000 + r);
      const Hovers h = circle({650.0, 650.0}, 350.0, 12, 8.0);
      std::vector<Vec2> at;
      std::vector<TimedHover> timed;
      for (std::size_t i = 0; i < h.times.size(); ++i) {
        at.push_back(truth.at(h.times[i]));
        timed.push_back({h.points[i], h.times[i], kAltitudeSq});
      }
      std::mt19937_64 rng(90000 + r);
      const std::vector<UavMeasurements> by_uav{
          {kAltitudeSq, measure_ranges(constants_of(s), h.points, h.times, at, rng)}};
      const TargetPrior prior = prior_of(target);
      const TrackEstimate est = estimate_track(s, by_uav, prior, {1500.0, 1500.0});
      const double t_end = h.times.back();
      const Vec2 hat = est.position_at(t_end), real = truth.at(t_end);
      se += (hat[0] - real[0]) * (hat[0] - real[0]) + (hat[1] - real[1]) * (hat[1] - real[1]);
      crb += accel > 0.0 ? noisy_position_crb(s, timed, at, prior, t_end).posterior_crb_m2
                         : position_crb_m2(track_information(s, timed, truth.mean_motion()) +
                                               prior_information(prior),
                                           true, t_end);
    }
    const double ratio = se / crb;
    std::printf(
        "accel noise %g m/s^2, %d runs: MSE %.4g m^2, mean posterior CRB %.4g m^2, "
        "ratio %.3f\n",
        accel, runs, se / runs, crb / runs, ratio);
    // 300 squared errors of 2 axes: the ratio's relative standard error is about 1/sqrt(300)
    // ~ 6%; [0.8, 1.25] is some 3.5 of them on either side.
    EXPECT_GT(ratio, 0.8) << accel;
    EXPECT_LT(ratio, 1.25) << accel;
  }
}

// A mission with process noise: the truth's path is reported at every hover time, the estimate
// ends near it, and the bounds are finite with the posterior below the prior-free one.
TEST(TrackingMission, ProcessNoiseIsTrackedThroughAMission) {
  Scenario sc = default_scenario();
  sc.uav.energy_j = 8000.0;
  TargetParams t;
  t.position = {600.0, 900.0};
  t.guess = {700.0, 800.0};
  t.velocity_mps = {2.0, -1.0};
  t.prior_position_std_m = 300.0;
  t.prior_velocity_std_mps = 2.0;
  t.accel_noise_mps2 = 0.05;
  sc.fleet.targets = {t};
  MissionOptions o;
  o.method = "sca";
  o.seed = 3;
  const MissionResult r = run_mission(sc, o);
  ASSERT_EQ(r.targets.size(), 1u);
  const MissionTarget& m = r.targets[0];
  // The truth is drawn at every hover time and every stage's end, the mission's last.
  std::vector<double> expected;
  const SceneConstants scene = SceneConstants::from(sc);
  for (int i : r.uavs[0].hover_indices) expected.push_back(hover_time_s(scene, i));
  int flown = 0;
  for (const StageRecord& st : r.stages)
    expected.push_back(waypoint_time_s(scene, flown += st.waypoints));
  std::sort(expected.begin(), expected.end());
  ASSERT_EQ(m.true_path.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(m.true_path[i].time_s, expected[i]);
  // The mission's end (the last waypoint reached; its hover's range is taken Th / 2 later).
  const double t_end = waypoint_time_s(scene, r.metrics.waypoints);
  const auto end = std::find_if(m.true_path.begin(), m.true_path.end(),
                                [&](const TargetState& x) { return x.time_s == t_end; });
  ASSERT_NE(end, m.true_path.end());
  EXPECT_EQ(end->position_m, m.true_position);
  EXPECT_LT(m.estimate_error_m, 10.0);
  EXPECT_TRUE(std::isfinite(m.posterior_crb_m2));
  EXPECT_LE(m.posterior_crb_m2, m.crb_m2);
  // Without process noise no path is drawn.
  sc.fleet.targets[0].accel_noise_mps2 = 0.0;
  const MissionResult still = run_mission(sc, o);
  EXPECT_TRUE(still.targets[0].true_path.empty());
}

}  // namespace
}  // namespace isac
