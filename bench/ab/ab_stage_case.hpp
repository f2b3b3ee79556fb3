// Interface of one side of the stage-solve A/B benchmark (bench/ab/ab_stage_bench.cpp): the
// same source, ab_stage_case.cpp, is compiled twice, once against this tree and once against
// the baseline commit's expr/, problems/ and solvers/ with -Disac=isac_base, so that both
// versions of the stage designers live in one program.
//
// Only standard types cross the interface. As in ab_case.hpp there is deliberately no include
// guard around the declaration of ab_design_stage: ab_stage_bench.cpp includes this header
// twice, the second time with `isac` defined as `isac_base`.
#include <array>
#include <string>
#include <vector>

#ifndef ISAC_AB_STAGE_DEFINED
#define ISAC_AB_STAGE_DEFINED
namespace isac_ab {

using Point = std::array<double, 2>;  // Vec2 of both versions

// One stage problem: the scenario is default_scenario() with these three fields changed.
struct StageCase {
  double uav_energy_j = 0.0;  // scenario.uav.energy_j
  int design_n_stage = 0;     // scenario.design.n_stage
  double design_eta = 0.0;    // scenario.design.eta
  // StageSetup
  Point start{};
  int n_waypoints = 0;
  double energy_budget_j = 0.0;
  Point target_estimate{};
  std::vector<Point> earlier_waypoints;
  std::vector<Point> earlier_hover_points;
  double eta = 0.5;
  std::string scaling = "paper";
  double vstr_mps = 20.0;
  std::vector<Point> initial_waypoints;
};

// What the benchmark keeps of a StageDesign.
struct StageOutcome {
  bool success = false;
  bool fell_back = false;
  std::string status;
  double objective = 0.0;  // metrics.objective (exact model)
  bool feasible = false;   // metrics.feasible
  int iterations = 0;
  int inner_iterations = 0;  // Ipopt iterations in total
  double solve_s = 0.0;      // the design's own solve_s
  double wall_s = 0.0;       // around design(), measured by ab_stage_case.cpp
};

}  // namespace isac_ab
#endif

namespace isac {
// Designs the stage with make_stage_designer(method) (default DesignOptions; the designer of
// each method is made once and kept).
isac_ab::StageOutcome ab_design_stage(const std::string& method, const isac_ab::StageCase& c);
}  // namespace isac
