#include "isac/estimation/pareto.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace isac {
namespace {

ParetoPoint point_of(const ModelConstants& k, const StageSetup& setup, const StageDesign& d,
                     const ParetoOptions& o, std::string kind) {
  ParetoPoint p;
  p.kind = std::move(kind);
  p.rate_avg_bps = d.metrics.rate_avg_bps;
  p.crb_m2 = d.metrics.crb_design_m2;
  std::vector<Vec2> hovers = setup.earlier_hover_points;
  for (int i : hover_indices(static_cast<int>(d.waypoints.size()), k.mu)) {
    hovers.push_back(d.waypoints[i]);
  }
  p.crb_true_m2 = reported_crb(fim_of_points(k, hovers, o.true_target));
  p.energy_j = d.metrics.energy_j;
  p.success = d.success;
  p.infeasible = d.infeasible;
  p.status = d.status;
  p.waypoints = d.waypoints;
  return p;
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

}  // namespace

ParetoResult trace_stage_front(const ModelConstants& k, const StageSetup& setup,
                               const ParetoOptions& o) {
  if (o.points < 2) {
    throw std::invalid_argument("pareto: points = " + std::to_string(o.points) +
                                " must be >= 2 (the two ends of the front)");
  }
  std::vector<double> etas = o.etas;
  if (etas.empty()) {
    for (int i = 0; i <= 10; ++i) etas.push_back(i / 10.0);
  }
  for (double eta : etas) {
    if (!(eta >= 0.0 && eta <= 1.0)) {
      throw std::invalid_argument(fmt::format("pareto: eta = {} must lie in [0, 1]", eta));
    }
  }
  const auto designer = make_stage_designer(o.method, o.design);
  StageSetup weighted = setup;
  weighted.objective = "weighted";
  weighted.scaling = "paper";
  const auto design_at = [&](double eta, const std::string& kind, const std::string& scaling) {
    StageSetup s = weighted;
    s.eta = eta;
    s.scaling = scaling;
    ParetoPoint p = point_of(k, s, designer->design(k, s), o, kind);
    p.eta = eta;
    return p;
  };
  ParetoResult r;
  const ParetoPoint sensing = design_at(1.0, "front", "paper");
  const ParetoPoint comm = design_at(0.0, "front", "paper");
  r.front.push_back(sensing);
  StageSetup floor = setup;
  floor.objective = "rate-floor";
  std::vector<Vec2> previous = sensing.waypoints;
  for (int i = 1; i + 1 < o.points; ++i) {
    floor.rate_floor_bps =
        sensing.rate_avg_bps + (comm.rate_avg_bps - sensing.rate_avg_bps) * i / (o.points - 1);
    floor.initial_waypoints = previous;  // warm start from the neighbouring point
    ParetoPoint p = point_of(k, floor, designer->design(k, floor), o, "front");
    p.eta = NAN;
    p.rate_floor_bps = floor.rate_floor_bps;
    if (!p.infeasible) previous = p.waypoints;
    r.front.push_back(std::move(p));
  }
  r.front.push_back(comm);
  r.knee = knee_of(r.front);
  for (const std::string& scaling : objective_scalings()) {
    for (double eta : etas) r.weighted.push_back(design_at(eta, "weighted:" + scaling, scaling));
  }
  return r;
}

std::string pareto_csv(const ParetoResult& r) {
  std::string out =
      "kind,eta,rate_floor_bps,rate_avg_bps,crb_m2,crb_true_m2,energy_j,success,infeasible,knee\n";
  const auto row = [&](const ParetoPoint& p, bool knee) {
    out += fmt::format("{},{},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{},{},{}\n", p.kind,
                       std::isnan(p.eta) ? std::string() : fmt::format("{:.6g}", p.eta),
                       p.rate_floor_bps, p.rate_avg_bps, p.crb_m2, p.crb_true_m2, p.energy_j,
                       p.success ? 1 : 0, p.infeasible ? 1 : 0, knee ? 1 : 0);
  };
  for (std::size_t i = 0; i < r.front.size(); ++i) {
    row(r.front[i], static_cast<int>(i) == r.knee);
  }
  for (const ParetoPoint& p : r.weighted) row(p, false);
  return out;
}

}  // namespace isac
