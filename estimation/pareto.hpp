// The CRB-rate front of one stage, traced with the constrained designs, beside the
// weighted-sum designs of every objective scaling (`isac pareto`).
//
// Front: the sensing-only design (weighted, eta = 1; the front's low-rate end), then rate-floor
// designs at K - 2 floors evenly spaced between its rate and the comm-only design's (weighted,
// eta = 0; the high-rate end), in increasing order, each warm-started from the previous point's
// path, then the comm-only design. On an exact front the CRB~ does not decrease as the floor
// rises (a design feasible at a higher floor is feasible at a lower one); a local optimum can
// break that, and the test suite checks it does not on the default stage.
//
// Knee: with x = (Rbar - Rbar_sens) / (Rbar_comm - Rbar_sens) and y = (ln CRB~ - ln CRB~_sens) /
// (ln CRB~_comm - ln CRB~_sens), both 0 at the sensing end and 1 at the comm end, the front
// point farthest below the chord y = x (largest x - y): the most rate gained for the least
// relative CRB lost. The log makes it independent of the CRB's units and scale.
#pragma once

#include <string>
#include <vector>

#include "isac/problems/stage.hpp"
#include "isac/solvers/stage_design.hpp"

namespace isac {

struct ParetoPoint {
  std::string kind;             // "front" or "weighted:<scaling>"
  double eta = 0.0;             // weighted points (and the front's ends: 1 and 0); NAN for floors
  double rate_floor_bps = 0.0;  // the floor of a front point (0 at the ends)
  double rate_avg_bps = 0.0;
  double crb_m2 = 0.0;       // CRB~ at the design target estimate (what the design trades)
  double crb_true_m2 = 0.0;  // at the true target, no prior (infinite if singular)
  double energy_j = 0.0;
  bool success = false;
  bool infeasible = false;
  std::string status;
  std::vector<Vec2> waypoints;
};

struct ParetoOptions {
  int points = 9;                 // K: front points including the two ends (>= 2)
  std::vector<double> etas;       // weighted points per scaling (empty: 0, 0.1, ..., 1)
  std::string method = "direct";  // stage designer (make_stage_designer)
  DesignOptions design;
  Vec2 true_target{};  // for crb_true_m2
};

struct ParetoResult {
  std::vector<ParetoPoint> front;     // in increasing rate
  std::vector<ParetoPoint> weighted;  // scaling by scaling, eta increasing
  int knee = -1;                      // index into front (-1: fewer than 3 points)
};

// Throws std::invalid_argument for points < 2, an eta outside [0, 1] or an unknown method.
ParetoResult trace_stage_front(const ModelConstants& k, const StageSetup& setup,
                               const ParetoOptions& options);

// pareto.csv: kind,eta,rate_floor_bps,rate_avg_bps,crb_m2,crb_true_m2,energy_j,success,
// infeasible,knee (front first, then the weighted points).
std::string pareto_csv(const ParetoResult& r);

}  // namespace isac
