// `isac solve` (one stage, the target known to the designer) and `isac mission`.
#include <fmt/format.h>

#include <cmath>
#include <iostream>
#include <memory>

#include "cli_common.hpp"
#include "isac/estimation/result_json.hpp"
#include "isac/problems/direct_stage_nlp.hpp"
#include "isac/solvers/kkt_certificate.hpp"
#include "output.hpp"

namespace isac::app {

namespace {

struct SolveFlags {
  ScenarioFlags scenario;
  MissionFlags mission;
  int n = 0;
  std::string out;
  bool certify = false;
};

struct MissionCommandFlags {
  ScenarioFlags scenario;
  MissionFlags mission;
  int n_total = 0;
  std::string out = "results/mission";
};

int exit_code(const MissionResult& r) { return r.solver_failure ? kExitSolverFailure : kExitOk; }

void report_problems(const MissionResult& r) {
  for (const std::string& w : r.warnings) std::cerr << "isac: warning: " << w << "\n";
  for (std::size_t i = 0; i < r.stages.size(); ++i) {
    if (!r.stages[i].design.success) {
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
  const StageSetup setup = stage_setups_of(s, r).front();
  const ModelConstants k = ModelConstants::from(s);
  const StageDesign& d = r.stages.front().design;
  const DirectStageNlp problem(k, setup, d.waypoints);
  const CompiledNlp nlp(problem.nlp());
  CertificateOptions o;
  const double magnitude = objective_magnitude(stage_data(k, setup).weights, d.metrics);
  if (std::isfinite(magnitude) && magnitude > 0.0) o.objective_scale = 1.0 / magnitude;
  return {certify(nlp, problem.variables(d.waypoints), {}, {}, {}, o), o.objective_scale};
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
  add_mission_flags(*cmd, f->mission, false);
  cmd->add_option("--n", f->n, "Waypoints (default: design.n_stage); energy from uav.energy_j")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--out", f->out, "Write the result (MODEL.md schema) to this JSON file");
  cmd->add_flag("--certify", f->certify,
                "Certify the design on the exact stage NLP: scaled KKT residuals and the reduced "
                "Hessian (verdict strict-local-minimum, first-order-point or not-kkt); result.json "
                "gets it as `certificate`");
  return {cmd, [f] {
            const Scenario s = load_scenario(f->scenario);
            MissionOptions o = mission_options(s, f->mission);
            o.approach = "one-stage";
            o.total_waypoints = f->n > 0 ? f->n : s.design.n_stage;
            const MissionResult r = run_mission(s, o);
            const StageDesign& d = r.stages.front().design;
            std::cout << fmt::format(
                "{} on {} waypoints (eta {}): {}\n"
                "  CRB {:.6g} m^2 (design estimate {:.6g} m^2), mean rate {:.6g} bit/s\n"
                "  energy {:.1f} of {:.1f} J, {} iterations ({} {}), {:.3f} s\n",
                d.method, r.waypoints.size(), r.eta, d.status, r.metrics.crb_m2,
                d.metrics.crb_design_m2, r.metrics.rate_avg_bps, r.metrics.energy_j, s.uav.energy_j,
                d.iterations, d.inner_iterations, r.solver, d.solve_s);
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
      "mission", "Fly one multi-stage mission (Algorithm 1) or a benchmark approach");
  add_scenario_flags(*cmd, f->scenario);
  add_mission_flags(*cmd, f->mission, true);
  cmd->add_option("--n-total", f->n_total,
                  "Total waypoints N_tot (default 0: as many as the energy allows)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--out", f->out, "Output folder: result.json, trajectory.csv, trajectory.png")
      ->capture_default_str();
  return {cmd, [f] {
            const Scenario s = load_scenario(f->scenario);
            MissionOptions o = mission_options(s, f->mission);
            o.total_waypoints = f->n_total;
            const MissionResult r = run_mission(s, o);
            const std::filesystem::path dir(f->out);
            write_file_atomically(dir / "result.json", mission_to_json(r, s).dump(2) + "\n");
            write_file_atomically(dir / "trajectory.csv", trajectory_csv(r));
            plot_mission(r, s, dir / "trajectory.png");
            std::cout << mission_summary(r) << "\n  results in " << dir.string() << "/\n";
            report_problems(r);
            return exit_code(r);
          }};
}

}  // namespace isac::app
