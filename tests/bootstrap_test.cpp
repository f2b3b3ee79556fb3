// The percentile bootstrap: coverage of a known mean at about the stated rate, ratios of means,
// determinism, and the degenerate cases (one record, NaN replicates, bad options).
#include "isac/estimation/bootstrap.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

namespace isac {
namespace {

std::vector<double> normal_sample(std::mt19937_64& rng, int n, double mean, double sd) {
  std::normal_distribution<double> normal(mean, sd);
  std::vector<double> x(n);
  for (double& v : x) v = normal(rng);
  return x;
}

// 400 seeded trials of 40 draws of N(3, 2^2): the 95% interval of the mean must cover 3 in
// about 95% of them. The percentile interval is a little short at n = 40 (its width is that of
// the plug-in standard error, sd/sqrt(n) sqrt((n-1)/n), without the t quantile), so about 93%
// is expected; the band [0.89, 0.98] is about 3.5 standard errors (sqrt(0.07 * 0.93 / 400) =
// 0.013) either side. A CI twice too narrow would cover about 66%, twice too wide 99.99%.
TEST(Bootstrap, CoversAKnownMeanAtAboutTheStatedRate) {
  std::mt19937_64 rng(20261220);
  const int trials = 400;
  int covered = 0;
  for (int t = 0; t < trials; ++t) {
    const std::vector<double> x = normal_sample(rng, 40, 3.0, 2.0);
    const BootstrapOptions o{
        .resamples = 1000, .confidence = 0.95, .seed = static_cast<std::uint64_t>(t)};
    const Interval ci = bootstrap_percentile(x.size(), {mean_of(x)}, o).at(0);
    ASSERT_TRUE(ci.defined());
    ASSERT_LE(ci.lo, ci.hi);
    covered += ci.contains(3.0) ? 1 : 0;
  }
  const double rate = static_cast<double>(covered) / trials;
  EXPECT_GE(rate, 0.89);
  EXPECT_LE(rate, 0.98);
}

// A lower confidence gives a narrower interval inside the wider one, and both contain the
// sample's own statistic.
TEST(Bootstrap, NestedIntervalsAroundTheEstimate) {
  std::mt19937_64 rng(7);
  const std::vector<double> x = normal_sample(rng, 100, -1.0, 0.5);
  double mean = 0;
  for (double v : x) mean += v / 100;
  const Interval wide = bootstrap_percentile(100, {mean_of(x)}, {.confidence = 0.99}).at(0);
  const Interval narrow = bootstrap_percentile(100, {mean_of(x)}, {.confidence = 0.5}).at(0);
  EXPECT_TRUE(narrow.contains(mean));
  EXPECT_LT(wide.lo, narrow.lo);
  EXPECT_GT(wide.hi, narrow.hi);
  // The 95% half-width is about 1.96 sd / sqrt(n) = 0.098.
  const Interval ci = bootstrap_percentile(100, {mean_of(x)}).at(0);
  EXPECT_NEAR((ci.hi - ci.lo) / 2, 1.96 * 0.5 / 10, 0.025);
}

// The ratio of means from paired records: y = 2 x exactly gives the interval [2, 2]; with noise
// the interval covers the ratio of the population means.
TEST(Bootstrap, RatioOfMeans) {
  std::mt19937_64 rng(3);
  const std::vector<double> x = normal_sample(rng, 200, 5.0, 1.0);
  std::vector<double> y2(x.size()), y(x.size());
  std::normal_distribution<double> noise(0.0, 0.5);
  for (std::size_t i = 0; i < x.size(); ++i) {
    y2[i] = 2.0 * x[i];
    y[i] = 1.5 * x[i] + noise(rng);
  }
  const auto cis = bootstrap_percentile(x.size(), {ratio_of_means(y2, x), ratio_of_means(y, x)});
  EXPECT_DOUBLE_EQ(cis[0].lo, 2.0);
  EXPECT_DOUBLE_EQ(cis[0].hi, 2.0);
  EXPECT_TRUE(cis[1].contains(1.5));
  EXPECT_LT(cis[1].hi - cis[1].lo, 0.05);
}

TEST(Bootstrap, DeterministicForTheSameSeedAndDifferentForAnother) {
  std::mt19937_64 rng(1);
  const std::vector<double> x = normal_sample(rng, 30, 0.0, 1.0);
  const Interval a = bootstrap_percentile(30, {mean_of(x)}).at(0);
  const Interval b = bootstrap_percentile(30, {mean_of(x)}).at(0);
  const Interval c = bootstrap_percentile(30, {mean_of(x)}, {.seed = 99}).at(0);
  EXPECT_EQ(a.lo, b.lo);
  EXPECT_EQ(a.hi, b.hi);
  EXPECT_NE(a.lo, c.lo);
}

TEST(Bootstrap, DegenerateCases) {
  // One record: no spread to resample, the interval is undefined (not [x, x]).
  EXPECT_FALSE(bootstrap_percentile(1, {mean_of({4.0})}).at(0).defined());
  EXPECT_FALSE(bootstrap_percentile(0, {mean_of({})}).at(0).defined());
  // All records equal (e.g. every run a failure with the same recorded value): [x, x].
  const Interval same = bootstrap_percentile(5, {mean_of({2, 2, 2, 2, 2})}).at(0);
  EXPECT_EQ(same.lo, 2.0);
  EXPECT_EQ(same.hi, 2.0);
  // A ratio that is 0/0 in some replicates is undefined; infinities are kept.
  EXPECT_FALSE(bootstrap_percentile(3, {ratio_of_means({0, 0, 1}, {0, 0, 1})}).at(0).defined());
  const double inf = std::numeric_limits<double>::infinity();
  const Interval with_inf = bootstrap_percentile(50, {mean_of(std::vector<double>(50, inf))}).at(0);
  EXPECT_EQ(with_inf.lo, inf);
  EXPECT_EQ(with_inf.hi, inf);
  // Bad options.
  EXPECT_THROW(bootstrap_percentile(5, {mean_of({1, 2, 3, 4, 5})}, {.resamples = 0}),
               std::invalid_argument);
  EXPECT_THROW(bootstrap_percentile(5, {mean_of({1, 2, 3, 4, 5})}, {.confidence = 1.0}),
               std::invalid_argument);
}

}  // namespace
}  // namespace isac
