// Range measurements and the target MLE: exact recovery without noise, agreement of the
// branch-and-bound grid search with the exhaustive scan, efficiency against the CRB, the geometry
// checks, and the speed of one call.
#include "isac/estimation/mle.hpp"
#include "fixtures.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <vector>

#include "isac/estimation/measurements.hpp"
#include "isac/problems/model/isac_model.hpp"
#include "isac/problems/scenario/scenario.hpp"
#include "isac/support/parallel.hpp"

namespace isac {
namespace {

using test::default_constants;
using test::distance;

// Exact ranges (no noise) from each hovering point.
std::vector<RangeMeasurement> exact_ranges(const ModelConstants& k, const std::vector<Vec2>& hs,
                                           const Vec2& t) {
  std::vector<RangeMeasurement> ms;
  for (const Vec2& h : hs) {
    const double d = slant_range(k, h[0], h[1], t[0], t[1]);
    ms.push_back({h, d, range_noise_sigma_m(k, d)});
  }
  return ms;
}

std::vector<Vec2> circle(const Vec2& centre, double radius, int n) {
  std::vector<Vec2> pts;
  for (int i = 0; i < n; ++i) {
    const double phi = 2.0 * std::numbers::pi * i / n;
    pts.push_back({centre[0] + radius * std::cos(phi), centre[1] + radius * std::sin(phi)});
  }
  return pts;
}

// ---- Measurements ------------------------------------------------------------------------------

TEST(Measurements, NoiseIsNormalWithTheVarianceOfEq19) {
  const ModelConstants k = default_constants();
  const Vec2 target{200.0, 1300.0};
  const std::vector<Vec2> hs = circle(target, 300.0, 10);
  std::mt19937_64 rng(42);
  double sum = 0, sum_sq = 0;
  int n = 0;
  for (int run = 0; run < 2000; ++run) {
    for (const RangeMeasurement& m : measure_ranges(k, hs, target, rng)) {
      const double d = slant_range(k, m.hover_point[0], m.hover_point[1], target[0], target[1]);
      EXPECT_DOUBLE_EQ(m.sigma_m, std::sqrt(k.range_noise_coeff * d * d * d * d));
      const double z = (m.range_m - d) / m.sigma_m;
      sum += z, sum_sq += z * z, ++n;
    }
  }
  EXPECT_NEAR(sum / n, 0.0, 4.0 / std::sqrt(n));           // mean 0, 4 standard errors
  EXPECT_NEAR(sum_sq / n, 1.0, 4.0 * std::sqrt(2.0 / n));  // variance 1
}

TEST(Measurements, SameSeedSameRanges) {
  const ModelConstants k = default_constants();
  const std::vector<Vec2> hs = circle({700, 700}, 200, 7);
  std::mt19937_64 a(7), b(7), c(8);
  const auto ma = measure_ranges(k, hs, {650, 720}, a);
  const auto mb = measure_ranges(k, hs, {650, 720}, b);
  const auto mc = measure_ranges(k, hs, {650, 720}, c);
  for (std::size_t i = 0; i < hs.size(); ++i) {
    EXPECT_EQ(ma[i].range_m, mb[i].range_m);
    EXPECT_NE(ma[i].range_m, mc[i].range_m);
  }
}

// ---- MLE ---------------------------------------------------------------------------------------

TEST(Mle, NoiseFreeRangesGiveTheTargetExactly) {
  const ModelConstants k = default_constants();
  const std::vector<Vec2> hs = {{300, 300}, {1200, 250}, {1250, 1200}, {250, 1150}, {760, 740}};
  const std::vector<Vec2> targets = {{200, 1300}, {1200, 700}, {612.34, 987.65}, {0.5, 1499.2},
                                     {1499.9, 3}, {0, 0},      {1500, 1500},     {2.5, 741.3}};
  for (const Vec2& t : targets) {
    const MleResult r = estimate_target(k, exact_ranges(k, hs, t), AreaParams{});
    EXPECT_LT(distance(r.estimate, t), 1e-6) << "target " << t[0] << ", " << t[1];
    // The grid minimises the weighted cost, not the distance: a corner of the target's cell.
    EXPECT_LE(distance(r.grid_estimate, t), 5.0 * std::sqrt(2.0) + 1e-9);
    EXPECT_TRUE(r.converged);
    EXPECT_TRUE(r.identifiable);
    EXPECT_TRUE(r.geometry_warning.empty());
    EXPECT_LE(r.cost, r.grid_cost);
    EXPECT_LT(r.cost, 1e-12);
  }
}

TEST(Mle, BranchAndBoundGridMatchesTheExhaustiveGrid) {
  const ModelConstants k = default_constants();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> pos(0.0, 1500.0);
  MleOptions exhaustive;
  exhaustive.exhaustive_grid = true;
  for (int trial = 0; trial < 100; ++trial) {
    std::vector<Vec2> hs(3 + trial % 5);
    for (Vec2& h : hs) h = {pos(rng), pos(rng)};
    if (trial % 10 == 0)
      hs.back() = {0.5 * (hs[0][0] + hs[1][0]) + 1.0, 0.5 * (hs[0][1] + hs[1][1])};
    const Vec2 t{pos(rng), pos(rng)};
    const auto ms = measure_ranges(k, hs, t, rng);
    const MleResult fast = estimate_target(k, ms, AreaParams{});
    const MleResult full = estimate_target(k, ms, AreaParams{}, exhaustive);
    EXPECT_EQ(fast.grid_estimate, full.grid_estimate) << "trial " << trial;
    EXPECT_EQ(fast.grid_cost, full.grid_cost) << "trial " << trial;
  }
}

// A cutoff (a caller's incumbent, the tracker's velocity grid) changes nothing above the grid's
// minimum, with the coarse-to-fine blocks it enables, and finds nothing at or below it.
TEST(Mle, GridCutoffKeepsTheMinimumAboveItAndNothingBelow) {
  const ModelConstants k = default_constants();
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> pos(0.0, 1500.0);
  for (int trial = 0; trial < 40; ++trial) {
    std::vector<Vec2> hs(3 + trial % 5);
    for (Vec2& h : hs) h = {pos(rng), pos(rng)};
    const auto ms = measure_ranges(k, hs, Vec2{pos(rng), pos(rng)}, rng);
    MleOptions grid_only;
    grid_only.max_iterations = 0;
    const MleResult full = estimate_target(k, ms, AreaParams{}, grid_only);
    MleOptions above = grid_only;
    above.grid_cutoff = full.grid_cost * 1.5 + 1e-6;
    const MleResult cut = estimate_target(k, ms, AreaParams{}, above);
    EXPECT_EQ(cut.grid_estimate, full.grid_estimate) << "trial " << trial;
    EXPECT_EQ(cut.grid_cost, full.grid_cost) << "trial " << trial;
    MleOptions at = grid_only;
    at.grid_cutoff = full.grid_cost;  // strict: the minimum itself does not count
    const MleResult none = estimate_target(k, ms, AreaParams{}, at);
    EXPECT_TRUE(std::isinf(none.grid_cost)) << "trial " << trial;
    EXPECT_EQ(none.grid_estimate, (Vec2{750.0, 750.0})) << "trial " << trial;
  }
}

TEST(Mle, GridStepAndAreaAreHonoured) {
  const ModelConstants k = default_constants();
  const std::vector<Vec2> hs = {{100, 100}, {900, 150}, {500, 800}};
  const Vec2 t{333.3, 421.7};
  MleOptions o;
  o.grid_step_m = 7.0;
  const MleResult r = estimate_target(k, exact_ranges(k, hs, t), AreaParams{1000, 900}, o);
  EXPECT_DOUBLE_EQ(r.grid_estimate[0], 336.0);  // 48 * 7, the nearest grid line
  EXPECT_DOUBLE_EQ(r.grid_estimate[1], 420.0);  // 60 * 7
  EXPECT_LT(distance(r.estimate, t), 1e-6);
}

TEST(Mle, EstimateStaysInsideTheArea) {
  const ModelConstants k = default_constants();
  const std::vector<Vec2> hs = {{100, 100}, {900, 150}, {500, 800}};
  // Ranges of a point outside the area: the best point inside is on its border.
  const MleResult r = estimate_target(k, exact_ranges(k, hs, {-20, 400}), AreaParams{1000, 1000});
  EXPECT_EQ(r.estimate[0], 0.0);
  EXPECT_GE(r.estimate[1], 0.0);
  EXPECT_LE(r.estimate[1], 1000.0);
  EXPECT_LE(r.cost, r.grid_cost);
}

TEST(Mle, MseOfTheRefinedEstimateAttainsTheCrb) {
  const ModelConstants k = default_constants();
  const Vec2 target{201.7, 1302.9};  // off the 5 m grid, so the grid error shows
  const std::vector<Vec2> hs = circle(target, 300.0, 10);
  const double crb = reported_crb(fim_of_points(k, hs, target));
  const int runs = 200;
  std::vector<double> err_sq(runs), grid_err_sq(runs);
  run_parallel(
      runs, 0,
      [&](int i) {
        std::mt19937_64 rng(task_seed(1, i));
        const MleResult r = estimate_target(k, measure_ranges(k, hs, target, rng));
        EXPECT_TRUE(r.converged);
        err_sq[i] = std::pow(distance(r.estimate, target), 2);
        grid_err_sq[i] = std::pow(distance(r.grid_estimate, target), 2);
      },
      nullptr);
  double mse = 0, grid_mse = 0;
  for (int i = 0; i < runs; ++i) mse += err_sq[i] / runs, grid_mse += grid_err_sq[i] / runs;
  std::printf(
      "[ info     ] %d runs, 10 points at 300 m: CRB %.6g m^2, MLE MSE %.6g m^2 "
      "(ratio %.4f), grid-only MSE %.6g m^2\n",
      runs, crb, mse, mse / crb, grid_mse);
  EXPECT_NEAR(mse / crb, 1.0, 0.25);
  EXPECT_GT(grid_mse, 10.0 * mse);  // the 5 m grid alone is far from efficient
}

TEST(Mle, TooFewHoveringPointsAreFlagged) {
  const ModelConstants k = default_constants();
  const Vec2 t{700, 900};
  const MleResult r = estimate_target(k, exact_ranges(k, {{300, 300}, {1100, 400}}, t));
  EXPECT_FALSE(r.identifiable);
  EXPECT_NE(r.geometry_warning.find("only 2 hovering point"), std::string::npos)
      << r.geometry_warning;
  // Still the best point: it fits both ranges.
  EXPECT_LT(r.cost, 1e-8);
}

TEST(Mle, CollinearHoveringPointsAreFlaggedAndGiveTheTargetOrItsMirror) {
  const ModelConstants k = default_constants();
  std::vector<Vec2> hs;
  for (int i = 0; i < 5; ++i) hs.push_back({200.0 + 250.0 * i, 500.0});  // on y = 500
  const Vec2 t{700, 900}, mirror{700, 100};
  const MleResult r = estimate_target(k, exact_ranges(k, hs, t));
  EXPECT_FALSE(r.identifiable);
  EXPECT_NE(r.geometry_warning.find("on one line"), std::string::npos) << r.geometry_warning;
  EXPECT_LT(std::min(distance(r.estimate, t), distance(r.estimate, mirror)), 1e-6);
  // A slanted line too, and repeated points count as on a line.
  EXPECT_FALSE(geometry_warning({{0, 0}, {100, 50}, {300, 150}, {-200, -100}}).empty());
  EXPECT_FALSE(geometry_warning({{10, 10}, {10, 10}, {10, 10}}).empty());
  EXPECT_TRUE(geometry_warning({{0, 0}, {100, 50}, {300, 151}}).empty());
}

TEST(Mle, ResidualCostIsTheWeightedSumOfSquares) {
  const ModelConstants k = default_constants();
  const std::vector<RangeMeasurement> ms = {{{100, 200}, 400.0, 0.0}, {{900, 300}, 650.0, 0.0}};
  const Vec2 u{500, 500};
  double expected = 0;
  for (const auto& m : ms) {
    const double d = std::sqrt(k.altitude_sq + std::pow(m.hover_point[0] - u[0], 2) +
                               std::pow(m.hover_point[1] - u[1], 2));
    expected += std::pow(m.range_m - d, 2) / (k.range_noise_coeff * std::pow(m.range_m, 4));
  }
  EXPECT_NEAR(mle_cost(k, ms, u), expected, 1e-12 * expected);
}

TEST(Mle, OneCallWithFiftyMeasurementsIsFast) {
  const ModelConstants k = default_constants();
  const Vec2 target{200, 1300};
  std::vector<Vec2> hs = circle(target, 300.0, 25);
  for (const Vec2& h : circle({700, 800}, 500.0, 25)) hs.push_back(h);
  std::mt19937_64 rng(5);
  const auto ms = measure_ranges(k, hs, target, rng);
  estimate_target(k, ms);  // compiles the residual function of this thread
  const int calls = 20;
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < calls; ++i) EXPECT_TRUE(estimate_target(k, ms).converged);
  const double ms_per_call =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count() /
      calls;
  std::printf("[ info     ] estimate_target, 50 measurements, 1500 m x 1500 m at 5 m: %.3f ms\n",
              ms_per_call);
#if !defined(__SANITIZE_ADDRESS__) && defined(NDEBUG)
  EXPECT_LT(ms_per_call, 10.0);
#endif
}

// ---- Fused estimation (several UAVs) -----------------------------------------------------------

// Exact ranges of UAV k's hovering points, as that UAV's measurements.
UavMeasurements exact_uav_ranges(const ModelConstants& k, const std::vector<Vec2>& hs,
                                 const Vec2& t) {
  return {k.altitude_sq, exact_ranges(k, hs, t)};
}

TEST(FusedMle, NoiseFreeRangesFromTwoAltitudesGiveTheTargetExactly) {
  ModelConstants low = default_constants(), high = default_constants();
  low.altitude_sq = 60.0 * 60.0;
  high.altitude_sq = 250.0 * 250.0;
  // Each UAV alone sees the targets through 2 hovering points (not identifiable); together
  // they locate them, each range at its own altitude.
  const std::vector<Vec2> hs_low = {{300, 300}, {1200, 250}};
  const std::vector<Vec2> hs_high = {{1250, 1200}, {250, 1150}};
  const std::vector<Vec2> targets = {{200, 1300},   {1200, 700}, {612.34, 987.65},
                                     {0.5, 1499.2}, {1499.9, 3}, {0, 0}};
  for (const Vec2& t : targets) {
    const std::vector<UavMeasurements> ms = {exact_uav_ranges(low, hs_low, t),
                                             exact_uav_ranges(high, hs_high, t)};
    const MleResult r = estimate_target_fused(low.scene(), ms, AreaParams{});
    EXPECT_LT(distance(r.estimate, t), 1e-6) << "target " << t[0] << ", " << t[1];
    EXPECT_TRUE(r.converged);
    EXPECT_TRUE(r.identifiable);
    EXPECT_LT(r.cost, 1e-12);
    EXPECT_LT(fused_mle_cost(low.scene(), ms, t), 1e-20);
    // The altitudes matter: the same ranges read at one altitude miss the target (checked
    // inside the area, where the miss is not clipped away by its edge).
    if (t[0] < 100 || t[1] < 100 || t[0] > 1400 || t[1] > 1400) continue;
    std::vector<UavMeasurements> wrong = ms;
    wrong[1].altitude_sq_m2 = low.altitude_sq;
    EXPECT_GT(distance(estimate_target_fused(low.scene(), wrong, AreaParams{}).estimate, t), 1.0);
  }
}

TEST(FusedMle, OneUavIsEstimateTargetBitForBit) {
  const ModelConstants k = default_constants();
  const Vec2 target{200.0, 1300.0};
  std::vector<Vec2> hs = circle({400, 1000}, 350.0, 12);
  std::mt19937_64 rng(11);
  const auto ms = measure_ranges(k, hs, target, rng);
  const MleResult single = estimate_target(k, ms);
  const MleResult fused = estimate_target_fused(k.scene(), {{k.altitude_sq, ms}});
  EXPECT_EQ(fused.estimate, single.estimate);
  EXPECT_EQ(fused.grid_estimate, single.grid_estimate);
  EXPECT_EQ(fused.cost, single.cost);
  EXPECT_EQ(fused.grid_cost, single.grid_cost);
  EXPECT_EQ(fused.iterations, single.iterations);
  EXPECT_EQ(fused_mle_cost(k.scene(), {{k.altitude_sq, ms}}, target), mle_cost(k, ms, target));
  // Split into two "UAVs" at the same altitude: the same measurements in the same order.
  const std::vector<RangeMeasurement> first(ms.begin(), ms.begin() + 5),
      rest(ms.begin() + 5, ms.end());
  const MleResult split =
      estimate_target_fused(k.scene(), {{k.altitude_sq, first}, {k.altitude_sq, rest}});
  EXPECT_EQ(split.estimate, single.estimate);
}

TEST(FusedMle, BadAltitudeAndRangeAreNamed) {
  const ModelConstants k = default_constants();
  const auto ms = exact_ranges(k, {{300, 300}, {1200, 250}, {700, 900}}, {500, 500});
  try {
    estimate_target_fused(k.scene(), {{k.altitude_sq, ms}, {0.0, ms}});
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("UAV 1 has altitude_sq_m2 = 0"), std::string::npos)
        << e.what();
  }
  auto bad = ms;
  bad[1].range_m = -1.0;
  try {
    estimate_target_fused(k.scene(), {{k.altitude_sq, ms}, {k.altitude_sq, bad}});
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("measurement 4 has range"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace isac
