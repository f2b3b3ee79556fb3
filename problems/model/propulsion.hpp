// Rotary-wing propulsion power, eq. (29) of the paper, in plain doubles.
//
//   P(V) = P0 (1 + 3 V^2 / Utip^2)                      blade profile
//        + PI (sqrt(1 + V^4 / (4 v0^4)) - V^2 / (2 v0^2))^(1/2)   induced
//        + 0.5 D0 rho s A V^e                           parasite, e = 3 (eq. 29) or 2
//
// (e = uav.power.parasite_exponent; 2 is the variant of some public code of this system.)
// Reference values (Table I parameters, e = 3): P(0) = P0 + PI = 168.6 W, the minimum is 126.14 W
// at about 10.2 m/s, P(10) = 126.165 W, P(20) = 178.446 W, P(30) = 356.451 W.
// Energy is always checked with this exact P(V) (MODEL.md clarification 5); the expression
// graphs of the optimisation problems use the same template, `propulsion_power_from_speed_sq`.
#pragma once

#include <cmath>

#include "isac/problems/scenario/scenario.hpp"

namespace isac {

// Propulsion power P(V) of eq. (29) as a function of the squared speed v2 = V^2.
// The induced term PI (sqrt(1 + x^2) - x)^(1/2), x = V^2 / (2 v0^2), is computed as
// PI / sqrt(sqrt(1 + x^2) + x): the same number without cancellation at high speed, and
// smooth in v2 everywhere (no sqrt(0) on a derivative path, clarification 5).
template <class T>
T propulsion_power_from_speed_sq(const PropulsionParams& p, const T& v2, double smoothing_mps) {
  using std::pow, std::sqrt;
  const T x = v2 / (2.0 * p.v0 * p.v0);
  const T profile = p.p0 * (1.0 + 3.0 * v2 / (p.utip * p.utip));
  const T induced = p.pi / sqrt(sqrt(1.0 + x * x) + x);
  const double e2 = smoothing_mps * smoothing_mps;
  // V^3 = (V^2)^1.5 has an unbounded second derivative at V = 0 in v2: smoothed as
  // (v2 + e^2)^1.5 - e^3; V^2 = v2 is smooth as it is.
  const T speed_power =
      p.parasite_exponent == 2
          ? v2
          : (smoothing_mps > 0.0 ? T(pow(v2 + e2, 1.5) - e2 * smoothing_mps) : T(pow(v2, 1.5)));
  return profile + induced + 0.5 * p.d0 * p.rho * p.s * p.a * speed_power;
}

// The induced-power factor delta(V) = (sqrt(1 + x^2) - x)^(1/2) of eq. (41), stable form.
inline double induced_factor(const PropulsionParams& p, double v2) {
  const double x = v2 / (2.0 * p.v0 * p.v0);
  return 1.0 / std::sqrt(std::sqrt(1.0 + x * x) + x);
}

// P(V) in W for a speed V >= 0 in m/s.
double propulsion_power_w(const PropulsionParams& p, double speed_mps);

// min over V in [0, vmax_mps] of P(V), in W; the minimising speed (m/s) goes to *argmin when
// argmin is not null. P is unimodal on [0, inf), so a golden-section search finds the minimum.
double min_propulsion_power_w(const PropulsionParams& p, double vmax_mps, double* argmin = nullptr);

// The least energy (J) of a stage of n_waypoints waypoints (MODEL.md clarification 6):
// every segment flown at the power-minimising speed, plus floor(n_waypoints / mu) hovers at P(0).
//   E_min = Tf n min_V P(V) + Th floor(n / mu) P(0)
double least_stage_energy_j(const UavParams& uav, int n_waypoints);

// The propulsion model a flown stage is charged with (uav.energy_charging): the design's
// `power`, or with EnergyCharging::v2 the same with the V^2 parasite term (MODEL.md "The V^2
// variant"). One definition for the mission's charge and the scenario's waypoint budget.
PropulsionParams charged_propulsion(PropulsionParams power, EnergyCharging charging);

// The energy (J) of n_waypoints waypoints with every segment flown at the power flight_power_w
// (W), plus floor(n_waypoints / mu) hovers at P(0): least_stage_energy_j at min_V P(V).
double stage_energy_at_power_j(const UavParams& uav, int n_waypoints, double flight_power_w);

// The most waypoints `energy_j` buys at stage_energy_at_power_j (0 if none): at min_V P(V)
// Algorithm 1's N_lst, at the power of a faster cruise the plan lengths of the mission horizon.
int waypoints_affordable_at_power(const UavParams& uav, double flight_power_w, double energy_j);

}  // namespace isac
