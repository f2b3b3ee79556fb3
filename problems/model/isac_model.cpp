#include "isac/problems/model/isac_model.hpp"

#include <algorithm>
#include <limits>

namespace isac {

SceneConstants SceneConstants::from(const Scenario& s) {
  SceneConstants k;
  k.bandwidth_hz = s.channel.bandwidth_hz;
  k.comm_snr_at_1m = s.comm_snr_at_1m();
  k.gamma = s.sensing_gamma();
  k.range_noise_coeff = s.range_noise_coeff();
  k.flight_s = s.uav.flight_s;
  k.hover_s = s.uav.hover_s;
  k.mu = s.uav.mu;
  k.lx = s.area.lx_m;
  k.ly = s.area.ly_m;
  const double l = std::max(s.area.lx_m, s.area.ly_m);
  k.prior_information = 1.0 / (l * l);
  return k;
}

UavConstants UavConstants::from(const Scenario& s) {
  UavConstants u;
  u.altitude_sq = s.uav.altitude_m * s.uav.altitude_m;
  u.vmax_mps = s.uav.vmax_mps;
  u.user = s.scene.user;
  u.power = s.uav.power;
  u.base = s.uav.base;
  u.energy_j = s.uav.energy_j;
  return u;
}

ModelConstants ModelConstants::from(const Scenario& s) {
  return {SceneConstants::from(s), UavConstants::from(s)};
}

std::vector<int> hover_indices(int n_waypoints, int mu) {
  std::vector<int> idx;
  for (int i = mu; i <= n_waypoints; i += mu) idx.push_back(i - 1);
  return idx;
}

double path_energy_j(const SceneConstants& k, const UavConstants& u, const Vec2& start,
                     const std::vector<Vec2>& waypoints, int n_hover) {
  double e = 0.0;
  Vec2 prev = start;
  for (const Vec2& s : waypoints) {
    const double vx = (s[0] - prev[0]) / k.flight_s;
    const double vy = (s[1] - prev[1]) / k.flight_s;
    e += k.flight_s * propulsion_power_from_speed_sq(u.power, vx * vx + vy * vy, 0.0);
    prev = s;
  }
  return e + k.hover_s * n_hover * u.hover_power_w();
}

double path_energy_j(const ModelConstants& k, const Vec2& start, const std::vector<Vec2>& waypoints,
                     int n_hover) {
  return path_energy_j(k.scene(), k.uav(), start, waypoints, n_hover);
}

double rate_sum_bps(const SceneConstants& k, const UavConstants& u,
                    const std::vector<Vec2>& waypoints) {
  double r = 0.0;
  for (const Vec2& s : waypoints) r += rate_bps(k, u, s[0], s[1]);
  return r;
}

double rate_sum_bps(const ModelConstants& k, const std::vector<Vec2>& waypoints) {
  return rate_sum_bps(k.scene(), k.uav(), waypoints);
}

Fim<double> fim_of_points(const SceneConstants& k, const UavConstants& u,
                          const std::vector<Vec2>& hover_points, const Vec2& target) {
  Fim<double> f;
  for (const Vec2& h : hover_points) {
    f += fim_of_hover_point(k, u, h[0], h[1], target[0], target[1]);
  }
  return f;
}

Fim<double> fim_of_points(const ModelConstants& k, const std::vector<Vec2>& hover_points,
                          const Vec2& target) {
  return fim_of_points(k.scene(), k.uav(), hover_points, target);
}

double reported_crb(const Fim<double>& f) {
  const double det = f.det;
  // Relative to the scale of the entries: below round-off the matrix is singular.
  const double scale = f.a * f.b;
  if (!(det > 1e-12 * scale) || !(scale > 0.0)) return std::numeric_limits<double>::infinity();
  return (f.a + f.b) / det;
}

}  // namespace isac
