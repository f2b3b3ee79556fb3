// A new problem variant in a page: the sensing-optimal stage under a rate floor.
//
//   minimise    CRB~(S)                                  (sensing only, m^2)
//   subject to  Rbar(S) >= R_min                         (the user keeps R_min bit/s on average)
//               speed, box and energy limits of P2(1)    (as in DirectStageNlp)
//
// The model pieces (CRB, rate, energy, speed) come from StageSymbols, so the variant is only
// its objective and its constraints; Ipopt gets exact sparse derivatives without further code.
// Expected on the default scenario (N = 25, E = 35 kJ, estimate (1200, 700)): the CRB stays at
// the sensing-only optimum (0.0531 m^2, whose path already gives 6.54 Mbit/s) while the floor is
// below that, then rises (0.0637 m^2 at 6.6 Mbit/s), and Ipopt reports infeasibility once the
// floor passes the best mean rate a first stage can reach (6.62 Mbit/s, the comm-only optimum).
#include <cstdio>

#include "isac/problems/direct_stage_nlp.hpp"
#include "isac/problems/scenario.hpp"
#include "isac/problems/stage_symbols.hpp"
#include "isac/solvers/ipopt_solver.hpp"

int main() {
  using namespace isac;
  const Scenario sc = default_scenario();
  const ModelConstants k = ModelConstants::from(sc);
  StageSetup setup = first_stage_setup(sc);  // N = 25 from the base, E = 35 kJ
  setup.eta = 1.0;                           // weights of the stage data: CRB only
  const std::vector<Vec2> start = initial_stage_path(k, setup);

  std::printf("rate floor (Mbit/s)   CRB (m^2)    mean rate (Mbit/s)   status\n");
  for (double floor_mbps : {0.0, 6.0, 6.3, 6.5, 6.6, 6.7}) {
    Nlp nlp("crb_with_rate_floor");
    const StageSymbols s(nlp, k, start);
    const expr::Expr rate_floor = nlp.add_parameter("rate_floor", floor_mbps * 1e6);
    nlp.minimize(s.crb());
    for (int i = 0; i < s.n(); ++i) {
      nlp.add_constraint(s.speed_sq(i) / (k.vmax_mps * k.vmax_mps), -kInfinity, 1.0);
    }
    nlp.add_constraint((s.energy() - s.energy_budget()) / kEnergyScaleJ, -kInfinity, 0.0);
    nlp.add_constraint((s.rate_avg() - rate_floor) / 1e6, 0.0, kInfinity, "rate_floor");
    std::vector<double> p = s.parameter_values(setup, stage_data(k, setup));
    p.push_back(floor_mbps * 1e6);
    nlp.p_values() = p;

    const CompiledNlp compiled(nlp);
    const SolveResult r = IpoptSolver({{"obj_scaling_factor", 100.0}}).solve(compiled, {});
    const StageMetrics m = evaluate_stage(k, setup, stage_data(k, setup), s.waypoints(r.x.data()));
    std::printf("%10.1f          %10.4g   %12.4f          %s\n", floor_mbps, m.crb_design_m2,
                m.rate_avg_bps / 1e6, r.status.c_str());
  }
  return 0;
}
