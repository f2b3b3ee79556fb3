// `isac check`: the derivative checker on the scenario's problems (stage 1 of any fleet, a
// single UAV being the fleet of one: the direct NLP and the SCA subproblem, from the straight
// start paths), at the start and at seeded random feasible-ish points.
#include <fmt/format.h>

#include <iostream>
#include <limits>
#include <memory>
#include <random>

#include "budget.hpp"
#include "cli_common.hpp"
#include "isac/problems/model/fleet_paths.hpp"
#include "isac/problems/model/fleet_stage.hpp"
#include "isac/problems/model/multi_uav_sca_problem.hpp"
#include "isac/problems/model/multi_uav_stage_nlp.hpp"
#include "isac/problems/nlp/nlp_checker.hpp"

namespace isac::app {

namespace {

constexpr double kMinCheckTolerance = 1e-6;

struct CheckFlags {
  ScenarioFlags scenario;
  int points = 3;
  std::uint64_t seed = 1;
  double tolerance = 1e-5;
};

// A point near the start, inside the bounds, and multipliers of both signs.
std::vector<double> perturbed(const Nlp& nlp, const std::vector<double>& x, std::mt19937_64& rng,
                              double scale) {
  std::vector<double> z = x;
  std::normal_distribution<double> n(0.0, scale);
  for (std::size_t i = 0; i < z.size(); ++i) {
    z[i] = std::clamp(z[i] + n(rng), nlp.x_lower()[i], std::min(nlp.x_upper()[i], 1e6));
  }
  return z;
}

bool check_problem(const std::string& title, const Nlp& nlp, const CheckFlags& f,
                   std::mt19937_64& rng) {
  const CompiledNlp compiled(nlp);
  bool ok = true;
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < f.points; ++k) {
    const std::vector<double> x = k == 0 ? nlp.x_start() : perturbed(nlp, nlp.x_start(), rng, 0.01);
    std::vector<double> lambda(static_cast<std::size_t>(nlp.n_constraints()));
    for (double& l : lambda) l = u(rng);
    std::cout << fmt::format("\n{} ({} variables, {} constraints), point {}{}:\n", title,
                             nlp.n_variables(), nlp.n_constraints(), k,
                             k == 0 ? " (the start)" : " (seeded perturbation)");
    const auto reports = check_nlp(compiled, x, lambda, 1.0, f.tolerance);
    print_reports(std::cout, reports);
    for (const auto& r : reports) ok = ok && r.passed;
  }
  return ok;
}

}  // namespace

Command add_check_command(CLI::App& root) {
  auto f = std::make_shared<CheckFlags>();
  CLI::App* cmd = root.add_subcommand(
      "check", "Derivative checker (finite differences and AutoDiff) on the scenario's problems");
  add_scenario_flags(*cmd, f->scenario);
  cmd->add_option("--points", f->points, "Points per problem, 1 to 100")->check(integer_in(1, 100));
  cmd->add_option("--seed", f->seed, "Seed of the random points, 0 to 2^64 - 1")
      ->check(seed_value());
  // The floor is where a correct derivative still passes: central differences carry truncation
  // and rounding errors, measured up to 3e-8 relative on 25-waypoint stages (isac check --set
  // design.n_stage=25 --points 10 --seed 7), so 1e-15 failed correct derivatives (issue 23);
  // AutoDiff agrees to 1e-13. Above 1 a wrong derivative passes.
  cmd->add_option("--tol", f->tolerance,
                  fmt::format("Relative tolerance against finite differences and AutoDiff, {:g} "
                              "to 1 (below, finite differences fail correct derivatives)",
                              kMinCheckTolerance))
      ->check(number_in(kMinCheckTolerance, 1.0))
      ->capture_default_str();
  cmd->footer(budget_line("check"));
  return {cmd, [f] {
            const Scenario s = load_scenario(f->scenario);
            std::mt19937_64 rng(f->seed);
            const MultiUavStage stage = first_fleet_stage(s);
            const std::vector<std::vector<Vec2>> start = fleet_start_paths(stage, "straight").paths;
            const std::string what =
                stage.uavs.size() == 1 && stage.target_estimates.size() == 1
                    ? std::string()
                    : fmt::format(" ({} UAVs, {} target{}, {})", stage.uavs.size(),
                                  stage.target_estimates.size(),
                                  stage.target_estimates.size() == 1 ? "" : "s",
                                  stage.target_objective);
            const MultiUavStageNlp direct(stage, start);
            const MultiUavScaProblem sca(stage, start);
            bool ok = check_problem("direct P2(1)" + what, direct.nlp(), *f, rng);
            ok = check_problem("SCA subproblem P2'''(1)" + what, sca.subproblem(), *f, rng) && ok;
            std::cout << (ok ? "\nall derivative checks passed\n" : "\nSOME CHECKS FAILED\n");
            return ok ? kExitOk : kExitSolverFailure;
          }};
}

}  // namespace isac::app
