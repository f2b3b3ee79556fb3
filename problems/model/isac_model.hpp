// The ISAC-UAV model, written once for numbers and for expressions.
//
// Every formula is a template on the scalar T: with T = double it evaluates a trajectory
// (metrics, feasibility), with T = expr::Expr it builds the graphs that the optimisation
// problems differentiate. There is no second hand-written copy that can drift.
//
// Units: positions m, speeds m/s, powers W, energies J, rates bit/s, CRB m^2.
// Equation numbers are those of ../shared/paper/isac-from-the-sky.tex; "clarification k"
// refers to ../shared/MODEL.md.
#pragma once

#include <cmath>
#include <vector>

#include "isac/problems/model/propulsion.hpp"
#include "isac/problems/scenario/scenario.hpp"

namespace isac {

// The numbers the formulas need, derived once from a (validated) Scenario, in two parts: what
// every UAV of the scene shares (the channel and the signal, the time slots, the area and the
// target prior) and what is one UAV's own (altitude, speed limit, propulsion, base, battery and
// the user it serves). A scene with several UAVs has one SceneConstants and a UavConstants per
// UAV; the model formulas take the parts they need.
struct SceneConstants {
  double bandwidth_hz = 0.0;       // B
  double comm_snr_at_1m = 0.0;     // P alpha0 / sigma0^2 (SNR at 1 m), m^2
  double gamma = 0.0;              // P Gp beta0 / (a sigma0^2), m^2 (eqs. 23-25)
  double range_noise_coeff = 0.0;  // sigma_k^2 = coeff d_k^4 (eq. 19), 1/m^2
  // The time slots, common to all UAVs (they fly in step: waypoint n of every UAV at the
  // same time): Tf between waypoints, Th at every mu-th waypoint.
  double flight_s = 0.0;  // Tf
  double hover_s = 0.0;   // Th
  int mu = 1;
  double lx = 0.0, ly = 0.0;
  double prior_information = 0.0;  // 1 / L^2, L = max(Lx, Ly) (clarification 10), 1/m^2

  static SceneConstants from(const Scenario& s);

  // Every field, for the keys of the design and compiled-problem caches
  // (design/design_cache.hpp): one list beside the fields, so a new field is keyed where it
  // is declared (the static_assert below fails until it is listed).
  template <class F>
  void for_each_field(F&& f) const {
    for (double v : {bandwidth_hz, comm_snr_at_1m, gamma, range_noise_coeff, flight_s, hover_s,
                     static_cast<double>(mu), lx, ly, prior_information}) {
      f(v);
    }
  }
};
static_assert(sizeof(SceneConstants) == 10 * sizeof(double),
              "SceneConstants gained a field: list it in SceneConstants::for_each_field");

struct UavConstants {
  double altitude_sq = 0.0;  // H^2, m^2
  double vmax_mps = 0.0;
  Vec2 user{};  // the user this UAV serves, m
  PropulsionParams power;
  // Smoothing of V^3 = (V^2)^(3/2) in the optimisation graphs (clarification 5): the graphs
  // use ((V^2 + eps^2)^(3/2) - eps^3), an upper bound of V^3 with finite second derivatives
  // at V = 0; exact energy checks use eps = 0.
  double cubic_smoothing_mps = 1e-3;
  // The mission's data of this UAV (its first stage starts there with all of it). A stage
  // problem takes its start and budget from its MultiUavStage, so stage designs do not depend on
  // them.
  Vec2 base{};            // m
  double energy_j = 0.0;  // E_tot, J

  // The scenario's (one) UAV.
  static UavConstants from(const Scenario& s);
  double hover_power_w() const { return power.p0 + power.pi; }  // P(0)

  // The fields that shape a stage design, for the cache keys (see SceneConstants): all but
  // base and energy_j, which a stage takes from its MultiUavStage (starts, budgets), so designs of
  // UAVs that differ only there are the same.
  template <class F>
  void for_each_design_field(F&& f) const {
    for (double v : {altitude_sq, vmax_mps, user[0], user[1], cubic_smoothing_mps}) f(v);
    power.for_each_field(f);
  }
};
static_assert(sizeof(UavConstants) == 8 * sizeof(double) + sizeof(PropulsionParams),
              "UavConstants gained a field: list it in UavConstants::for_each_design_field (or "
              "say there why a design does not depend on it)");

// The single-UAV model: the scene and its one UAV, with the fields of both at hand (k.user,
// k.flight_s). Pass k.scene() and k.uav() where a formula takes the parts.
struct ModelConstants : SceneConstants, UavConstants {
  ModelConstants() = default;
  ModelConstants(const SceneConstants& scene, const UavConstants& uav)
      : SceneConstants(scene), UavConstants(uav) {}

  static ModelConstants from(const Scenario& s);
  const SceneConstants& scene() const { return *this; }
  const UavConstants& uav() const { return *this; }
};

// Rate at a waypoint of UAV `u` to its user, eq. (6):
//   B log2(1 + P alpha0 / (sigma0^2 (H^2 + ||s - c||^2))), bit/s.
template <class T>
T rate_bps(const SceneConstants& k, const UavConstants& u, const T& x, const T& y) {
  using std::log2;
  const T dist_sq = (x - u.user[0]) * (x - u.user[0]) + (y - u.user[1]) * (y - u.user[1]);
  return k.bandwidth_hz * log2(1.0 + k.comm_snr_at_1m / (u.altitude_sq + dist_sq));
}
template <class T>
T rate_bps(const ModelConstants& k, const T& x, const T& y) {
  return rate_bps(k.scene(), k.uav(), x, y);
}

// The 2x2 Fisher information of the target position, eqs. (22)-(25):
//   [a c; c b] = sum_k w_k [dx^2, dx dy; dx dy, dy^2],  w_k = gamma / d_k^6 + 8 / d_k^4,
// with its determinant `det` = a b - c^2 accumulated alongside. Computed as a b - c^2, the
// determinant of one point's rank-1 information plus the weak prior is the difference of two
// nearly equal numbers (w^2 dx^2 dy^2 each, with a true difference of order prior * w |v|^2):
// rounding dominated it, so the CRB and its derivatives were noise whenever a stage held a
// single hovering point (n_stage < 2 mu), and `isac check` failed on valid settings. The sum
// rule det(F + G) = det F + det G + a_F b_G + b_F a_G - 2 c_F c_G is exact, gives 0 for a
// single point and p (a + b) + p^2 for a point plus the prior p I, without cancellation.
template <class T>
struct Fim {
  T a = T(0.0), b = T(0.0), c = T(0.0);
  T det = T(0.0);  // a b - c^2
  Fim& operator+=(const Fim& o) {
    det = det + o.det + (a * o.b + b * o.a - T(2.0) * (c * o.c));
    a += o.a, b += o.b, c += o.c;
    return *this;
  }
};

// Information of one hovering point (x, y) of UAV `u` about a target at (tx, ty).
template <class T, class U>
Fim<T> fim_of_hover_point(const SceneConstants& k, const UavConstants& u, const T& x, const T& y,
                          const U& tx, const U& ty) {
  const T dx = x - tx;
  const T dy = y - ty;
  const T d2 = u.altitude_sq + dx * dx + dy * dy;  // d_k^2
  const T d4 = d2 * d2;
  const T w = k.gamma / (d4 * d2) + 8.0 / d4;
  return {w * (dx * dx), w * (dy * dy), w * (dx * dy)};
}
template <class T, class U>
Fim<T> fim_of_hover_point(const ModelConstants& k, const T& x, const T& y, const U& tx,
                          const U& ty) {
  return fim_of_hover_point(k.scene(), k.uav(), x, y, tx, ty);
}

// w F (the determinant scales by w^2): a weighted term of a mean FIM (robust designs).
template <class T>
Fim<T> scaled(const Fim<T>& f, double w) {
  return {f.a * w, f.b * w, f.c * w, f.det * (w * w)};
}

// CRB_x + CRB_y = (a + b) / (a b - c^2), eq. (28), m^2 (the determinant as accumulated).
template <class T>
T crb_of_fim(const Fim<T>& f) {
  return (f.a + f.b) / f.det;
}

// The FIM with the weak design prior I / L^2 of clarification 10 added.
template <class T>
Fim<T> with_design_prior(const SceneConstants& k, Fim<T> f) {
  Fim<T> prior;
  prior.a = prior.b = T(k.prior_information);
  prior.det = T(k.prior_information * k.prior_information);
  f += prior;
  return f;
}

// ---- Evaluation with numbers ---------------------------------------------------------------

// Hovering points of a path of n waypoints counted from 1: waypoints mu, 2 mu, ... (eq. 2).
// Returns 0-based indices into the path.
std::vector<int> hover_indices(int n_waypoints, int mu);

// Flight energy of a path of UAV `u` from `start` through `waypoints` with `n_hover` hovers,
// exact P(V):   Tf sum_n P(||s(n) - s(n-1)|| / Tf) + Th n_hover P(0), J.
double path_energy_j(const SceneConstants& k, const UavConstants& u, const Vec2& start,
                     const std::vector<Vec2>& waypoints, int n_hover);
double path_energy_j(const ModelConstants& k, const Vec2& start, const std::vector<Vec2>& waypoints,
                     int n_hover);

// Sum of R(n) over the waypoints of UAV `u`, bit/s (divide by the count for the mean rate).
double rate_sum_bps(const SceneConstants& k, const UavConstants& u,
                    const std::vector<Vec2>& waypoints);
double rate_sum_bps(const ModelConstants& k, const std::vector<Vec2>& waypoints);

// FIM of hovering points of UAV `u` about a target (no prior).
Fim<double> fim_of_points(const SceneConstants& k, const UavConstants& u,
                          const std::vector<Vec2>& hover_points, const Vec2& target);
Fim<double> fim_of_points(const ModelConstants& k, const std::vector<Vec2>& hover_points,
                          const Vec2& target);

// CRB without prior: +infinity when the FIM is singular (fewer than three points, or all in
// line with the target), as clarification 10 asks of reported CRBs.
double reported_crb(const Fim<double>& f);

}  // namespace isac
