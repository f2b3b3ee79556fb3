#include "isac/problems/model/target_design.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/LU>

#include "isac/problems/model/fleet.hpp"
#include "isac/problems/model/process_noise.hpp"

namespace isac {
namespace {

// The prior's information about target j's state (p0, v) and the design prior I / L^2 on the
// position (clarification 10).
StateInformation<double> prior_state_information(const TargetKnowledge& f, int j) {
  const TargetPrior& prior = f.priors[static_cast<std::size_t>(j)];
  const double pp =
      f.scene.prior_information +
      (prior.position_std_m > 0.0 ? 1.0 / (prior.position_std_m * prior.position_std_m) : 0.0);
  const double pv =
      prior.estimates_velocity() ? 1.0 / (prior.velocity_std_mps * prior.velocity_std_mps) : 0.0;
  StateInformation<double> info;
  info.p = {pp, pp, 0.0};
  info.r = {pv, pv, 0.0};
  return info;
}

// Adds w times every earlier hovering point's information about a target moving as `track`.
void add_earlier_hovers(const TargetKnowledge& f, const TargetMotion& track, double w,
                        StateInformation<double>& info) {
  for (std::size_t u = 0; u < f.uavs.size(); ++u) {
    for (const TimedHover& h : f.hovers[u]) {
      const Vec2 at = track.at(h.time_s);
      add_hover(
          info,
          scaled(fim_of_hover_point(f.scene, f.uavs[u], h.point[0], h.point[1], at[0], at[1]), w),
          h.time_s);
    }
  }
}

// The states a stage designs target j for, each with weight 1 / size: its track alone, or with
// design.robust = K, K points of its posterior N(track, (J0 + F_earlier)^-1) over (p0, v), or over
// p0 alone when the velocity is known (n = 4 or 2 parameters): the cubature points
// track +- sqrt(n) L e_i (L L^T the covariance; they hold its mean and covariance exactly) when
// K = 2n, else K draws from a generator seeded by the target and the waypoints flown (the same
// for a replayed stage).
std::vector<TargetMotion> design_hypotheses(const TargetKnowledge& f, int j) {
  const TargetMotion& track = f.tracks[static_cast<std::size_t>(j)];
  if (f.robust == 0) return {track};
  const bool velocity = f.priors[static_cast<std::size_t>(j)].estimates_velocity();
  const int n = velocity ? 4 : 2;
  StateInformation<double> info = prior_state_information(f, j);
  add_earlier_hovers(f, track, 1.0, info);
  Eigen::Matrix4d jm;
  jm << info.p.a, info.p.c, info.q.a, info.q.c, info.p.c, info.p.b, info.q.c, info.q.b, info.q.a,
      info.q.c, info.r.a, info.r.c, info.q.c, info.q.b, info.r.c, info.r.b;
  const Eigen::MatrixXd covariance = jm.topLeftCorner(n, n).inverse();
  const Eigen::LLT<Eigen::MatrixXd> llt(covariance);
  // Not a covariance (round-off): K copies of the point estimate, so every target has K.
  if (llt.info() != Eigen::Success) return std::vector<TargetMotion>(f.robust, track);
  const Eigen::MatrixXd l = llt.matrixL();
  std::vector<Eigen::VectorXd> offsets;
  if (f.robust == 2 * n) {
    for (int i = 0; i < n; ++i) {
      offsets.push_back(std::sqrt(static_cast<double>(n)) * l.col(i));
      offsets.push_back(-std::sqrt(static_cast<double>(n)) * l.col(i));
    }
  } else {
    std::seed_seq seq{0x0b5e55edU, static_cast<unsigned>(f.earlier_waypoints),
                      static_cast<unsigned>(j)};
    std::mt19937_64 rng(seq);
    std::normal_distribution<double> z(0.0, 1.0);
    for (int k = 0; k < f.robust; ++k) {
      Eigen::VectorXd e(n);
      for (int i = 0; i < n; ++i) e[i] = z(rng);
      offsets.push_back(l * e);
    }
  }
  std::vector<TargetMotion> out;
  for (const Eigen::VectorXd& o : offsets) {
    TargetMotion h = track;
    h.position = {track.position[0] + o[0], track.position[1] + o[1]};
    if (velocity) h.velocity_mps = {track.velocity_mps[0] + o[2], track.velocity_mps[1] + o[3]};
    out.push_back(h);
  }
  return out;
}

// With process noise, target j's earlier information about (p0, v) of the line `track`: what
// the prior and the earlier hovering points say about its state at t_s, the later of the end of
// the earlier waypoints and the last earlier range (process_noise.hpp: the path's noise discounts
// old ranges), mapped to (p0, v) by x(t_s) = [I, t_s I; 0, I] (p0, v). The design prior I / L^2
// joins the prior's position precision. The old ranges are taken along the line (the design
// sees the tracker's prediction, not its smoothed path). StateInformation's cross block is
// symmetric and this one is so only up to the axes' coupling: its symmetric part is taken, and
// when that is not positive definite the constant-velocity information stands instead (false).
bool add_noisy_earlier_information(const TargetKnowledge& f, int j, const TargetMotion& track,
                                   double w, StateInformation<double>& info) {
  TargetPrior prior = f.priors[static_cast<std::size_t>(j)];
  const double sp = prior.position_std_m;
  const double precision = f.scene.prior_information + (sp > 0.0 ? 1.0 / (sp * sp) : 0.0);
  prior.position_std_m = precision > 0.0 ? 1.0 / std::sqrt(precision) : 0.0;
  std::vector<TimedHover> hovers;
  std::vector<Vec2> at;
  double ts = f.earlier_waypoints > 0 ? waypoint_time_s(f.scene, f.earlier_waypoints) : 0.0;
  for (const std::vector<TimedHover>& of_uav : f.hovers) {
    for (const TimedHover& h : of_uav) {
      hovers.push_back(h);
      at.push_back(track.at(h.time_s));
      ts = std::max(ts, h.time_s);
    }
  }
  const Eigen::Matrix4d js = noisy_state_information(f.scene, hovers, at, prior, ts);
  Eigen::Matrix4d a = Eigen::Matrix4d::Identity();
  a(0, 2) = a(1, 3) = ts;
  Eigen::Matrix4d jm = a.transpose() * js * a;
  jm = 0.5 * (jm + jm.transpose()).eval();
  jm(0, 3) = jm(3, 0) = jm(1, 2) = jm(2, 1) = 0.5 * (jm(0, 3) + jm(1, 2));
  if (Eigen::LLT<Eigen::Matrix4d>(jm).info() != Eigen::Success) return false;
  info.p.a += w * jm(0, 0), info.p.b += w * jm(1, 1), info.p.c += w * jm(0, 1);
  info.q.a += w * jm(0, 2), info.q.b += w * jm(1, 3), info.q.c += w * jm(0, 3);
  info.r.a += w * jm(2, 2), info.r.b += w * jm(3, 3), info.r.c += w * jm(2, 3);
  return true;
}

}  // namespace

void design_targets(const TargetKnowledge& f, int n, MultiUavStage& st) {
  const int n_targets = static_cast<int>(f.tracks.size());
  const int earlier = f.earlier_waypoints;
  // Every part this sets, it sets afresh (a stage copied from stage 1 carries stage 1's).
  st.earlier_fims.clear();
  st.target_tracks.clear();
  st.target_states.clear();
  st.target_track_samples = 1;
  st.robust_criterion = RobustCriterion::mean_information;
  st.earlier_sample_fims.clear();
  std::vector<std::vector<TargetMotion>> hypotheses;
  for (int j = 0; j < n_targets; ++j) hypotheses.push_back(design_hypotheses(f, j));
  // A known velocity's position prior (the state is p0 alone): its information 1 / s_p^2 joins
  // the earlier hovering points', so the stage's CRB~ is the posterior CRB (item 3).
  auto position_prior = [&](int j) {
    const TargetPrior& prior = f.priors[static_cast<std::size_t>(j)];
    const double s = prior.position_std_m;
    return !prior.estimates_velocity() && s > 0.0 ? 1.0 / (s * s) : 0.0;
  };
  bool any_position_prior = false;
  for (int j = 0; j < n_targets; ++j) any_position_prior |= position_prior(j) > 0.0;
  // The earlier hovering points' information about a target at point h (every UAV's, seen from
  // h; none flown yet: 0), weighted by w; the position prior (prior_fim) joins it once.
  auto earlier_at = [&](const TargetMotion& h, double w) {
    Fim<double> one;
    for (std::size_t u = 0; u < f.uavs.size(); ++u)
      one += fim_of_points(f.scene, f.uavs[u], seen_from(f.hovers[u], h), h.position);
    return w != 1.0 ? scaled(one, w) : one;
  };
  auto prior_fim = [&](int j) {
    const double p = position_prior(j);
    return p > 0.0 ? Fim<double>{p, p, 0.0, p * p} : Fim<double>{};
  };
  if (earlier > 0 || any_position_prior) {
    for (int j = 0; j < n_targets; ++j) {
      const std::vector<TargetMotion>& hs = hypotheses[static_cast<std::size_t>(j)];
      Fim<double> fim = prior_fim(j);
      const double w = hs.size() > 1 ? 1.0 / static_cast<double>(hs.size()) : 1.0;
      for (const TargetMotion& h : hs) fim += earlier_at(h, w);
      st.earlier_fims.push_back(fim);
    }
  }
  if (f.robust > 0 && f.robust_criterion == RobustCriterion::expected_crb) {
    st.robust_criterion = RobustCriterion::expected_crb;
    for (int j = 0; j < n_targets; ++j) {
      std::vector<Fim<double>> per_point;
      for (const TargetMotion& h : hypotheses[static_cast<std::size_t>(j)]) {
        per_point.push_back(prior_fim(j));
        per_point.back() += earlier_at(h, 1.0);
      }
      st.earlier_sample_fims.push_back(per_point);
    }
  }
  const bool any_state = std::any_of(f.priors.begin(), f.priors.end(),
                                     [](const TargetPrior& p) { return p.estimates_velocity(); });
  const bool any_moves = std::any_of(f.tracks.begin(), f.tracks.end(),
                                     [](const TargetMotion& t) { return t.moves(); });
  if (!any_state && !any_moves && f.robust == 0) return;
  st.target_track_samples = f.robust == 0 ? 1 : static_cast<int>(hypotheses[0].size());
  const std::vector<int> slots = hover_indices(n, f.scene.mu);
  for (int j = 0; j < n_targets; ++j) {
    std::vector<Vec2> at;
    for (const TargetMotion& h : hypotheses[static_cast<std::size_t>(j)])
      for (int i : slots) at.push_back(h.at(hover_time_s(f.scene, earlier + i + 1)));
    st.target_tracks.push_back(at);
  }
  if (!any_state) return;
  for (int j = 0; j < n_targets; ++j) {
    MultiUavStage::TargetState ts;
    ts.estimated = f.priors[static_cast<std::size_t>(j)].estimates_velocity();
    if (ts.estimated) {
      const std::vector<TargetMotion>& hs = hypotheses[static_cast<std::size_t>(j)];
      const double w = 1.0 / static_cast<double>(hs.size());
      bool kept = f.priors[static_cast<std::size_t>(j)].has_process_noise();
      for (std::size_t i = 0; kept && i < hs.size(); ++i)
        kept = add_noisy_earlier_information(f, j, hs[i], w, ts.earlier);
      if (!kept) {  // the constant-velocity information
        ts.earlier = prior_state_information(f, j);
        for (const TargetMotion& h : hs) add_earlier_hovers(f, h, w, ts.earlier);
      }
      for (int i : slots) ts.slot_times_s.push_back(hover_time_s(f.scene, earlier + i + 1));
      ts.crb_time_s = waypoint_time_s(f.scene, earlier + n);
    }
    st.target_states.push_back(ts);
  }
}

std::vector<Vec2> seen_from(const std::vector<TimedHover>& hovers, const TargetMotion& track) {
  std::vector<Vec2> pts;
  pts.reserve(hovers.size());
  for (const TimedHover& h : hovers)
    pts.push_back({h.point[0] - track.velocity_mps[0] * h.time_s,
                   h.point[1] - track.velocity_mps[1] * h.time_s});
  return pts;
}

double design_time_s(const SceneConstants& scene, int earlier_waypoints, int n_stage) {
  return waypoint_time_s(scene, earlier_waypoints + std::max(1, n_stage / 2));
}

}  // namespace isac
