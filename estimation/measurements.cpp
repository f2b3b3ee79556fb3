#include "isac/estimation/measurements.hpp"

namespace isac {

double range_noise_sigma_m(const ModelConstants& k, double range_m) {
  return std::sqrt(k.range_noise_coeff) * range_m * range_m;
}

std::vector<RangeMeasurement> measure_ranges(const ModelConstants& k,
                                             const std::vector<Vec2>& hover_points,
                                             const Vec2& true_target, std::mt19937_64& rng) {
  std::normal_distribution<double> unit_normal(0.0, 1.0);
  std::vector<RangeMeasurement> out;
  out.reserve(hover_points.size());
  for (const Vec2& h : hover_points) {
    const double d = slant_range(k, h[0], h[1], true_target[0], true_target[1]);
    const double sigma = range_noise_sigma_m(k, d);
    out.push_back({h, d + sigma * unit_normal(rng), sigma});
  }
  return out;
}

}  // namespace isac
