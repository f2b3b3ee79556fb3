// The sensing-optimal stage under a rate floor, with the constrained design method.
//
//   minimise    CRB~(S)                                  (sensing only, m^2)
//   subject to  Rbar(S) >= R_min                         (the user keeps R_min bit/s on average)
//               speed, box and energy limits of P2(1)
//
// design.objective = DesignObjective::rate_floor (MultiUavStage::objective) states this problem for
// every designer: the direct NLP adds the exact floor, SCA the floor on its rate lower bound
// (conservative), and both report a floor they cannot meet as infeasible. Here both run side
// by side. Expected on the default scenario (N = 25, E = 35 kJ, estimate (1200, 700)): the CRB
// stays at the sensing-only optimum (0.0531 m^2, whose path already gives 6.54 Mbit/s) while the
// floor is below that, then rises (0.0637 m^2 at 6.6 Mbit/s), and the design is infeasible once
// the floor passes the best mean rate a first stage can reach (6.62 Mbit/s, the comm-only
// optimum). The same from the command line:
//   isac solve --method direct --set design.objective=rate-floor --set design.rate_floor_bps=6.6e6
#include <cstdio>

#include "isac/design/stage_design.hpp"
#include "isac/problems/model/fleet_stage.hpp"
#include "isac/problems/scenario/scenario.hpp"

int main() {
  using namespace isac;
  // Stage 1 of the default scenario: one UAV (a fleet of one), N = 25 from the base, 35 kJ.
  MultiUavStage stage = first_fleet_stage(default_scenario());
  stage.objective = DesignObjective::rate_floor;

  std::printf("method  rate floor (Mbit/s)  CRB (m^2)   mean rate (Mbit/s)  status\n");
  for (const char* method : {"direct", "sca"}) {
    const auto designer = make_stage_designer(method);
    for (double floor_mbps : {0.0, 6.0, 6.3, 6.5, 6.6, 6.7}) {
      stage.rate_floor_bps = floor_mbps * 1e6;
      const StageDesign d = designer->design(stage);
      std::printf("%-7s %10.1f          %10.4g   %12.4f        %s\n", method, floor_mbps,
                  d.metrics.sensing_m2, d.metrics.rate_mean_bps / 1e6,
                  d.infeasible ? "infeasible" : (d.success ? "ok" : d.status.c_str()));
    }
  }
  return 0;
}
