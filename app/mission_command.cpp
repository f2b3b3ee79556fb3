// `isac solve` (one stage, the target known to the designer) and `isac mission`.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <memory>

#include "budget.hpp"
#include "cli_common.hpp"
#include "isac/estimation/mission.hpp"
#include "isac/estimation/studies/result_json.hpp"
#include "isac/problems/model/fleet.hpp"
#include "isac/problems/model/fleet_stage.hpp"
#include "isac/problems/model/multi_uav_stage_nlp.hpp"
#include "isac/problems/scenario/scenario_io.hpp"
#include "isac/solvers/kkt_certificate.hpp"
#include "output.hpp"

namespace isac::app {

namespace {

struct SolveFlags {
  ScenarioFlags scenario;
  MissionFlags mission;
  std::string out;
  bool certify = false;
};

struct MissionCommandFlags {
  ScenarioFlags scenario;
  MissionFlags mission;
  int n_total = 0;
  bool quiet = false;
  std::string out = "results/mission";
};

// The energy of every UAV together, J (uav.energy_j for one UAV).
double total_energy_j(const Scenario& s) {
  double total = 0.0;
  for (const FleetUavParams& u : fleet_of(s).uavs) total += u.energy_j;
  return total;
}

// A stage that missed its rate floor or CRB cap fails the run like a solver failure (exit 3);
// the message says which.
int exit_code(const MissionResult& r) {
  return r.solver_failure || r.infeasible_stages > 0 ? kExitSolverFailure : kExitOk;
}

void report_problems(const MissionResult& r) {
  for (const std::string& w : r.warnings) std::cerr << "isac: warning: " << w << "\n";
  for (std::size_t i = 0; i < r.stages.size(); ++i) {
    if (r.stages[i].clipped) continue;  // out of the stage's reach: a warning above
    if (r.stages[i].design.infeasible) {
      std::cerr << "isac: infeasible stage " << i + 1 << ": " << r.stages[i].design.status << "\n";
    } else if (!r.stages[i].design.success) {
      std::cerr << "isac: solver failure in stage " << i + 1 << ": " << r.stages[i].design.status
                << "\n";
    }
  }
}

// The certificate of a stage design on the exact stage NLP P2(m) (whatever the method and
// solver: least-squares multipliers), with the objective scaled to order one at the design as
// the designers scale it for the solver.
struct DesignCertificate {
  Certificate certificate;
  double objective_scale = 1.0;
};

DesignCertificate certify_design(const Scenario& s, const MissionResult& r) {
  const MultiUavStage stage = stage_problems_of(s, r).front();
  const StageDesign& d = r.stages.front().design;
  const MultiUavStageNlp problem(stage, d.paths);
  const CompiledNlp nlp(problem.nlp());
  CertificateOptions o;
  const double magnitude =
      objective_magnitude(objective_weights(stage), d.metrics.sensing_m2, d.metrics.rate_avg_bps);
  if (std::isfinite(magnitude) && magnitude > 0.0) o.objective_scale = 1.0 / magnitude;
  return {certify(nlp, problem.variables(d.paths, stage), {}, {}, {}, o), o.objective_scale};
}

nlohmann::json certificate_json(const DesignCertificate& dc) {
  const Certificate& c = dc.certificate;
  const auto finite_or_null = [](double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
  };
  return {{"verdict", c.verdict},
          {"problem", "direct stage NLP P2(m)"},
          {"stationarity", c.stationarity},
          {"primal_feasibility", c.primal_feasibility},
          {"complementarity", c.complementarity},
          {"dual_feasibility", c.dual_feasibility},
          {"multipliers", c.multipliers_estimated ? "least-squares" : "solver"},
          {"objective_scale", dc.objective_scale},
          {"active_constraints", c.active_constraints},
          {"active_tolerance", c.active_tolerance},
          {"weakly_active", c.weakly_active},
          {"null_space_dimension", c.null_space_dimension},
          // null: the null space is {0} (a vertex), no eigenvalue to report
          {"min_reduced_eigenvalue", finite_or_null(c.min_reduced_eigenvalue)}};
}

}  // namespace

Command add_solve_command(CLI::App& root) {
  auto f = std::make_shared<SolveFlags>();
  CLI::App* cmd = root.add_subcommand(
      "solve",
      "Design one stage from the base: design with scene.target_guess, evaluate with "
      "scene.target");
  add_scenario_flags(*cmd, f->scenario);
  add_mission_flags(*cmd, f->mission, f->scenario, false);
  add_key_flag(*cmd, f->scenario, "--n", "design.n_stage",
               "Waypoints of the stage (default: design.n_stage); energy from uav.energy_j");
  cmd->add_option("--out", f->out, "Write the result (MODEL.md schema) to this JSON file")
      ->check(non_empty_path());
  cmd->add_flag("--certify", f->certify,
                "Certify the design on the exact stage NLP: scaled KKT residuals and the reduced "
                "Hessian (verdict strict-local-minimum, first-order-point or not-kkt); result.json "
                "gets it as `certificate`");
  cmd->footer(budget_line("solve"));
  return {cmd, [f] {
            const Scenario s = load_scenario(f->scenario);
            MissionOptions o = mission_options(s, f->mission);
            o.approach = Approach::one_stage;
            o.total_waypoints = s.design.n_stage;
            const bool n_given =
                std::any_of(f->scenario.key_flags.begin(), f->scenario.key_flags.end(),
                            [](const KeyFlag& k) { return k.flag == "--n"; });
            check_mission_flags(s, o, n_given ? "--n" : "design.n_stage (the default of --n)");
            const MissionResult r = run_mission(s, o);
            const StageDesign& d = r.stages.front().design;
            std::cout << fmt::format(
                "{} on {} waypoints ({}): {}\n"
                "  CRB {:.6g} m^2 (design estimate {:.6g} m^2), mean rate {:.6g} bit/s\n"
                "  energy {:.1f} of {:.1f} J, {} iterations ({} {}), {:.3f} s\n",
                d.method, r.metrics.waypoints,
                s.design.objective == DesignObjective::rate_floor
                    ? fmt::format("rate floor {:.6g} bit/s", s.design.rate_floor_bps)
                : s.design.objective == DesignObjective::crb_cap
                    ? fmt::format("CRB cap {:.6g} m^2", s.design.crb_cap_m2)
                    : fmt::format("eta {}", r.eta),
                d.status, r.metrics.crb_sum_m2, d.metrics.sensing_m2, r.metrics.rate_mean_bps,
                r.metrics.energy_j, total_energy_j(s), d.iterations, d.inner_iterations, r.solver,
                d.solve_s);
            nlohmann::json json = mission_to_json(r, s);
            if (f->certify) {
              const DesignCertificate c = certify_design(s, r);
              std::cout << "  certificate: " << describe(c.certificate) << "\n";
              json["certificate"] = certificate_json(c);
            }
            if (!f->out.empty()) write_file_atomically(f->out, json.dump(2) + "\n");
            report_problems(r);
            return exit_code(r);
          }};
}

Command add_mission_command(CLI::App& root) {
  auto f = std::make_shared<MissionCommandFlags>();
  CLI::App* cmd = root.add_subcommand(
      "mission",
      "Fly one multi-stage mission (Algorithm 1, each stage designed with the rest of the "
      "mission unless design.horizon = stage) or a benchmark approach");
  add_scenario_flags(*cmd, f->scenario);
  add_mission_flags(*cmd, f->mission, f->scenario, true);
  cmd->add_option("--n-total", f->n_total,
                  fmt::format("Total waypoints N_tot, 0 to {} (default 0: as many as the energy "
                              "allows)",
                              kMaxMissionWaypoints))
      ->check(integer_in(0, kMaxMissionWaypoints));
  cmd->add_flag("--quiet", f->quiet, "No progress on stderr (default: a line per stage)");
  cmd->add_option("--out", f->out, "Output folder: result.json, trajectory.csv, trajectory.png")
      ->check(non_empty_path())
      ->capture_default_str();
  cmd->footer(budget_line("mission"));
  return {
      cmd, [f] {
        const Scenario s = load_scenario(f->scenario);
        MissionOptions o = mission_options(s, f->mission);
        o.total_waypoints = f->n_total;
        check_mission_flags(s, o, "--n-total");
        if (!f->quiet) {
          o.on_stage = [total = total_energy_j(s)](const StageRecord& st, int number,
                                                   const std::vector<double>& left_j) {
            double left = 0.0;
            std::string each;
            for (std::size_t u = 0; u < left_j.size(); ++u) {
              left += left_j[u];
              each += fmt::format("{}{:.1f}", u ? ", " : "", left_j[u]);
            }
            std::cerr << fmt::format(
                "mission: stage {} flown ({} waypoints, {} hovering points{}, {:.3f} s), "
                "{:.1f} of {:.1f} J left{}\n",
                number, st.waypoints, st.hover_points, left_j.size() > 1 ? " per UAV" : "",
                st.design.solve_s, left, total,
                left_j.size() > 1 ? " (per UAV: " + each + ")" : std::string());
          };
        }
        const MissionResult r = run_mission(s, o);
        const std::filesystem::path dir(f->out);
        ResultFiles files({dir / "result.json", dir / "trajectory.csv", dir / "trajectory.png"});
        files.write(dir / "result.json", mission_to_json(r, s).dump(2) + "\n");
        files.write(dir / "trajectory.csv", trajectory_csv(r));
        plot_mission(r, s, dir / "trajectory.png");
        files.commit();
        std::cout << mission_summary(r) << "\n  results in " << dir.string() << "/\n";
        report_problems(r);
        return exit_code(r);
      }};
}

}  // namespace isac::app
