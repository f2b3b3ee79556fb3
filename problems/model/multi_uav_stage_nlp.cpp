#include "isac/problems/model/multi_uav_stage_nlp.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "isac/problems/model/fleet.hpp"
#include "isac/problems/model/fleet_paths.hpp"

namespace isac {

using expr::Expr;

namespace {

[[noreturn]] void fail(const std::string& what) {
  throw std::invalid_argument("multi-UAV stage: " + what);
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

std::string idx(const std::string& field, std::size_t i) {
  return field + "[" + std::to_string(i) + "]";
}

void check_paths(const MultiUavStage& s, const std::vector<std::vector<Vec2>>& paths) {
  if (paths.size() != s.uavs.size()) {
    fail("start paths: " + std::to_string(paths.size()) + " given, expected one per UAV (" +
         std::to_string(s.uavs.size()) + ")");
  }
  for (std::size_t i = 0; i < paths.size(); ++i) {
    if (static_cast<int>(paths[i].size()) != s.n_waypoints) {
      fail("start path of uav[" + std::to_string(i) + "] has " + std::to_string(paths[i].size()) +
           " waypoints, expected n_waypoints = " + std::to_string(s.n_waypoints));
    }
  }
}

void put(std::string& key, double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%a,", v);
  key += buf;
}

// The UAV of a moving user, for the rate formula of isac_model.hpp written once: the rate at
// (x - ux, y - uy) to a user at the origin is the rate at (x, y) to a user at (ux, uy).
UavConstants user_at_origin(UavConstants u) {
  u.user = {0.0, 0.0};
  return u;
}

// The user of UAV u at slot i: its track when there are tracks, else UavConstants::user.
Vec2 user_at(const MultiUavStage& s, std::size_t u, int i) {
  return s.user_tracks.empty() ? s.uavs[u].user : s.user_tracks[u][static_cast<std::size_t>(i)];
}

// R: the mean of the UAVs' rates (one UAV: its rate, exactly).
double mean_of(const std::vector<double>& rates) {
  if (rates.size() == 1) return rates[0];
  double sum = 0.0;
  for (double r : rates) sum += r;
  return sum / static_cast<double>(rates.size());
}

double worst_or_sum(TargetObjective objective, const std::vector<double>& crbs) {
  if (objective == TargetObjective::worst) return *std::max_element(crbs.begin(), crbs.end());
  double sum = 0.0;
  for (double c : crbs) sum += c;
  return sum;
}

}  // namespace

void check_multi_uav_stage(const MultiUavStage& s) {
  const std::size_t u = s.uavs.size();
  if (u == 0) fail("uavs is empty: expected at least one UAV");
  if (s.starts.size() != u || s.energy_budgets_j.size() != u) {
    fail("starts and energy_budgets_j must have one entry per UAV (" + std::to_string(u) +
         "), got " + std::to_string(s.starts.size()) + " and " +
         std::to_string(s.energy_budgets_j.size()));
  }
  for (std::size_t i = 0; i < u; ++i) {
    if (!(std::isfinite(s.energy_budgets_j[i]) && s.energy_budgets_j[i] > 0.0)) {
      fail(idx("energy_budgets_j", i) + " = " + num(s.energy_budgets_j[i]) + ": expected > 0");
    }
  }
  if (s.target_estimates.empty()) fail("target_estimates is empty: expected at least one target");
  if (s.n_waypoints < 1) {
    fail("n_waypoints = " + std::to_string(s.n_waypoints) + ": expected >= 1");
  }
  if (!(s.eta >= 0.0 && s.eta <= 1.0)) fail("eta = " + num(s.eta) + ": expected in [0, 1]");
  if (!(s.min_separation_m >= 0.0) || !std::isfinite(s.min_separation_m)) {
    fail("min_separation_m = " + num(s.min_separation_m) + ": expected >= 0");
  }
  if (!s.earlier_fims.empty() && s.earlier_fims.size() != s.target_estimates.size()) {
    fail("earlier_fims has " + std::to_string(s.earlier_fims.size()) +
         " entries, expected none (no earlier information) or one per target (" +
         std::to_string(s.target_estimates.size()) + ")");
  }
  if (!s.earlier_rate_sums_bps.empty() && s.earlier_rate_sums_bps.size() != u) {
    fail("earlier_rate_sums_bps has " + std::to_string(s.earlier_rate_sums_bps.size()) +
         " entries, expected none (first stage) or one per UAV (" + std::to_string(u) + ")");
  }
  for (std::size_t i = 0; i < s.earlier_rate_sums_bps.size(); ++i) {
    if (!(std::isfinite(s.earlier_rate_sums_bps[i]) && s.earlier_rate_sums_bps[i] >= 0.0)) {
      fail(idx("earlier_rate_sums_bps", i) + " = " + num(s.earlier_rate_sums_bps[i]) +
           ": expected >= 0");
    }
  }
  if (s.earlier_waypoints < 0) {
    fail("earlier_waypoints = " + std::to_string(s.earlier_waypoints) + ": expected >= 0");
  }
  if (!s.user_tracks.empty()) {
    if (s.user_tracks.size() != u) {
      fail("user_tracks has " + std::to_string(s.user_tracks.size()) +
           " entries, expected none (fixed users) or one per UAV (" + std::to_string(u) + ")");
    }
    for (std::size_t i = 0; i < u; ++i) {
      if (static_cast<int>(s.user_tracks[i].size()) != s.n_waypoints) {
        fail(idx("user_tracks", i) + " has " + std::to_string(s.user_tracks[i].size()) +
             " positions, expected n_waypoints = " + std::to_string(s.n_waypoints));
      }
    }
  }
  if (s.target_track_samples < 1) {
    fail("target_track_samples = " + std::to_string(s.target_track_samples) + ": expected >= 1");
  }
  if (!s.target_tracks.empty()) {
    const std::size_t slots = hover_indices(s.n_waypoints, s.scene.mu).size();
    if (s.target_tracks.size() != s.target_estimates.size()) {
      fail("target_tracks has " + std::to_string(s.target_tracks.size()) +
           " entries, expected none (still targets) or one per target (" +
           std::to_string(s.target_estimates.size()) + ")");
    }
    for (std::size_t j = 0; j < s.target_tracks.size(); ++j) {
      if (s.target_tracks[j].size() != slots * static_cast<std::size_t>(s.target_track_samples)) {
        fail(idx("target_tracks", j) + " has " + std::to_string(s.target_tracks[j].size()) +
             " positions, expected one per hovering slot (" + std::to_string(slots) +
             ") and track (" + std::to_string(s.target_track_samples) + ")");
      }
      for (const Vec2& p : s.target_tracks[j]) {
        if (!std::isfinite(p[0]) || !std::isfinite(p[1])) {
          fail(idx("target_tracks", j) + " has a position that is not finite");
        }
      }
    }
  }
  if (s.robust_criterion == RobustCriterion::expected_crb) {
    if (s.target_tracks.empty())
      fail("robust_criterion expected-crb needs target_tracks (the robust design's samples)");
    if (s.earlier_sample_fims.size() != s.target_estimates.size())
      fail("earlier_sample_fims has " + std::to_string(s.earlier_sample_fims.size()) +
           " entries for " + std::to_string(s.target_estimates.size()) +
           " target(s); expected one per target with expected-crb");
    for (std::size_t j = 0; j < s.earlier_sample_fims.size(); ++j) {
      if (s.earlier_sample_fims[j].size() != static_cast<std::size_t>(s.target_track_samples))
        fail(idx("earlier_sample_fims", j) + " has " +
             std::to_string(s.earlier_sample_fims[j].size()) + " FIMs for " +
             std::to_string(s.target_track_samples) + " samples; expected one per sample");
    }
    for (const MultiUavStage::TargetState& t : s.target_states)
      if (t.estimated)
        fail("robust_criterion expected-crb with a target whose velocity is estimated");
  }
  if (!s.target_states.empty()) {
    const std::size_t slots = hover_indices(s.n_waypoints, s.scene.mu).size();
    if (s.target_states.size() != s.target_estimates.size()) {
      fail("target_states has " + std::to_string(s.target_states.size()) +
           " entries, expected none or one per target (" +
           std::to_string(s.target_estimates.size()) + ")");
    }
    for (std::size_t j = 0; j < s.target_states.size(); ++j) {
      const MultiUavStage::TargetState& t = s.target_states[j];
      if (!t.estimated) continue;
      if (s.target_tracks.empty()) fail(idx("target_states", j) + " needs target_tracks");
      if (t.slot_times_s.size() != slots) {
        fail(idx("target_states", j) + " has " + std::to_string(t.slot_times_s.size()) +
             " slot times, expected one per hovering slot (" + std::to_string(slots) + ")");
      }
      if (!(t.earlier.r.a > 0.0 && t.earlier.r.b > 0.0 &&
            t.earlier.r.a * t.earlier.r.b > t.earlier.r.c * t.earlier.r.c)) {
        fail(idx("target_states", j) +
             ": the earlier information about the velocity is not positive definite (a "
             "velocity prior is needed)");
      }
    }
  }
  if (!(std::isfinite(s.rate_floor_bps) && s.rate_floor_bps >= 0.0)) {
    fail("rate_floor_bps = " + num(s.rate_floor_bps) + ": expected a number >= 0");
  }
  if (!(std::isfinite(s.crb_cap_m2) && s.crb_cap_m2 > 0.0)) {
    fail("crb_cap_m2 = " + num(s.crb_cap_m2) + ": expected a number > 0");
  }
  if (!(s.rate_floor_fraction >= 0.0 && s.rate_floor_fraction <= 1.0)) {
    fail("rate_floor_fraction = " + num(s.rate_floor_fraction) + ": expected in [0, 1]");
  }
  if (!(std::isnan(s.held_bound) || (std::isfinite(s.held_bound) && s.held_bound >= 0.0))) {
    fail("held_bound = " + num(s.held_bound) + ": expected NAN (none) or a number >= 0");
  }
  if (!(s.crb_cap_factor == 0.0 ||
        (s.crb_cap_factor >= 1.0 && s.crb_cap_factor <= kMaxCrbCapFactor))) {
    fail("crb_cap_factor = " + num(s.crb_cap_factor) + ": expected 0 (the fixed cap) or in [1, " +
         num(kMaxCrbCapFactor) + "]");
  }
  if (!s.initial_paths.empty()) {
    if (s.initial_paths.size() != u) {
      fail("initial_paths has " + std::to_string(s.initial_paths.size()) +
           " entries, expected none (the start families) or one per UAV (" + std::to_string(u) +
           ")");
    }
    for (std::size_t i = 0; i < u; ++i) {
      if (static_cast<int>(s.initial_paths[i].size()) != s.n_waypoints) {
        fail(idx("initial_paths", i) + " has " + std::to_string(s.initial_paths[i].size()) +
             " waypoints, expected n_waypoints = " + std::to_string(s.n_waypoints));
      }
    }
  }
  if (!s.vstr_mps.empty()) {
    if (s.vstr_mps.size() != u) {
      fail("vstr_mps has " + std::to_string(s.vstr_mps.size()) +
           " entries, expected none (20 m/s) or one per UAV (" + std::to_string(u) + ")");
    }
    for (std::size_t i = 0; i < u; ++i) {
      if (!(s.vstr_mps[i] > 0.0 && s.vstr_mps[i] <= s.uavs[i].vmax_mps)) {
        fail(idx("vstr_mps", i) + " = " + num(s.vstr_mps[i]) +
             ": expected in (0, vmax = " + num(s.uavs[i].vmax_mps) + "] m/s");
      }
    }
  }
}

std::vector<bool> state_targets(const MultiUavStage& s) {
  std::vector<bool> out;
  for (const MultiUavStage::TargetState& t : s.target_states) out.push_back(t.estimated);
  return out;
}

void set_target_motion(const SensingBlock& sensing, ParameterValues& p, const MultiUavStage& s) {
  for (std::size_t j = 0; j < s.target_tracks.size() && sensing.track_slots() > 0; ++j) {
    sensing.set_track(p, static_cast<int>(j), s.target_tracks[j]);
  }
  for (std::size_t j = 0; j < s.target_states.size(); ++j) {
    const MultiUavStage::TargetState& t = s.target_states[j];
    if (t.estimated)
      sensing.set_state(p, static_cast<int>(j), t.earlier, t.slot_times_s, t.crb_time_s);
  }
  if ((s.robust_criterion == RobustCriterion::expected_crb) != sensing.expected_crb()) {
    throw std::invalid_argument(
        "set_target_motion: the stage's robust_criterion is not the sensing block's (build the "
        "block with the stage's criterion)");
  }
  for (std::size_t j = 0; j < s.earlier_sample_fims.size() && sensing.expected_crb(); ++j) {
    std::vector<Fim<double>> with_prior;
    for (const Fim<double>& f : s.earlier_sample_fims[j])
      with_prior.push_back(with_design_prior(s.scene, f));
    sensing.set_earlier_samples(p, static_cast<int>(j), with_prior);
  }
}

int track_slots(const MultiUavStage& s) {
  return s.target_tracks.empty()
             ? 0
             : static_cast<int>(hover_indices(s.n_waypoints, s.scene.mu).size());
}

// Which targets take the posterior CRB: "-" for none, else one character per target.
std::string state_text(const MultiUavStage& s) {
  std::string t;
  for (const MultiUavStage::TargetState& st : s.target_states) t += st.estimated ? 'b' : '.';
  return t.empty() ? "-" : t;
}

std::string multi_uav_shape_key(const MultiUavStage& s) {
  // One format (GCC 12 warns, -Wrestrict, a false positive, on a chain of operator+ that starts
  // from a literal).
  std::string key = fmt::format(
      "U{}|T{}|N{}|{}|{}|{}|{}|{}|{}|{}|", s.uavs.size(), s.target_estimates.size(), s.n_waypoints,
      s.target_objective, s.objective, s.scaling == ObjectiveScaling::log ? "log" : "lin",
      s.min_separation_m > 0.0 ? "sep" : "-", s.user_tracks.empty() ? "fixed" : "tracks",
      s.target_tracks.empty()
          ? "still"
          : fmt::format("moving{}{}", s.target_track_samples,
                        s.robust_criterion == RobustCriterion::expected_crb ? "e" : ""),
      state_text(s));
  // Every constant, from the one field list beside the fields (isac_model.hpp), as model_key
  // does; with user tracks the user of UavConstants is unused by the graph (a stricter key).
  const auto add = [&key](double v) { put(key, v); };
  s.scene.for_each_field(add);
  for (const UavConstants& u : s.uavs) {
    key += "|";
    u.for_each_design_field(add);
  }
  return key;
}

MultiUavStageMetrics evaluate_multi_uav_stage(const MultiUavStage& s,
                                              const std::vector<std::vector<Vec2>>& paths) {
  check_multi_uav_stage(s);
  check_paths(s, paths);
  const SceneConstants& k = s.scene;
  const std::size_t n_uav = s.uavs.size();
  const std::vector<int> hovers = hover_indices(s.n_waypoints, k.mu);
  MultiUavStageMetrics m;
  double worst = 0.0;
  for (std::size_t u = 0; u < n_uav; ++u) {
    const UavConstants& uav = s.uavs[u];
    const std::vector<Vec2>& w = paths[u];
    // The earlier stages' sum plus this stage's (in this order: rate_sum_bps's).
    double stage_sum = 0.0;
    for (int i = 0; i < s.n_waypoints; ++i) {
      UavConstants served = uav;
      served.user = user_at(s, u, i);
      stage_sum += rate_bps(k, served, w[i][0], w[i][1]);
    }
    const double earlier = s.earlier_rate_sums_bps.empty() ? 0.0 : s.earlier_rate_sums_bps[u];
    m.rate_avg_bps.push_back((earlier + stage_sum) /
                             static_cast<double>(s.earlier_waypoints + s.n_waypoints));
    m.energy_j.push_back(path_energy_j(k, uav, s.starts[u], w, static_cast<int>(hovers.size())));
    worst = std::max(worst, m.energy_j.back() / s.energy_budgets_j[u] - 1.0);
    double vmax = 0.0;
    Vec2 prev = s.starts[u];
    for (const Vec2& p : w) {
      const double speed = std::hypot(p[0] - prev[0], p[1] - prev[1]) / k.flight_s;
      vmax = std::max(vmax, speed);
      worst = std::max({worst, speed / uav.vmax_mps - 1.0, -p[0] / k.lx, p[0] / k.lx - 1.0,
                        -p[1] / k.ly, p[1] / k.ly - 1.0});
      prev = p;
    }
    m.max_speed_mps.push_back(vmax);
  }
  for (std::size_t j = 0; j < s.target_estimates.size(); ++j) {
    // In the order of SensingBlock::fim: the earlier FIM with prior, then every UAV's points.
    Fim<double> f =
        with_design_prior(k, s.earlier_fims.empty() ? Fim<double>{} : s.earlier_fims[j]);
    // SensingBlock::fim's arithmetic, in its order: the still target per UAV; tracks per track
    // (robust: their mean), per UAV, per slot.
    const int samples = s.target_tracks.empty() ? 1 : s.target_track_samples;
    const double w = 1.0 / samples;
    if (s.target_tracks.empty()) {
      for (std::size_t u = 0; u < n_uav; ++u) {
        for (int i : hovers) {
          f += fim_of_hover_point(k, s.uavs[u], paths[u][i][0], paths[u][i][1],
                                  s.target_estimates[j][0], s.target_estimates[j][1]);
        }
      }
    }
    // Against the tracks: each slot's weighted information, in SensingBlock's order, into the
    // position FIM and, for a state target, into its state information at the slot's time.
    const bool state = j < s.target_states.size() && s.target_states[j].estimated;
    StateInformation<double> info = state ? s.target_states[j].earlier : StateInformation<double>{};
    for (int sample = 0; !s.target_tracks.empty() && sample < samples; ++sample) {
      for (std::size_t u = 0; u < n_uav; ++u) {
        for (std::size_t slot = 0; slot < hovers.size(); ++slot) {
          const int i = hovers[slot];
          const Vec2& t = s.target_tracks[j][sample * hovers.size() + slot];
          Fim<double> one =
              fim_of_hover_point(k, s.uavs[u], paths[u][i][0], paths[u][i][1], t[0], t[1]);
          if (samples > 1) one = scaled(one, w);
          f += one;
          if (state) add_hover(info, one, s.target_states[j].slot_times_s[slot]);
        }
      }
    }
    if (state) {  // the posterior CRB of the moving state (SensingBlock::crb)
      m.crb_m2.push_back(position_crb_at(info, s.target_states[j].crb_time_s));
      continue;
    }
    if (s.robust_criterion == RobustCriterion::expected_crb) {
      // SensingBlock::crb's: per sample its own earlier FIM with prior, then every UAV's slots.
      double mean = 0.0;
      for (int sample = 0; sample < samples; ++sample) {
        Fim<double> one = with_design_prior(k, s.earlier_sample_fims[j][sample]);
        for (std::size_t u = 0; u < n_uav; ++u) {
          for (std::size_t slot = 0; slot < hovers.size(); ++slot) {
            const int i = hovers[slot];
            const Vec2& t = s.target_tracks[j][sample * hovers.size() + slot];
            one += fim_of_hover_point(k, s.uavs[u], paths[u][i][0], paths[u][i][1], t[0], t[1]);
          }
        }
        mean += crb_of_fim(one);
      }
      m.crb_m2.push_back(mean * (1.0 / samples));
      continue;
    }
    m.crb_m2.push_back(crb_of_fim(f));
  }
  m.min_distance_m = kInfinity;
  for (std::size_t a = 0; a < n_uav; ++a) {
    for (std::size_t b = a + 1; b < n_uav; ++b) {
      for (int i = 0; i < s.n_waypoints; ++i) {
        m.min_distance_m = std::min(m.min_distance_m, std::hypot(paths[a][i][0] - paths[b][i][0],
                                                                 paths[a][i][1] - paths[b][i][1]));
      }
    }
  }
  if (s.min_separation_m > 0.0 && n_uav > 1) {
    m.separation_violation = 1.0 - m.min_distance_m / s.min_separation_m;
    worst = std::max(worst, m.separation_violation);
  }
  m.sensing_m2 = worst_or_sum(s.target_objective, m.crb_m2);
  m.rate_mean_bps = mean_of(m.rate_avg_bps);
  // A floor of 0 asks nothing (every rate meets it), as in the single-UAV model before.
  if (s.objective == DesignObjective::rate_floor && s.rate_floor_bps > 0.0) {
    m.constraint_violation = 1.0 - m.rate_mean_bps / s.rate_floor_bps;
  } else if (s.objective == DesignObjective::crb_cap) {
    m.constraint_violation = m.sensing_m2 / s.crb_cap_m2 - 1.0;
  }
  if (!std::isfinite(m.constraint_violation)) m.constraint_violation = kInfinity;
  m.constraint_met = m.constraint_violation <= kFeasibilityTolerance;
  worst = std::max(worst, m.constraint_violation);
  m.objective = objective_value(objective_weights(s), m.sensing_m2, m.rate_avg_bps);
  m.max_relative_violation = std::isfinite(m.objective) ? worst : kInfinity;
  m.feasible = m.max_relative_violation <= kFeasibilityTolerance;
  return m;
}

expr::Expr rate_mean_of(const std::vector<expr::Expr>& rates) {
  if (rates.size() == 1) return rates[0];
  return expr::sum(rates) * (1.0 / static_cast<double>(rates.size()));
}

ParameterBlock add_objective_bound(Nlp& nlp, const MultiUavStage& stage,
                                   const expr::Expr& rate_mean,
                                   const std::vector<expr::Expr>& crbs) {
  if (stage.objective == DesignObjective::rate_floor) {
    const ParameterBlock floor = nlp.add_parameters("rate_floor", {"rate_floor_bps"}, {0.0});
    nlp.add_constraint((rate_mean - nlp.expr(floor)[0]) / stage.scene.bandwidth_hz, 0.0, kInfinity,
                       "rate_floor");
    return floor;
  }
  if (stage.objective != DesignObjective::crb_cap) return {};
  const ParameterBlock cap = nlp.add_parameters("crb_cap", {"crb_cap_m2"}, {1.0});
  const expr::Expr c_max = nlp.expr(cap)[0];
  if (stage.target_objective == TargetObjective::worst) {
    for (std::size_t j = 0; j < crbs.size(); ++j) {
      nlp.add_constraint(crbs[j] / c_max - 1.0, -kInfinity, 0.0,
                         crbs.size() == 1 ? "crb_cap" : "crb_cap_" + std::to_string(j + 1));
    }
  } else {
    nlp.add_constraint(expr::sum(crbs) / c_max - 1.0, -kInfinity, 0.0, "crb_cap");
  }
  return cap;
}

void set_objective_bound(ParameterValues& p, const ParameterBlock& block,
                         const MultiUavStage& stage) {
  if (stage.objective == DesignObjective::rate_floor) p.set(block, {stage.rate_floor_bps});
  if (stage.objective == DesignObjective::crb_cap) p.set(block, {stage.crb_cap_m2});
}

FleetObjectiveWeights objective_weights(const MultiUavStage& s) {
  const double n_uavs = static_cast<double>(std::max<std::size_t>(s.uavs.size(), 1));
  switch (s.objective) {
    case DesignObjective::rate_floor:
      return {1.0, 0.0};
    case DesignObjective::crb_cap:
      return {0.0, 1.0 / (n_uavs * s.scene.bandwidth_hz)};
    case DesignObjective::weighted:
      break;
  }
  switch (s.scaling) {
    case ObjectiveScaling::log:
      return {s.eta, 1.0 - s.eta, true};
    case ObjectiveScaling::paper:
      return {s.eta, (1.0 - s.eta) / (n_uavs * s.scene.bandwidth_hz)};
    case ObjectiveScaling::reference:
      break;
  }
  // The refs at the straight start paths, with the earlier stages: evaluated for the paper
  // weighted form of the same stage (the start paths and C, R do not depend on the weights).
  MultiUavStage plain = s;
  plain.objective = DesignObjective::weighted;
  plain.scaling = ObjectiveScaling::paper;
  const MultiUavStageMetrics ref =
      evaluate_multi_uav_stage(plain, fleet_start_paths(plain, "straight").paths);
  return {s.eta / ref.sensing_m2, (1.0 - s.eta) / (n_uavs * ref.rate_mean_bps)};
}

double objective_value(const FleetObjectiveWeights& w, double sensing_m2,
                       const std::vector<double>& rates_bps) {
  if (w.logarithmic) return w.crb * std::log(sensing_m2) - w.rate * std::log(mean_of(rates_bps));
  double rates = 0.0;
  for (double r : rates_bps) rates += r;
  return w.crb * sensing_m2 - w.rate * rates;
}

double objective_magnitude(const FleetObjectiveWeights& w, double sensing_m2,
                           const std::vector<double>& rates_bps) {
  // ln C and ln R can be near 0; the log objective's gradient is that of
  // w_crb C / C' - w_rate R / R', whose terms are of size w_crb + w_rate.
  if (w.logarithmic) return std::abs(w.crb) + std::abs(w.rate);
  double rates = 0.0;
  for (double r : rates_bps) rates += r;
  return std::abs(w.crb * sensing_m2) + std::abs(w.rate * rates);
}

MultiUavStageNlp::MultiUavStageNlp(const MultiUavStage& stage,
                                   const std::vector<std::vector<Vec2>>& start_paths,
                                   const std::string& name)
    : stage_(stage), shape_(multi_uav_shape_key(stage)), nlp_(name) {
  check_multi_uav_stage(stage);
  check_paths(stage, start_paths);
  const std::size_t n_uav = stage.uavs.size();
  const int n = stage.n_waypoints;
  for (std::size_t u = 0; u < n_uav; ++u) {
    // One UAV keeps the single-UAV names; several are prefixed uav0., uav1., ... (0-based, as
    // the scenario's uav[0], uav[1] and result.json's uavs, so isac check's rows name them alike)
    const std::string prefix = n_uav == 1 ? "" : "uav" + std::to_string(u) + ".";
    uavs_.push_back(TrajectoryBlock::add(nlp_, stage.scene, stage.uavs[u], start_paths[u], prefix));
  }
  const int n_targets = static_cast<int>(stage.target_estimates.size());
  sensing_ =
      SensingBlock::add(nlp_, stage.scene, n_targets, "", track_slots(stage), state_targets(stage),
                        stage.target_track_samples, stage.robust_criterion);
  weights_ = nlp_.add_parameters("weights", {"weight_crb", "weight_rate"}, {0.0, 0.0});
  const std::vector<Expr> w = nlp_.expr(weights_);

  std::vector<HoverPoints> hovers;
  for (const TrajectoryBlock& t : uavs_) hovers.push_back(t.hovers());
  std::vector<Expr> crbs, rates;
  for (int j = 0; j < n_targets; ++j) crbs.push_back(sensing_.crb(j, hovers));
  for (std::size_t u = 0; u < n_uav; ++u) {
    const TrajectoryBlock& t = uavs_[u];
    if (stage.user_tracks.empty()) {
      rates.push_back(t.rate_avg());
      continue;
    }
    // A moving user: its position at each slot is a parameter (user_x1, user_y1, ...).
    std::vector<std::string> names;
    for (int i = 1; i <= n; ++i) {
      names.push_back(t.prefix() + "user_x" + std::to_string(i));
      names.push_back(t.prefix() + "user_y" + std::to_string(i));
    }
    tracks_.push_back(nlp_.add_parameters(t.prefix() + "user_track", names,
                                          std::vector<double>(names.size(), 0.0)));
    const std::vector<Expr> track = nlp_.expr(tracks_.back());
    const UavConstants at_origin = user_at_origin(t.uav());
    std::vector<Expr> slot_rates;
    for (int i = 0; i < n; ++i) {
      slot_rates.push_back(
          rate_bps(stage.scene, at_origin, t.x(i) - track[2 * i], t.y(i) - track[2 * i + 1]));
    }
    rates.push_back(t.rate_avg_of(slot_rates));
  }
  // R: the mean rate over the UAVs (one UAV: its rate).
  const Expr rate_mean = rate_mean_of(rates);
  Expr sensing_term;
  const bool cap = stage.objective == DesignObjective::crb_cap;
  if (stage.target_objective == TargetObjective::worst && !cap) {
    worst_ = nlp_.add_variables("worst_crb", {{"worst_crb", 0.0, kInfinity, 0.0}});
    sensing_term = nlp_.expr(*worst_)[0];
  } else {
    sensing_term = expr::sum(crbs);
  }
  if (objective_weights(stage).logarithmic) {
    nlp_.minimize(w[0] * expr::log(sensing_term) - w[1] * expr::log(rate_mean));
  } else {
    nlp_.minimize(w[0] * sensing_term - w[1] * expr::sum(rates));
  }
  for (const TrajectoryBlock& t : uavs_) {
    t.add_speed_limits(nlp_);
    t.add_energy_limit(nlp_);
  }
  // The exact R and C: a point that meets these meets the floor or cap exactly.
  bounds_ = add_objective_bound(nlp_, stage, rate_mean, crbs);
  if (worst_) {
    for (int j = 0; j < n_targets; ++j) {
      nlp_.add_constraint(crbs[j] - sensing_term, -kInfinity, 0.0,
                          "worst_crb_" + std::to_string(j + 1));
    }
  }
  if (stage.min_separation_m > 0.0 && n_uav > 1) {
    separation_ = nlp_.add_parameters("min_separation", {"inverse_min_separation_sq"}, {0.0});
    const Expr inv_d_sq = nlp_.expr(separation_)[0];
    for (std::size_t a = 0; a < n_uav; ++a) {
      for (std::size_t b = a + 1; b < n_uav; ++b) {
        for (int i = 0; i < n; ++i) {
          const Expr dx = uavs_[a].x(i) - uavs_[b].x(i), dy = uavs_[a].y(i) - uavs_[b].y(i);
          nlp_.add_constraint((dx * dx + dy * dy) * inv_d_sq, 1.0, kInfinity,
                              "separation_" + std::to_string(a + 1) + "_" + std::to_string(b + 1) +
                                  "_" + std::to_string(i + 1));
        }
      }
    }
  }
  nlp_.set_parameter_values(parameters(stage));
  nlp_.x_start() = variables(start_paths, stage);
}

ParameterValues MultiUavStageNlp::parameters(const MultiUavStage& stage) const {
  check_multi_uav_stage(stage);
  const std::string shape = multi_uav_shape_key(stage);
  if (shape != shape_) {
    fail(
        "parameters: the stage's shape (U, T, N, constants, objective, separation, tracks) "
        "differs from this NLP's: " +
        shape + " vs " + shape_);
  }
  ParameterValues p = nlp_.parameter_values();
  for (std::size_t u = 0; u < uavs_.size(); ++u) {
    uavs_[u].set(p, stage.starts[u], stage.energy_budgets_j[u],
                 stage.earlier_rate_sums_bps.empty() ? 0.0 : stage.earlier_rate_sums_bps[u],
                 stage.earlier_waypoints);
  }
  for (int j = 0; j < sensing_.n_targets(); ++j) {
    const Fim<double> earlier = stage.earlier_fims.empty()
                                    ? Fim<double>{}
                                    : stage.earlier_fims[static_cast<std::size_t>(j)];
    sensing_.set(p, j, stage.target_estimates[static_cast<std::size_t>(j)],
                 with_design_prior(stage.scene, earlier));
  }
  set_target_motion(sensing_, p, stage);
  const FleetObjectiveWeights w = objective_weights(stage);
  p.set(weights_, {w.crb, w.rate});
  set_objective_bound(p, bounds_, stage);
  if (!separation_.name.empty()) {
    p.set(separation_, {1.0 / (stage.min_separation_m * stage.min_separation_m)});
  }
  for (std::size_t u = 0; u < tracks_.size(); ++u) {
    std::vector<double> v;
    for (const Vec2& q : stage.user_tracks[u]) v.push_back(q[0]), v.push_back(q[1]);
    p.set(tracks_[u], v);
  }
  return p;
}

std::vector<std::vector<Vec2>> MultiUavStageNlp::waypoints(const std::vector<double>& x) const {
  std::vector<std::vector<Vec2>> w;
  for (const TrajectoryBlock& t : uavs_) w.push_back(t.waypoints(x));
  return w;
}

std::vector<double> MultiUavStageNlp::variables(const std::vector<std::vector<Vec2>>& paths) const {
  return variables(paths, stage_);
}

std::vector<double> MultiUavStageNlp::variables(const std::vector<std::vector<Vec2>>& paths,
                                                const MultiUavStage& stage) const {
  if (paths.size() != uavs_.size()) {
    fail("variables: " + std::to_string(paths.size()) + " paths, expected one per UAV (" +
         std::to_string(uavs_.size()) + ")");
  }
  std::vector<double> x(static_cast<std::size_t>(nlp_.n_variables()));
  for (std::size_t u = 0; u < uavs_.size(); ++u) uavs_[u].store(paths[u], x);
  if (worst_) {
    const std::vector<double> crbs = evaluate_multi_uav_stage(stage, paths).crb_m2;
    worst_->of(x)[0] = *std::max_element(crbs.begin(), crbs.end());
  }
  return x;
}

}  // namespace isac
