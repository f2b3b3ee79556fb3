#include "isac/estimation/measurements.hpp"

#include <stdexcept>
#include <string>

namespace isac {

double range_noise_sigma_m(double range_noise_coeff, double range_m) {
  return std::sqrt(range_noise_coeff) * range_m * range_m;
}

double range_noise_sigma_m(const ModelConstants& k, double range_m) {
  return range_noise_sigma_m(k.range_noise_coeff, range_m);
}

std::vector<RangeMeasurement> measure_ranges(const ModelConstants& k,
                                             const std::vector<Vec2>& hover_points,
                                             const std::vector<double>& hover_times_s,
                                             const std::vector<Vec2>& target_positions,
                                             std::mt19937_64& rng) {
  if (hover_times_s.size() != hover_points.size() ||
      target_positions.size() != hover_points.size()) {
    throw std::invalid_argument("measure_ranges: " + std::to_string(hover_points.size()) +
                                " hovering points but " + std::to_string(hover_times_s.size()) +
                                " hover times and " + std::to_string(target_positions.size()) +
                                " target positions; give one of each per point");
  }
  std::normal_distribution<double> unit_normal(0.0, 1.0);
  std::vector<RangeMeasurement> out;
  out.reserve(hover_points.size());
  for (std::size_t i = 0; i < hover_points.size(); ++i) {
    const Vec2& h = hover_points[i];
    const Vec2& t = target_positions[i];
    const double d = slant_range(k, h[0], h[1], t[0], t[1]);
    const double sigma = range_noise_sigma_m(k, d);
    out.push_back({h, d + sigma * unit_normal(rng), sigma, hover_times_s[i]});
  }
  return out;
}

std::vector<RangeMeasurement> measure_ranges(const ModelConstants& k,
                                             const std::vector<Vec2>& hover_points,
                                             const std::vector<double>& hover_times_s,
                                             const TargetMotion& target, std::mt19937_64& rng) {
  std::vector<Vec2> at;
  at.reserve(hover_times_s.size());
  for (const double t : hover_times_s) at.push_back(target.at(t));
  return measure_ranges(k, hover_points, hover_times_s, at, rng);
}

std::vector<RangeMeasurement> measure_ranges(const ModelConstants& k,
                                             const std::vector<Vec2>& hover_points,
                                             const Vec2& true_target, std::mt19937_64& rng) {
  return measure_ranges(k, hover_points, std::vector<double>(hover_points.size(), 0.0),
                        TargetMotion{true_target, {0.0, 0.0}}, rng);
}

}  // namespace isac
