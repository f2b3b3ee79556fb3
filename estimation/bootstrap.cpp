#include "isac/estimation/bootstrap.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

namespace isac {

namespace {

// Type-7 quantile of sorted values: interpolates between the order statistics around
// p (n - 1).
double quantile(const std::vector<double>& sorted, double p) {
  const double h = p * static_cast<double>(sorted.size() - 1);
  const auto below = static_cast<std::size_t>(std::floor(h));
  const std::size_t above = std::min(below + 1, sorted.size() - 1);
  const double t = h - static_cast<double>(below);
  if (t == 0.0 || sorted[below] == sorted[above]) return sorted[below];  // also inf == inf
  return sorted[below] + t * (sorted[above] - sorted[below]);
}

}  // namespace

std::vector<Interval> bootstrap_percentile(std::size_t n, const std::vector<Statistic>& statistics,
                                           const BootstrapOptions& options) {
  if (options.resamples < 1) {
    throw std::invalid_argument("bootstrap: resamples = " + std::to_string(options.resamples) +
                                " must be >= 1");
  }
  if (!(options.confidence > 0.0 && options.confidence < 1.0)) {
    throw std::invalid_argument("bootstrap: confidence = " + std::to_string(options.confidence) +
                                " must lie in (0, 1)");
  }
  std::vector<Interval> out(statistics.size());
  if (n < 2) return out;
  std::mt19937_64 rng(options.seed);
  std::uniform_int_distribution<std::size_t> pick(0, n - 1);
  std::vector<std::vector<double>> replicates(statistics.size());
  for (auto& r : replicates) r.reserve(static_cast<std::size_t>(options.resamples));
  std::vector<std::size_t> sample(n);
  for (int b = 0; b < options.resamples; ++b) {
    for (std::size_t& i : sample) i = pick(rng);
    for (std::size_t s = 0; s < statistics.size(); ++s) {
      replicates[s].push_back(statistics[s](sample));
    }
  }
  const double tail = (1.0 - options.confidence) / 2.0;
  for (std::size_t s = 0; s < statistics.size(); ++s) {
    std::vector<double>& r = replicates[s];
    if (std::any_of(r.begin(), r.end(), [](double x) { return std::isnan(x); })) continue;
    std::sort(r.begin(), r.end());
    out[s] = {quantile(r, tail), quantile(r, 1.0 - tail)};
  }
  return out;
}

Statistic mean_of(std::vector<double> values) {
  return [v = std::move(values)](const std::vector<std::size_t>& sample) {
    double sum = 0.0;
    for (const std::size_t i : sample) sum += v.at(i);
    return sum / static_cast<double>(sample.size());
  };
}

Statistic ratio_of_means(std::vector<double> numerator, std::vector<double> denominator) {
  return [num = std::move(numerator),
          den = std::move(denominator)](const std::vector<std::size_t>& sample) {
    double a = 0.0, b = 0.0;
    for (const std::size_t i : sample) {
      a += num.at(i);
      b += den.at(i);
    }
    return a / b;  // the 1/n cancels
  };
}

}  // namespace isac
