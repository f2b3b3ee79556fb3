#include "isac/problems/model/propulsion.hpp"

#include <cmath>

namespace isac {

double propulsion_power_w(const PropulsionParams& p, double speed_mps) {
  return propulsion_power_from_speed_sq(p, speed_mps * speed_mps, 0.0);
}

double min_propulsion_power_w(const PropulsionParams& p, double vmax_mps, double* argmin) {
  const double inv_phi = (std::sqrt(5.0) - 1.0) / 2.0;
  double lo = 0.0;
  double hi = vmax_mps;
  double c = hi - inv_phi * (hi - lo);
  double d = lo + inv_phi * (hi - lo);
  double pc = propulsion_power_w(p, c);
  double pd = propulsion_power_w(p, d);
  // 200 steps shrink the bracket by 0.618^200, far below double resolution of any vmax.
  for (int i = 0; i < 200 && hi - lo > 1e-12 * (1.0 + hi); ++i) {
    if (pc < pd) {
      hi = d;
      d = c;
      pd = pc;
      c = hi - inv_phi * (hi - lo);
      pc = propulsion_power_w(p, c);
    } else {
      lo = c;
      c = d;
      pc = pd;
      d = lo + inv_phi * (hi - lo);
      pd = propulsion_power_w(p, d);
    }
  }
  double best_v = 0.5 * (lo + hi);
  double best_p = propulsion_power_w(p, best_v);
  // The minimum may sit on an end point (a tiny vmax): compare with both ends explicitly.
  for (double v : {0.0, vmax_mps}) {
    const double pv = propulsion_power_w(p, v);
    if (pv < best_p) {
      best_v = v;
      best_p = pv;
    }
  }
  if (argmin != nullptr) *argmin = best_v;
  return best_p;
}

PropulsionParams charged_propulsion(PropulsionParams power, EnergyCharging charging) {
  if (charging == EnergyCharging::v2) power.parasite_exponent = 2;
  return power;
}

double stage_energy_at_power_j(const UavParams& uav, int n_waypoints, double flight_power_w) {
  const double p_hover = propulsion_power_w(uav.power, 0.0);
  const int n_hover = n_waypoints / uav.mu;
  return uav.flight_s * n_waypoints * flight_power_w + uav.hover_s * n_hover * p_hover;
}

double least_stage_energy_j(const UavParams& uav, int n_waypoints) {
  return stage_energy_at_power_j(uav, n_waypoints, min_propulsion_power_w(uav.power, uav.vmax_mps));
}

int waypoints_affordable_at_power(const UavParams& uav, double flight_power_w, double energy_j) {
  int n = 0;
  while (stage_energy_at_power_j(uav, n + 1, flight_power_w) <= energy_j) ++n;
  return n;
}

}  // namespace isac
