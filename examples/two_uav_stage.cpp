// Two UAVs, two users, two targets: one stage designed by the direct method.
//
// The scenario is the default one with a fleet (problems/scenario/scenario.hpp FleetParams, the
// [[uav]] / [[user]] / [[target]] tables of a TOML scenario): UAV 1 from (100, 100) serves the
// user at (1300, 1200), UAV 2 from (1400, 100) the user at (200, 1300); both sense the targets
// guessed at (1200, 700) and (400, 900), and stay 100 m apart at every time slot.
// first_fleet_stage builds stage 1 (from the bases, all the energy, the guesses) and
// the one stage designer (make_stage_designer, the same as for a single UAV) designs it: every
// UAV's hovering points add to every target's FIM, each UAV's rate goes to its own user,
// J = eta sum_j CRB~_j - (1 - eta) / (U B) sum_u Rbar_u.
#include <cstdio>

#include "isac/design/stage_design.hpp"
#include "isac/problems/model/fleet_stage.hpp"
#include "isac/problems/model/multi_uav_stage_nlp.hpp"

int main() {
  using namespace isac;
  Scenario sc = default_scenario();
  FleetUavParams a, b;
  static_cast<UavParams&>(a) = sc.uav;  // the default UAV: 200 m, 30 m/s, 35 kJ
  static_cast<UavParams&>(b) = sc.uav;
  a.base = {100.0, 100.0}, a.user = 0;
  b.base = {1400.0, 100.0}, b.user = 1;
  sc.fleet.uavs = {a, b};
  sc.fleet.users = {UserParams{{1300.0, 1200.0}, {0.0, 0.0}},
                    UserParams{{200.0, 1300.0}, {0.0, 0.0}}};
  sc.fleet.targets = {TargetParams{{1100.0, 650.0}, {1200.0, 700.0}},
                      TargetParams{{450.0, 950.0}, {400.0, 900.0}}};
  sc.design.min_separation_m = 100.0;

  const MultiUavStage stage = first_fleet_stage(sc);
  const StageDesign d = make_stage_designer("direct")->design(stage);
  std::printf("stage 1, N = %d per UAV: %s, J = %.6g, %.2f s, %d Ipopt iterations\n",
              stage.n_waypoints, d.success ? "success" : d.status.c_str(), d.metrics.objective,
              d.solve_s, d.inner_iterations);
  std::printf("start kept: %s; closest approach %.1f m (separation %.0f m)\n", d.start.c_str(),
              d.metrics.min_distance_m, stage.min_separation_m);
  for (std::size_t u = 0; u < d.paths.size(); ++u) {
    const Vec2& end = d.paths[u].back();
    std::printf("UAV %zu: mean rate %.3f Mbit/s, energy %.0f of %.0f J, ends at (%.0f, %.0f) m\n",
                u + 1, d.metrics.rate_avg_bps[u] / 1e6, d.metrics.energy_j[u],
                stage.energy_budgets_j[u], end[0], end[1]);
  }
  for (std::size_t j = 0; j < d.metrics.crb_m2.size(); ++j) {
    std::printf("target %zu at estimate (%.0f, %.0f) m: CRB~ %.4g m^2\n", j + 1,
                stage.target_estimates[j][0], stage.target_estimates[j][1], d.metrics.crb_m2[j]);
  }
  return d.success ? 0 : 1;
}
