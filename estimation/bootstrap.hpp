// Percentile bootstrap confidence intervals (Efron and Tibshirani, An Introduction to the
// Bootstrap, 1993, ch. 13) for statistics of a sample of n independent records (here: the runs
// of a Monte Carlo point).
//
// Contract
//  - Each of the `resamples` replicates draws n indices uniformly with replacement from
//    [0, n) (std::mt19937_64 seeded with options.seed, one generator for the whole call, so
//    the intervals are a deterministic function of the data and the options) and evaluates
//    every statistic on that index sample. All statistics share the replicates.
//  - The interval of a statistic is [q((1 - c) / 2), q((1 + c) / 2)] of its replicates, q the
//    linearly interpolated empirical quantile (type 7 of Hyndman and Fan), c = confidence.
//  - Undefined (both ends NaN): n < 2 (one run says nothing about its spread) or a replicate
//    that is NaN (e.g. a ratio 0/0). Infinite replicates are ordered like numbers.
//  - Bad options (resamples < 1, confidence outside (0, 1)) throw std::invalid_argument.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

namespace isac {

struct Interval {
  double lo = std::numeric_limits<double>::quiet_NaN();
  double hi = std::numeric_limits<double>::quiet_NaN();
  bool defined() const { return lo == lo && hi == hi; }  // neither end NaN
  bool contains(double x) const { return lo <= x && x <= hi; }
};

struct BootstrapOptions {
  int resamples = 2000;
  double confidence = 0.95;
  std::uint64_t seed = 0x5eed'b007'57a7'15ULL;  // fixed: the same data give the same interval
};

// A statistic of the records whose indices `sample` lists (repeats allowed, size n).
using Statistic = std::function<double(const std::vector<std::size_t>& sample)>;

std::vector<Interval> bootstrap_percentile(std::size_t n, const std::vector<Statistic>& statistics,
                                           const BootstrapOptions& options = {});

// The mean of values[i] over the sample, and the ratio of two such means (the estimator of
// E[num] / E[den] from paired records, e.g. MSE / mean CRB over the same runs).
Statistic mean_of(std::vector<double> values);
Statistic ratio_of_means(std::vector<double> numerator, std::vector<double> denominator);

}  // namespace isac
