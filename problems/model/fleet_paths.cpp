#include "isac/problems/model/fleet_paths.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "isac/problems/model/start_paths.hpp"

namespace isac {
namespace {

constexpr double kPushMargin = 1e-3;  // push to d_min (1 + margin): clear of rounding
constexpr int kPushSweeps = 6;

double distance(const Vec2& a, const Vec2& b) { return std::hypot(a[0] - b[0], a[1] - b[1]); }

double least_distance(const std::vector<std::vector<Vec2>>& paths) {
  double least = kInfinity;
  for (std::size_t a = 0; a < paths.size(); ++a) {
    for (std::size_t b = a + 1; b < paths.size(); ++b) {
      for (std::size_t i = 0; i < paths[a].size(); ++i) {
        least = std::min(least, distance(paths[a][i], paths[b][i]));
      }
    }
  }
  return least;
}

// UAV u as the single-UAV model and stage of the family's start path.
ModelConstants single_constants(const MultiUavStage& s, std::size_t u) {
  ModelConstants k(s.scene, s.uavs[u]);
  if (!s.user_tracks.empty()) k.user = s.user_tracks[u][s.user_tracks[u].size() / 2];
  return k;
}

UavStageStart single_setup(const MultiUavStage& s, std::size_t u) {
  UavStageStart setup;
  setup.start = s.starts[u];
  setup.n_waypoints = s.n_waypoints;
  setup.energy_budget_j = s.energy_budgets_j[u];
  if (!s.vstr_mps.empty()) setup.vstr_mps = s.vstr_mps[u];
  // The target estimate nearest the UAV's start (the first on ties).
  std::size_t nearest = 0;
  for (std::size_t j = 1; j < s.target_estimates.size(); ++j) {
    if (distance(s.target_estimates[j], s.starts[u]) <
        distance(s.target_estimates[nearest], s.starts[u])) {
      nearest = j;
    }
  }
  setup.target_estimate = s.target_estimates[nearest];
  return setup;
}

// The UAV's own limits under the exact model: speed, box and energy.
bool keeps_own_limits(const MultiUavStage& s, std::size_t u, const std::vector<Vec2>& path) {
  const SceneConstants& k = s.scene;
  Vec2 prev = s.starts[u];
  for (const Vec2& p : path) {
    if (distance(p, prev) / k.flight_s > s.uavs[u].vmax_mps * (1.0 + kFeasibilityTolerance)) {
      return false;
    }
    if (p[0] < 0.0 || p[0] > k.lx || p[1] < 0.0 || p[1] > k.ly) return false;
    prev = p;
  }
  const int n_hover = static_cast<int>(hover_indices(s.n_waypoints, k.mu).size());
  return path_energy_j(k, s.uavs[u], s.starts[u], path, n_hover) <=
         s.energy_budgets_j[u] * (1.0 + kFeasibilityTolerance);
}

// The pushes described in the header, in place.
void push_apart(const MultiUavStage& s, std::vector<std::vector<Vec2>>& paths) {
  const double target = s.min_separation_m * (1.0 + kPushMargin);
  const std::size_t n_uav = paths.size();
  for (int sweep = 0; sweep < kPushSweeps; ++sweep) {
    bool moved = false;
    for (int i = 0; i < s.n_waypoints; ++i) {
      for (std::size_t a = 0; a < n_uav; ++a) {
        for (std::size_t b = a + 1; b < n_uav; ++b) {
          const Vec2 pa = paths[a][i], pb = paths[b][i];
          const double d = distance(pa, pb);
          if (d >= s.min_separation_m) continue;
          const Vec2 e = d > 0.0 ? Vec2{(pb[0] - pa[0]) / d, (pb[1] - pa[1]) / d} : Vec2{1.0, 0.0};
          const double half = (target - d) / 2.0;
          for (int l = i; l < s.n_waypoints; ++l) {
            Vec2& qa = paths[a][l];
            Vec2& qb = paths[b][l];
            qa = {std::clamp(qa[0] - half * e[0], 0.0, s.scene.lx),
                  std::clamp(qa[1] - half * e[1], 0.0, s.scene.ly)};
            qb = {std::clamp(qb[0] + half * e[0], 0.0, s.scene.lx),
                  std::clamp(qb[1] + half * e[1], 0.0, s.scene.ly)};
          }
          moved = true;
        }
      }
    }
    if (!moved) break;
  }
}

}  // namespace

const std::vector<std::string>& fleet_start_families() { return start_families(); }

FleetStartPaths fleet_start_paths(const MultiUavStage& s, const std::string& family) {
  const std::vector<std::string>& families = fleet_start_families();
  if (std::find(families.begin(), families.end(), family) == families.end()) {
    std::string valid;
    for (const std::string& f : families) valid += (valid.empty() ? "" : ", ") + f;
    throw std::invalid_argument("fleet start family '" + family + "' is not one of: " + valid);
  }
  check_multi_uav_stage(s);
  FleetStartPaths out;
  for (std::size_t u = 0; u < s.uavs.size(); ++u) {
    out.paths.push_back(start_path(single_constants(s, u), single_setup(s, u), family));
  }
  out.min_distance_m = least_distance(out.paths);
  if (!(s.min_separation_m > 0.0) || s.uavs.size() < 2 ||
      out.min_distance_m >= s.min_separation_m) {
    return out;
  }
  std::vector<std::vector<Vec2>> pushed = out.paths;
  push_apart(s, pushed);
  std::string broken;
  for (std::size_t u = 0; u < s.uavs.size(); ++u) {
    if (!keeps_own_limits(s, u, pushed[u])) {
      broken += (broken.empty() ? "" : ", ") + ("uav[" + std::to_string(u) + "]");
    }
  }
  const double pushed_distance = least_distance(pushed);
  if (!broken.empty()) {
    out.separated = false;
    out.note = "start paths closer than min_separation_m (" + std::to_string(out.min_distance_m) +
               " m): pushing them apart breaks the speed or energy limit of " + broken +
               "; started from the unseparated paths";
    return out;
  }
  out.paths = std::move(pushed);
  out.pushed = true;
  out.separated = pushed_distance >= s.min_separation_m;
  out.note = "start paths pushed apart (" + std::to_string(out.min_distance_m) + " -> " +
             std::to_string(pushed_distance) + " m)";
  if (!out.separated) out.note += ", still closer than min_separation_m";
  out.min_distance_m = pushed_distance;
  return out;
}

}  // namespace isac
