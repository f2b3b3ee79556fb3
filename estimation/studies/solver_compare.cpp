#include "isac/estimation/studies/solver_compare.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <variant>

#include "isac/design/stage_design.hpp"
#include "isac/problems/model/fleet_paths.hpp"
#include "isac/problems/model/fleet_stage.hpp"
#include "isac/problems/model/multi_uav_stage_nlp.hpp"
#include "isac/problems/testset/problem_set.hpp"
#include "isac/solvers/kkt_certificate.hpp"
#include "isac/solvers/solver_catalog.hpp"
#include "isac/solvers/solver_registry.hpp"

namespace isac {
namespace {

constexpr const char* kSca = "sca";

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& i : items) out += (out.empty() ? "" : ", ") + i;
  return out;
}

CompareRow new_row(const ProblemEntry& e, const std::string& solver, int start) {
  CompareRow row;
  row.problem = e.name;
  row.family = e.family;
  row.solver = solver;
  row.start = start;
  row.f_star = e.f_star;
  return row;
}

bool solved_verdict(const std::string& verdict) {
  return verdict == "strict-local-minimum" || verdict == "first-order-point";
}

// FNV-1a of the name, then k mixed in (splitmix64): a seed per (problem, start).
std::uint64_t start_seed(const std::string& problem, int k) {
  std::uint64_t h = 1469598103934665603ull;
  for (const char c : problem) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
  return h ^ (0x9e3779b97f4a7c15ull * static_cast<std::uint64_t>(k));
}

std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

// The budget as the solver's own option names.
SolverOptions budget_options(const std::string& solver, const CompareOptions& o) {
  SolverOptions s;
  s["max_iterations"] = o.max_evaluations;
  if (solver.rfind("ipopt", 0) == 0) {
    s["max_cpu_time"] = o.time_limit_s;
  } else {
    s["max_time_s"] = o.time_limit_s;
  }
  return s;
}

void finish_row(CompareRow& row, const Certificate& c, double tolerance) {
  row.verdict = c.verdict;
  row.stationarity = c.stationarity;
  if (std::isfinite(row.f_star)) {
    row.relative_error = std::abs(row.objective - row.f_star) / std::max(1.0, std::abs(row.f_star));
  }
  row.solved =
      solved_verdict(c.verdict) && (!std::isfinite(row.f_star) || row.relative_error <= tolerance);
}

// One problem's compiled forms, made once and shared by its solves.
struct Compiled {
  const ProblemEntry* entry = nullptr;
  Nlp nlp;
  std::optional<CompiledNlp> with_hessian;  // for Ipopt and the certificates
  std::optional<CompiledNlp> without_hessian;

  const CompiledNlp& get(bool hessian) {
    if (hessian) {
      if (!with_hessian) with_hessian.emplace(nlp, CompileOptions{.hessian = true});
      return *with_hessian;
    }
    if (!without_hessian) without_hessian.emplace(nlp, CompileOptions{.hessian = false});
    return *without_hessian;
  }
};

CertificateOptions certificate_options(const ProblemEntry& e, const CompareOptions& o) {
  CertificateOptions c;
  c.objective_scale = e.objective_scale;
  c.kkt_tolerance = o.kkt_tolerance;
  return c;
}

CompareRow solver_row(Compiled& p, const std::string& solver, int k, const std::vector<double>& x0,
                      const CompareOptions& o) {
  const ProblemEntry& e = *p.entry;
  CompareRow row = new_row(e, solver, k);
  const std::unique_ptr<NlpSolver> s = make_solver(solver, budget_options(solver, o));
  SolveRequest request;
  request.start.x = x0;
  if (e.stage) {
    request.hints.objective_scale = direct_objective_scale(1.0 / e.objective_scale);
  }
  const SolveResult r = s->solve_request(p.get(s->uses_hessian()), request);
  row.status = r.status;
  row.success = r.success;
  row.objective = r.objective;
  row.max_violation = r.max_violation;
  row.iterations = r.iterations;
  row.evaluations = r.evaluations.objective;
  row.wall_s = r.wall_s;
  if (r.x.size() == x0.size() && std::isfinite(r.objective)) {
    finish_row(row, certify(p.get(true), r, certificate_options(e, o)), o.objective_tolerance);
  } else {
    row.verdict = "not-kkt";
  }
  return row;
}

CompareRow sca_row(Compiled& p, int k, const std::vector<double>& x0, const CompareOptions& o) {
  const ProblemEntry& e = *p.entry;
  CompareRow row = new_row(e, kSca, k);
  row.f_star = e.f_star;
  DesignOptions d;
  d.solver = "ipopt";
  d.solver_options["max_cpu_time"] = o.time_limit_s;
  d.solver_options["max_iterations"] = o.max_evaluations;
  d.starts = {"straight"};
  MultiUavStage stage = *e.stage;
  const MultiUavStageNlp problem(stage, fleet_start_paths(stage, "straight").paths);
  if (k > 0) stage.initial_paths = problem.waypoints(x0);
  const StageDesign design = make_stage_designer(kSca, d)->design(stage);
  row.status = design.status;
  row.success = design.success;
  row.objective = design.metrics.objective;
  row.max_violation = design.metrics.max_relative_violation;
  row.iterations = design.iterations;
  row.evaluations = design.evaluations.objective;
  row.wall_s = design.solve_s;
  const std::vector<double> x = problem.variables(design.paths, stage);
  finish_row(row, certify(p.get(true), x, {}, {}, {}, certificate_options(e, o)),
             o.objective_tolerance);
  return row;
}

// ---- compare.csv: the column table ---------------------------------------------------------

using FieldRef = std::variant<const int*, const double*, const std::string*, const bool*>;

struct Column {
  const char* name;
  FieldRef (*field)(const CompareRow&);
  int digits = 0;  // real fields: significant digits (0: shortest exact)
};

const std::vector<Column>& columns() {
  static const std::vector<Column> table{
      {"problem", [](const CompareRow& r) -> FieldRef { return &r.problem; }},
      {"solver", [](const CompareRow& r) -> FieldRef { return &r.solver; }},
      {"start", [](const CompareRow& r) -> FieldRef { return &r.start; }},
      {"status", [](const CompareRow& r) -> FieldRef { return &r.status; }},
      {"objective", [](const CompareRow& r) -> FieldRef { return &r.objective; }, 12},
      {"verdict", [](const CompareRow& r) -> FieldRef { return &r.verdict; }},
      {"iterations", [](const CompareRow& r) -> FieldRef { return &r.iterations; }},
      {"evaluations", [](const CompareRow& r) -> FieldRef { return &r.evaluations; }},
      {"wall_s", [](const CompareRow& r) -> FieldRef { return &r.wall_s; }, 6},
      {"family", [](const CompareRow& r) -> FieldRef { return &r.family; }},
      {"success", [](const CompareRow& r) -> FieldRef { return &r.success; }},
      {"f_star", [](const CompareRow& r) -> FieldRef { return &r.f_star; }, 12},
      {"relative_error", [](const CompareRow& r) -> FieldRef { return &r.relative_error; }, 4},
      {"stationarity", [](const CompareRow& r) -> FieldRef { return &r.stationarity; }, 4},
      {"max_violation", [](const CompareRow& r) -> FieldRef { return &r.max_violation; }, 4},
      {"solved", [](const CompareRow& r) -> FieldRef { return &r.solved; }},
  };
  return table;
}

std::string csv_text(const std::string& s) {
  std::string clean;
  bool quote = false;
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) {
      clean += ' ';
      continue;
    }
    if (c == ',' || c == '"') quote = true;
    clean += c == '"' ? std::string("\"\"") : std::string(1, c);
  }
  return quote ? "\"" + clean + "\"" : clean;
}

std::string csv_number(double v, int digits) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return digits > 0 ? fmt::format("{:.{}g}", v, digits) : fmt::format("{}", v);
}

}  // namespace

std::vector<std::string> compare_contenders() {
  std::vector<std::string> names = solver_names();
  names.emplace_back(kSca);
  return names;
}

bool compare_is_method(const std::string& contender) { return contender == kSca; }

std::vector<double> compare_start(const std::string& problem, const std::vector<double>& x0,
                                  const std::vector<double>& lower,
                                  const std::vector<double>& upper, int k) {
  std::vector<double> x = x0;
  if (k <= 0) return x;
  std::uint64_t state = start_seed(problem, k);
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double u = static_cast<double>(splitmix64(state) >> 11) * 0x1.0p-53 * 2.0 - 1.0;
    x[i] += 0.1 * std::max(1.0, std::abs(x0[i])) * u;
    x[i] = std::clamp(x[i], lower[i], upper[i]);
  }
  return x;
}

std::vector<CompareRow> run_comparison(const CompareOptions& o,
                                       const std::function<void(const CompareRow&)>& progress) {
  if (o.starts < 1) {
    throw std::invalid_argument(fmt::format("starts = {}: must be at least 1", o.starts));
  }
  if (!(o.kkt_tolerance > 0.0) || !(o.objective_tolerance > 0.0)) {
    throw std::invalid_argument("the tolerances of \"solved\" must be positive");
  }
  if (!(o.time_limit_s > 0.0) || o.max_evaluations < 1) {
    throw std::invalid_argument("the per-solve budget (time limit, evaluations) must be positive");
  }
  std::vector<const ProblemEntry*> problems;
  if (o.problems.empty()) {
    for (const ProblemEntry& e : problem_set()) problems.push_back(&e);
  }
  for (const std::string& name : o.problems) problems.push_back(&problem_set_entry(name));
  const std::vector<std::string> known = compare_contenders();
  std::vector<std::string> contenders = o.solvers;
  if (contenders.empty()) {
    for (const std::string& c : known) {
      if (compare_is_method(c) || solver_available(c)) contenders.push_back(c);
    }
  }
  for (const std::string& c : contenders) {
    if (std::find(known.begin(), known.end(), c) == known.end()) {
      throw std::invalid_argument("unknown solver '" + c + "'; valid: " + join(known));
    }
    if (!compare_is_method(c) && !solver_available(c)) {
      throw std::invalid_argument("solver '" + c +
                                  "' is not in this build (configure with -DISAC_WITH_NLOPT=ON)");
    }
  }

  const bool any = std::any_of(problems.begin(), problems.end(), [&](const ProblemEntry* e) {
    return e->stage || std::any_of(contenders.begin(), contenders.end(),
                                   [](const std::string& c) { return !compare_is_method(c); });
  });
  if (!any) {
    throw std::invalid_argument(
        "nothing to run: the method sca takes the stage problems only, and none is selected");
  }
  std::vector<CompareRow> rows;
  for (const ProblemEntry* e : problems) {
    Compiled p{e, e->build(), std::nullopt, std::nullopt};
    for (int k = 0; k < o.starts; ++k) {
      const std::vector<double> x0 =
          compare_start(e->name, p.nlp.x_start(), p.nlp.x_lower(), p.nlp.x_upper(), k);
      for (const std::string& c : contenders) {
        if (compare_is_method(c) && !e->stage) continue;  // a stage method only
        rows.push_back(compare_is_method(c) ? sca_row(p, k, x0, o) : solver_row(p, c, k, x0, o));
        if (progress) progress(rows.back());
      }
    }
  }
  return rows;
}

const std::vector<std::string>& compare_columns() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const Column& c : columns()) n.emplace_back(c.name);
    return n;
  }();
  return names;
}

std::string compare_csv(const std::vector<CompareRow>& rows) {
  std::string out;
  for (const std::string& name : compare_columns()) out += (out.empty() ? "" : ",") + name;
  out += '\n';
  for (const CompareRow& r : rows) {
    std::string line;
    for (const Column& c : columns()) {
      if (!line.empty()) line += ',';
      const FieldRef f = c.field(r);
      if (const auto* i = std::get_if<const int*>(&f)) {
        line += fmt::format("{}", **i);
      } else if (const auto* d = std::get_if<const double*>(&f)) {
        line += csv_number(**d, c.digits);
      } else if (const auto* b = std::get_if<const bool*>(&f)) {
        line += **b ? "true" : "false";
      } else {
        line += csv_text(*std::get<const std::string*>(f));
      }
    }
    out += line + '\n';
  }
  return out;
}

std::vector<PerformanceProfile> performance_profiles(const std::vector<CompareRow>& rows) {
  std::vector<PerformanceProfile> out;
  std::vector<std::string> families;
  for (const CompareRow& r : rows) {
    if (std::find(families.begin(), families.end(), r.family) == families.end())
      families.push_back(r.family);
  }
  for (const std::string& family : families) {
    std::vector<std::string> solvers;
    std::vector<std::pair<std::string, int>> instances;
    for (const CompareRow& r : rows) {
      if (r.family != family) continue;
      if (std::find(solvers.begin(), solvers.end(), r.solver) == solvers.end())
        solvers.push_back(r.solver);
      const std::pair<std::string, int> inst{r.problem, r.start};
      if (std::find(instances.begin(), instances.end(), inst) == instances.end())
        instances.push_back(inst);
    }
    for (const char* metric : {"wall_s", "evaluations"}) {
      const bool time = std::string(metric) == "wall_s";
      const auto cost = [&](const CompareRow& r) {
        return time ? std::max(r.wall_s, 1e-6) : std::max<double>(r.evaluations, 1.0);
      };
      // The least cost per instance among the solves that solved it.
      std::map<std::pair<std::string, int>, double> best;
      for (const CompareRow& r : rows) {
        if (r.family != family || !r.solved) continue;
        const std::pair<std::string, int> inst{r.problem, r.start};
        const auto it = best.find(inst);
        best[inst] = it == best.end() ? cost(r) : std::min(it->second, cost(r));
      }
      for (const std::string& solver : solvers) {
        std::vector<double> ratios;
        for (const CompareRow& r : rows) {
          if (r.family != family || r.solver != solver || !r.solved) continue;
          ratios.push_back(cost(r) / best.at({r.problem, r.start}));
        }
        std::sort(ratios.begin(), ratios.end());
        PerformanceProfile p{family, metric, solver, static_cast<int>(instances.size()), {}, {}};
        const double n = static_cast<double>(instances.size());
        p.tau.push_back(1.0);
        p.fraction.push_back(0.0);
        for (std::size_t i = 0; i < ratios.size(); ++i) {
          const double tau = std::max(1.0, ratios[i]);
          if (tau > p.tau.back()) {
            p.tau.push_back(tau);
            p.fraction.push_back(p.fraction.back());
          }
          p.fraction.back() = static_cast<double>(i + 1) / n;
        }
        out.push_back(std::move(p));
      }
    }
  }
  return out;
}

std::string profiles_csv(const std::vector<PerformanceProfile>& profiles) {
  std::string out = "family,metric,solver,instances,tau,fraction\n";
  for (const PerformanceProfile& p : profiles) {
    for (std::size_t i = 0; i < p.tau.size(); ++i) {
      out += fmt::format("{},{},{},{},{},{}\n", p.family, p.metric, p.solver, p.instances,
                         csv_number(p.tau[i], 8), csv_number(p.fraction[i], 8));
    }
  }
  return out;
}

}  // namespace isac
