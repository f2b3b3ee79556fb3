#include "isac/estimation/studies/pareto.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>

#include "isac/estimation/monte_carlo.hpp"
#include "isac/support/parallel.hpp"

namespace isac {
namespace {

void check_options(const ParetoOptions& o) {
  if (o.points < 2) {
    throw std::invalid_argument("pareto: points = " + std::to_string(o.points) +
                                " must be >= 2 (the two ends of the front)");
  }
  if (!(o.end_slack >= 0.0 && o.end_slack <= kMaxEndSlack)) {
    throw std::invalid_argument(
        fmt::format("pareto: end slack = {} must lie in [0, {}] (0: the weighted ends)",
                    o.end_slack, kMaxEndSlack));
  }
  for (double eta : o.etas) {
    if (!(eta >= 0.0 && eta <= 1.0)) {
      throw std::invalid_argument(fmt::format("pareto: eta = {} must lie in [0, 1]", eta));
    }
  }
  const std::vector<DesignObjective> known = pareto_bounds();
  if (o.bounds.empty()) {
    throw std::invalid_argument("pareto: no front asked for; give rate-floor, crb-cap or both");
  }
  for (std::size_t i = 0; i < o.bounds.size(); ++i) {
    const DesignObjective b = o.bounds[i];
    if (std::find(known.begin(), known.end(), b) == known.end()) {
      throw std::invalid_argument(
          fmt::format("pareto: a front of the {} objective has no bound to trace; use rate-floor "
                      "or crb-cap",
                      b));
    }
    if (std::find(o.bounds.begin(), o.bounds.begin() + static_cast<std::ptrdiff_t>(i), b) !=
        o.bounds.begin() + static_cast<std::ptrdiff_t>(i)) {
      throw std::invalid_argument(fmt::format("pareto: front '{}' asked for twice", b));
    }
  }
}

std::vector<double> etas_of(const ParetoOptions& o) {
  if (!o.etas.empty()) return o.etas;
  std::vector<double> etas;
  for (int i = 0; i <= 10; ++i) etas.push_back(i / 10.0);
  return etas;
}

int knee_of(const std::vector<ParetoPoint>& front) {
  if (front.size() < 3) return -1;
  const ParetoPoint& a = front.front();
  const ParetoPoint& b = front.back();
  const double dx = b.rate_avg_bps - a.rate_avg_bps;
  const double dy = std::log(b.crb_m2) - std::log(a.crb_m2);
  if (!(dx > 0.0) || !(dy > 0.0)) return -1;  // no trade-off to have a knee
  int best = -1;
  double gain = -INFINITY;
  for (std::size_t i = 0; i < front.size(); ++i) {
    const double x = (front[i].rate_avg_bps - a.rate_avg_bps) / dx;
    const double y = (std::log(front[i].crb_m2) - std::log(a.crb_m2)) / dy;
    if (x - y > gain) gain = x - y, best = static_cast<int>(i);
  }
  return best;
}

// The K - 2 bounds inside a front, in increasing rate: floors evenly spaced in rate between
// the ends' rates, caps evenly spaced in ln CRB~ between the ends' CRB~ at the design estimate
// (what a cap binds).
std::vector<double> interior_bounds(DesignObjective bound, const ParetoPoint& sensing,
                                    const ParetoPoint& comm, double crb_sensing, double crb_comm,
                                    int points) {
  std::vector<double> values;
  for (int i = 1; i + 1 < points; ++i) {
    const double t = static_cast<double>(i) / (points - 1);
    if (bound == DesignObjective::rate_floor) {
      values.push_back(sensing.rate_avg_bps + (comm.rate_avg_bps - sensing.rate_avg_bps) * t);
    } else {
      values.push_back(
          std::exp(std::log(crb_sensing) + (std::log(crb_comm) - std::log(crb_sensing)) * t));
    }
  }
  return values;
}

// The CRB~ a mission's cap binds at its end: the last stage's, at that stage's estimate.
double final_design_crb(const Scenario& sc, const MissionOptions& m) {
  const MissionResult r = run_mission(sc, m);
  return r.stages.empty() ? r.metrics.crb_sum_m2 : r.stages.back().design.metrics.sensing_m2;
}

// A front point inside the front, before its design: kind, bound and the bound's value.
ParetoPoint inner_point(DesignObjective bound, double value) {
  ParetoPoint p;
  p.kind = "front";
  p.bound = bound;
  p.eta = NAN;
  (bound == DesignObjective::rate_floor ? p.rate_floor_bps : p.crb_cap_m2) = value;
  return p;
}

ParetoFront assemble(DesignObjective bound, ParetoPoint sensing, std::vector<ParetoPoint> inner,
                     ParetoPoint comm) {
  ParetoFront f;
  f.bound = bound;
  sensing.bound = bound;
  comm.bound = bound;
  f.points.push_back(std::move(sensing));
  for (ParetoPoint& p : inner) f.points.push_back(std::move(p));
  f.points.push_back(std::move(comm));
  f.knee = knee_of(f.points);
  return f;
}

// ---- stage scope ------------------------------------------------------------------------------

// A stage's design as a point: R and C of the design (at the design estimates), and the CRB at
// the true targets of this stage's hovering points of every UAV (the stage front designs stage
// 1: no earlier stages), summed over the targets as C is.
void fill_from_design(ParetoPoint& p, const MultiUavStage& stage, const StageDesign& d,
                      const std::vector<Vec2>& true_targets) {
  p.rate_avg_bps = d.metrics.rate_mean_bps;
  p.crb_m2 = d.metrics.sensing_m2;
  p.crb_true_m2 = 0.0;
  for (const Vec2& target : true_targets) {
    Fim<double> fim;
    for (std::size_t u = 0; u < d.paths.size(); ++u) {
      std::vector<Vec2> hovers;
      for (int i : hover_indices(static_cast<int>(d.paths[u].size()), stage.scene.mu))
        hovers.push_back(d.paths[u][i]);
      fim += fim_of_points(stage.scene, stage.uavs[u], hovers, target);
    }
    p.crb_true_m2 += reported_crb(fim);
  }
  p.energy_j = 0.0;
  for (double e : d.metrics.energy_j) p.energy_j += e;
  p.success = d.success;
  p.infeasible = d.infeasible;
  p.status = d.status;
  p.paths = d.paths;
}

// ---- mission scope ----------------------------------------------------------------------------

void fill_from_monte_carlo(ParetoPoint& p, const MonteCarloResult& r) {
  const MonteCarloSummary& s = r.summary;
  p.runs = s.runs;
  p.rate_avg_bps = s.rate_avg_bps_mean;
  p.crb_m2 = s.crb_m2_mean;
  p.crb_true_m2 = s.crb_m2_mean;
  p.energy_j = s.energy_j_mean;
  p.solver_failures = s.solver_failures;
  p.infeasible_runs = s.infeasible_runs;
  p.success = s.solver_failures == 0;
  p.infeasible = s.infeasible_runs > 0;
  double sum = 0.0;
  for (const RunRow& row : r.rows) sum += row.error_sq_m2;
  const double n = static_cast<double>(r.rows.size());
  p.mse_m2 = n > 0 ? sum / n : NAN;
  if (r.rows.size() >= 2) {
    double ss = 0.0;
    for (const RunRow& row : r.rows)
      ss += (row.error_sq_m2 - p.mse_m2) * (row.error_sq_m2 - p.mse_m2);
    const double half = 1.96 * std::sqrt(ss / (n - 1.0)) / std::sqrt(n);
    p.mse_ci_low_m2 = p.mse_m2 - half;
    p.mse_ci_high_m2 = p.mse_m2 + half;
  }
  p.clipped_runs = s.clipped_runs;
  p.gross_error_runs = s.gross_error_runs;
  p.rate_ci = s.rate_avg_bps_mean_ci;
  p.crb_ci = s.crb_m2_mean_ci;
  p.run_rows = r.rows;
  p.status = fmt::format("{} runs, {} with a solver failure, {} missed the bound", s.runs,
                         s.solver_failures, s.infeasible_runs);
}

std::string number(double x) {
  if (std::isnan(x)) return "";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  return fmt::format("{:.10g}", x);
}

// The columns of pareto.csv: name and cell (one definition drives the header and the rows).
struct Column {
  const char* name;
  std::function<std::string(const ParetoResult&, const ParetoPoint&, bool knee)> cell;
};

const std::vector<Column>& columns() {
  static const std::vector<Column> table = {
      {"kind", [](auto&, const ParetoPoint& p, bool) { return p.kind; }},
      {"eta",
       [](auto&, const ParetoPoint& p, bool) {
         return std::isnan(p.eta) ? std::string() : fmt::format("{:.6g}", p.eta);
       }},
      {"rate_floor_bps",
       [](auto&, const ParetoPoint& p, bool) { return number(p.rate_floor_bps); }},
      {"rate_avg_bps", [](auto&, const ParetoPoint& p, bool) { return number(p.rate_avg_bps); }},
      {"crb_m2", [](auto&, const ParetoPoint& p, bool) { return number(p.crb_m2); }},
      {"crb_true_m2", [](auto&, const ParetoPoint& p, bool) { return number(p.crb_true_m2); }},
      {"energy_j", [](auto&, const ParetoPoint& p, bool) { return number(p.energy_j); }},
      {"success",
       [](auto&, const ParetoPoint& p, bool) { return std::string(p.success ? "1" : "0"); }},
      {"infeasible",
       [](auto&, const ParetoPoint& p, bool) { return std::string(p.infeasible ? "1" : "0"); }},
      {"knee", [](auto&, const ParetoPoint&, bool knee) { return std::string(knee ? "1" : "0"); }},
      {"scope", [](const ParetoResult& r, const ParetoPoint&, bool) { return r.scope; }},
      {"bound", [](auto&, const ParetoPoint& p,
                   bool) { return p.bound ? std::string(name_of(*p.bound)) : std::string(); }},
      {"crb_cap_m2", [](auto&, const ParetoPoint& p, bool) { return number(p.crb_cap_m2); }},
      {"runs", [](auto&, const ParetoPoint& p, bool) { return std::to_string(p.runs); }},
      {"mse_m2", [](auto&, const ParetoPoint& p, bool) { return number(p.mse_m2); }},
      {"mse_ci_low_m2", [](auto&, const ParetoPoint& p, bool) { return number(p.mse_ci_low_m2); }},
      {"mse_ci_high_m2",
       [](auto&, const ParetoPoint& p, bool) { return number(p.mse_ci_high_m2); }},
      {"solver_failures",
       [](auto&, const ParetoPoint& p, bool) { return std::to_string(p.solver_failures); }},
      {"infeasible_runs",
       [](auto&, const ParetoPoint& p, bool) { return std::to_string(p.infeasible_runs); }},
      {"rate_ci_low_bps", [](auto&, const ParetoPoint& p, bool) { return number(p.rate_ci.lo); }},
      {"rate_ci_high_bps", [](auto&, const ParetoPoint& p, bool) { return number(p.rate_ci.hi); }},
      {"crb_ci_low_m2", [](auto&, const ParetoPoint& p, bool) { return number(p.crb_ci.lo); }},
      {"crb_ci_high_m2", [](auto&, const ParetoPoint& p, bool) { return number(p.crb_ci.hi); }},
      {"clipped_runs",
       [](auto&, const ParetoPoint& p, bool) { return std::to_string(p.clipped_runs); }},
      {"gross_error_runs",
       [](auto&, const ParetoPoint& p, bool) { return std::to_string(p.gross_error_runs); }},
  };
  return table;
}

}  // namespace

std::vector<DesignObjective> pareto_bounds() {
  return {DesignObjective::rate_floor, DesignObjective::crb_cap};
}

ParetoResult trace_stage_front(const MultiUavStage& stage, const std::vector<Vec2>& true_targets,
                               const ParetoOptions& o) {
  check_options(o);
  if (o.end_slack != 0.0) {
    throw std::invalid_argument(fmt::format(
        "pareto: end slack = {}: the ends of a stage front are the weighted designs at eta 1 "
        "and 0 (the slack is the mission scope's)",
        o.end_slack));
  }
  const auto designer = make_stage_designer(o.method, o.design);
  MultiUavStage weighted = stage;
  weighted.objective = DesignObjective::weighted;
  weighted.scaling = ObjectiveScaling::paper;
  weighted.rate_floor_fraction = 0.0;
  weighted.crb_cap_factor = 0.0;
  const auto design_at = [&](double eta, const std::string& kind, ObjectiveScaling scaling) {
    MultiUavStage s = weighted;
    s.eta = eta;
    s.scaling = scaling;
    ParetoPoint p;
    p.kind = kind;
    p.eta = eta;
    fill_from_design(p, s, designer->design(s), true_targets);
    return p;
  };
  ParetoResult r;
  r.scope = "stage";
  const ParetoPoint sensing = design_at(1.0, "front", ObjectiveScaling::paper);
  const ParetoPoint comm = design_at(0.0, "front", ObjectiveScaling::paper);
  for (const DesignObjective bound : o.bounds) {
    const bool floor = bound == DesignObjective::rate_floor;
    const std::vector<double> values =
        interior_bounds(bound, sensing, comm, sensing.crb_m2, comm.crb_m2, o.points);
    std::vector<ParetoPoint> inner;
    for (double v : values) inner.push_back(inner_point(bound, v));
    // Floors from the comm-only end down, caps from the sensing-only end up: the neighbour's
    // paths then meet the bound (pareto.hpp).
    std::vector<std::vector<Vec2>> previous = floor ? comm.paths : sensing.paths;
    for (std::size_t step = 0; step < inner.size(); ++step) {
      ParetoPoint& p = inner[floor ? inner.size() - 1 - step : step];
      MultiUavStage s = stage;
      s.objective = bound;
      s.rate_floor_bps = p.rate_floor_bps;
      s.rate_floor_fraction = 0.0;
      s.crb_cap_factor = 0.0;
      s.crb_cap_m2 = floor ? stage.crb_cap_m2 : p.crb_cap_m2;
      s.initial_paths = previous;
      fill_from_design(p, s, designer->design(s), true_targets);
      if (!p.infeasible) previous = p.paths;
    }
    r.fronts.push_back(assemble(bound, sensing, std::move(inner), comm));
  }
  for (const ObjectiveScaling scaling : values_of<ObjectiveScaling>()) {
    for (double eta : etas_of(o)) {
      r.weighted.push_back(design_at(eta, fmt::format("weighted:{}", scaling), scaling));
    }
  }
  return r;
}

ParetoResult trace_mission_front(const Scenario& scenario, const MissionOptions& mission,
                                 const ParetoOptions& o) {
  check_options(o);
  if (o.runs < 1) {
    throw std::invalid_argument("pareto: runs = " + std::to_string(o.runs) + " must be >= 1");
  }
  // Points are numbered in the order they are added (the ends, every front's interior, the
  // weighted designs): point i's runs are seeded task_seed(mission.seed, i). A batch of points
  // flies as one pool of runs (run_monte_carlos), so a front of one run a point keeps every
  // worker busy, with the same numbers as one point after another.
  int index = 0;
  std::vector<MonteCarloJob> jobs;
  std::vector<ParetoPoint> pending;
  const auto add_point = [&](Scenario sc, MissionOptions m, ParetoPoint p) {
    m.seed = task_seed(mission.seed, index++);
    m.cache.reset();
    jobs.push_back({std::move(sc), std::move(m), o.runs});
    pending.push_back(std::move(p));
  };
  const auto run_points = [&] {
    const std::vector<MonteCarloResult> results = run_monte_carlos(jobs, o.threads, nullptr);
    std::vector<ParetoPoint> done = std::move(pending);
    for (std::size_t j = 0; j < done.size(); ++j) fill_from_monte_carlo(done[j], results[j]);
    jobs.clear();
    pending.clear();
    return done;
  };
  MissionOptions m = mission;
  // Fail before any mission flies (an unknown method, an unaffordable N_tot).
  m.approach = Approach::tradeoff;
  check_mission(scenario, m);
  // The ends: sensing-only (eta 1) and comm-only (eta 0), or with a slack their lexicographic
  // completions (ParetoOptions::end_slack), as tradeoff missions of a relative cap and floor.
  const auto end_of = [&](bool sensing_end) {
    Scenario sc = scenario;
    sc.design.objective = DesignObjective::weighted;
    sc.design.scaling = ObjectiveScaling::paper;
    sc.design.rate_floor_fraction = 0.0;
    sc.design.crb_cap_factor = 0.0;
    MissionOptions e = m;
    e.approach = sensing_end ? Approach::sensing_only : Approach::comm_only;
    if (o.end_slack > 0.0) {
      e.approach = Approach::tradeoff;
      if (sensing_end) {
        sc.design.objective = DesignObjective::crb_cap;
        sc.design.crb_cap_factor = 1.0 + o.end_slack;
      } else {
        sc.design.objective = DesignObjective::rate_floor;
        sc.design.rate_floor_fraction = 1.0 - o.end_slack;
      }
    }
    return std::make_pair(sc, e);
  };
  const auto [sensing_scenario, sensing_mission] = end_of(true);
  const auto [comm_scenario, comm_mission] = end_of(false);
  ParetoPoint end;
  end.kind = "front";
  end.eta = 1.0;
  add_point(sensing_scenario, sensing_mission, end);
  end.eta = 0.0;
  add_point(comm_scenario, comm_mission, end);
  const std::vector<ParetoPoint> ends = run_points();
  const ParetoPoint& sensing = ends[0];
  const ParetoPoint& comm = ends[1];
  // The caps span the ends' final CRB~ (at the design estimate, what a cap binds; the CRB at
  // the true target can differ by a factor when an estimate is off), from one mission each.
  double crb_sensing = sensing.crb_m2;
  double crb_comm = comm.crb_m2;
  if (std::find(o.bounds.begin(), o.bounds.end(), DesignObjective::crb_cap) != o.bounds.end()) {
    crb_sensing = final_design_crb(sensing_scenario, sensing_mission);
    crb_comm = final_design_crb(comm_scenario, comm_mission);
  }
  std::vector<std::size_t> front_sizes;  // interior points of each bound, in o.bounds' order
  for (const DesignObjective bound : o.bounds) {
    const std::vector<double> values =
        interior_bounds(bound, sensing, comm, crb_sensing, crb_comm, o.points);
    for (double v : values) {
      Scenario sc = scenario;
      sc.design.objective = bound;
      sc.design.rate_floor_fraction = 0.0;  // the point's own bound v, not a relative one
      sc.design.crb_cap_factor = 0.0;
      (bound == DesignObjective::rate_floor ? sc.design.rate_floor_bps : sc.design.crb_cap_m2) = v;
      add_point(sc, m, inner_point(bound, v));
    }
    front_sizes.push_back(values.size());
  }
  for (const ObjectiveScaling scaling : values_of<ObjectiveScaling>()) {
    for (double eta : etas_of(o)) {
      Scenario sc = scenario;
      sc.design.objective = DesignObjective::weighted;
      sc.design.scaling = scaling;
      // The scenario's relative bounds belong to its own objective, not to these.
      sc.design.rate_floor_fraction = 0.0;
      sc.design.crb_cap_factor = 0.0;
      MissionOptions weighted = m;
      weighted.eta = eta;
      ParetoPoint p;
      p.kind = fmt::format("weighted:{}", scaling);
      p.eta = eta;
      add_point(sc, weighted, p);
    }
  }
  std::vector<ParetoPoint> points = run_points();
  ParetoResult r;
  r.scope = "mission";
  auto next = points.begin();
  for (std::size_t b = 0; b < o.bounds.size(); ++b) {
    const auto last = next + static_cast<std::ptrdiff_t>(front_sizes[b]);
    r.fronts.push_back(assemble(
        o.bounds[b], sensing,
        std::vector<ParetoPoint>(std::make_move_iterator(next), std::make_move_iterator(last)),
        comm));
    next = last;
  }
  r.weighted.assign(std::make_move_iterator(next), std::make_move_iterator(points.end()));
  return r;
}

std::vector<std::string> pareto_columns() {
  std::vector<std::string> names;
  for (const Column& c : columns()) names.emplace_back(c.name);
  return names;
}

namespace {

// Every point in pareto.csv's order: the fronts' points, then the weighted ones.
std::vector<const ParetoPoint*> points_in_order(const ParetoResult& r) {
  std::vector<const ParetoPoint*> all;
  for (const ParetoFront& f : r.fronts)
    for (const ParetoPoint& p : f.points) all.push_back(&p);
  for (const ParetoPoint& p : r.weighted) all.push_back(&p);
  return all;
}

}  // namespace

std::string pareto_runs_csv(const ParetoResult& r) {
  std::string out = "point,kind,bound,eta";
  for (const std::string& c : run_columns()) out += "," + c;
  out += '\n';
  // runs_csv's rows after its header line, each prefixed with the point's cells.
  int point = 0;
  for (const ParetoPoint* p : points_in_order(r)) {
    ++point;
    const std::string runs = runs_csv(p->run_rows);
    const std::string prefix =
        fmt::format("{},{},{},{},", point, p->kind, p->bound ? name_of(*p->bound) : "",
                    std::isnan(p->eta) ? std::string() : fmt::format("{:.6g}", p->eta));
    for (std::size_t at = runs.find('\n') + 1; at < runs.size();) {
      const std::size_t end = runs.find('\n', at);
      out += prefix;
      out.append(runs, at, end + 1 - at);
      at = end + 1;
    }
  }
  return out;
}

std::string pareto_csv(const ParetoResult& r) {
  std::string out;
  // One line of cells, comma-separated (appended one by one: GCC 12 warns falsely on
  // `"," + std::string`).
  const auto line = [&](const std::function<std::string(const Column&)>& cell) {
    bool first = true;
    for (const Column& c : columns()) {
      if (!first) out += ',';
      out += cell(c);
      first = false;
    }
    out += '\n';
  };
  line([](const Column& c) { return std::string(c.name); });
  const auto row = [&](const ParetoPoint& p, bool knee) {
    line([&](const Column& c) { return c.cell(r, p, knee); });
  };
  for (const ParetoFront& f : r.fronts) {
    for (std::size_t i = 0; i < f.points.size(); ++i) {
      row(f.points[i], static_cast<int>(i) == f.knee);
    }
  }
  for (const ParetoPoint& p : r.weighted) row(p, false);
  return out;
}

}  // namespace isac
