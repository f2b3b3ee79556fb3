// Shared test fixtures: the constants and stages that many tests start from, and the small
// comparisons they make. One definition each, so a test file says only what it tests.
//
//  - default_constants(): the model constants of the embedded default scenario (Tables I, II).
//  - first_stage(): stage 1 of the default scenario (one UAV, one target: a MultiUavStage);
//    first_stage(n, eta) with N and eta set.
//  - weighted(stage, eta): the stage with the weighted objective, paper scaling, at eta (no
//    relative floor or cap): the extreme designs of the constrained ones at eta 0 and 1.
//  - straight_path(stage): UAV 0's straight start path (the designers' default start).
//  - after_flight(stage, flown): the stage after one UAV flew `flown` (the earlier FIM at the
//    stage's estimate, the earlier rate sum and count; the start moved to the path's end).
//  - ldl_factorisations(): the project's LDL^T factorisations so far on this thread.
//  - distance, relative, mirrored, contains (text or a list): the geometric and numeric helpers.
//  - circle(centre, radius, n, dt): n timed hovering points on a circle (the trackers' tests).
#pragma once

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "isac/problems/model/fleet_paths.hpp"
#include "isac/problems/model/fleet_stage.hpp"
#include "isac/problems/model/isac_model.hpp"
#include "isac/problems/model/multi_uav_stage_nlp.hpp"
#include "isac/problems/scenario/scenario.hpp"
#include "isac/solvers/ldl_kkt/ldl_kkt.h"

namespace isac::test {

inline ModelConstants default_constants() { return ModelConstants::from(default_scenario()); }

// Stage 1 of the default scenario: from the base with all the energy, N = design.n_stage.
inline MultiUavStage first_stage() { return first_fleet_stage(default_scenario()); }
inline MultiUavStage first_stage(int n, double eta) {
  MultiUavStage s = first_stage();
  s.n_waypoints = n;
  s.eta = eta;
  return s;
}

inline MultiUavStage weighted(MultiUavStage s, double eta) {
  s.objective = DesignObjective::weighted;
  s.scaling = ObjectiveScaling::paper;
  s.eta = eta;
  s.rate_floor_fraction = 0.0;
  s.crb_cap_factor = 0.0;
  return s;
}

// UAV 0's straight start path of the stage, m.
inline std::vector<Vec2> straight_path(const MultiUavStage& stage) {
  return fleet_start_paths(stage, "straight").paths.at(0);
}

// The stage of one UAV with a fixed user after it flew `flown` (every mu-th waypoint a hover):
// the earlier FIM of the hovering points at the stage's target estimate (without the prior,
// which the NLP adds), the earlier rate sum and count, and the start at the path's end.
inline MultiUavStage after_flight(MultiUavStage stage, const std::vector<Vec2>& flown) {
  std::vector<Vec2> hovers;
  for (int i : hover_indices(static_cast<int>(flown.size()), stage.scene.mu))
    hovers.push_back(flown[i]);
  Fim<double> fim = stage.earlier_fims.empty() ? Fim<double>{} : stage.earlier_fims[0];
  fim += fim_of_points(stage.scene, stage.uavs[0], hovers, stage.target_estimates[0]);
  double rates = stage.earlier_rate_sums_bps.empty() ? 0.0 : stage.earlier_rate_sums_bps[0];
  rates += rate_sum_bps(stage.scene, stage.uavs[0], flown);
  stage.earlier_fims = {fim};
  stage.earlier_rate_sums_bps = {rates};
  stage.earlier_waypoints += static_cast<int>(flown.size());
  if (!flown.empty()) stage.starts = {flown.back()};
  return stage;
}

// The project's LDL^T factorisations so far on this thread (solvers/ldl_kkt/ldl_kkt.h).
inline long long ldl_factorisations() {
  isac_ldl_kkt_counters c{};
  isac_ldl_kkt_thread_counters(&c);
  return c.factorisations;
}

inline double distance(const Vec2& a, const Vec2& b) {
  return std::hypot(a[0] - b[0], a[1] - b[1]);
}

// |a - b| / |b| (b = 0: |a - b| / 1e-300).
inline double relative(double a, double b) {
  return std::abs(a - b) / std::max(std::abs(b), 1e-300);
}

// n hovering points on a circle about `centre`, one every dt seconds from t = dt.
struct TimedPoints {
  std::vector<Vec2> points;
  std::vector<double> times;
};
inline TimedPoints circle(const Vec2& centre, double radius, int n, double dt) {
  TimedPoints h;
  for (int i = 0; i < n; ++i) {
    const double phi = 2.0 * std::numbers::pi * i / n;
    h.points.push_back({centre[0] + radius * std::cos(phi), centre[1] + radius * std::sin(phi)});
    h.times.push_back(dt * (i + 1));
  }
  return h;
}

// The mirror image x -> Lx - x of a point.
inline Vec2 mirrored(const Vec2& p, double lx) { return {lx - p[0], p[1]}; }

inline bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}
template <class T>
bool contains(const std::vector<T>& items, const T& item) {
  return std::find(items.begin(), items.end(), item) != items.end();
}

}  // namespace isac::test
