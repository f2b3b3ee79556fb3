// A moving target's motion (TargetMotion), the prior of its state (TargetPrior), hovering points
// with their times (TimedHover), and the information about its state and the posterior CRB of
// its position (issue 22,
// MODEL.md "Moving targets"), for numbers and for expressions alike (one definition: the design's
// NLPs, their evaluation and the mission use these templates).
//
// The state theta = (p0, v): the position at mission time 0 and the velocity. A hovering point at
// time t whose position FIM about the target (where it is at t) is B = fim_of_hover_point adds
// [B, t B; t B, t^2 B] to the 4 x 4 information J = [P Q; Q R] (2 x 2 symmetric blocks; Q is
// symmetric because every B is). The posterior CRB of the position at time t is
// trace(A J^-1 A^T), A = [I, t I]: with the state moved to (p(t), v), J' = [P, Q'; Q', R'],
// Q' = Q - t P, R' = R - 2 t Q + t^2 P, and the position block of J'^-1 is the inverse of the
// Schur complement S = P - Q' R'^-1 Q'. With d = det R' and S d = P d - Q' adj(R') Q',
// trace(S^-1) = d (Sd_a + Sd_b) / (Sd_a Sd_b - Sd_c^2), one division.
#pragma once

#include "isac/problems/model/isac_model.hpp"
#include "isac/problems/scenario/scenario.hpp"

namespace isac {

// A target moving with a constant velocity: at(t) = position + velocity_mps t, m.
struct TargetMotion {
  Vec2 position{};  // at mission time 0, m
  Vec2 velocity_mps{};
  Vec2 at(double time_s) const {
    return {position[0] + velocity_mps[0] * time_s, position[1] + velocity_mps[1] * time_s};
  }
  bool moves() const { return velocity_mps[0] != 0.0 || velocity_mps[1] != 0.0; }
};

// A target's state at one time: where, and how fast (a path with process noise is a list of
// these: estimation/target_truth.hpp, estimation/track_smoother.hpp).
struct TargetState {
  double time_s = 0.0;
  Vec2 position_m{};
  Vec2 velocity_mps{};
};

// The Gaussian prior of a target's state at mission time 0.
struct TargetPrior {
  Vec2 position_m{};              // mean of p0, m
  double position_std_m = 0.0;    // per axis, m; 0: no prior on the position (flat over the area)
  Vec2 velocity_mps{};            // mean of v, m/s
  double velocity_std_mps = 0.0;  // per axis, m/s; 0: v = velocity_mps is known (not estimated)
  // The process noise the tracker assumes (TargetParams::accel_noise_mps2), m/s^2 over 1 s: the
  // state then is (p0, v) plus the random walk (estimation/track_smoother.hpp). 0: none.
  double accel_noise_mps2 = 0.0;
  bool estimates_velocity() const { return velocity_std_mps > 0.0; }
  bool has_process_noise() const { return accel_noise_mps2 > 0.0; }
};

// The prior a scenario's target gives the design and the tracker (scenario.hpp TargetParams).
inline TargetPrior prior_of(const TargetParams& t) {
  return {t.guess, t.prior_position_std_m, t.guess_velocity_mps, t.prior_velocity_std_mps,
          t.accel_noise_mps2};
}

// One hovering point as the information sees it: where, when, and at which altitude.
struct TimedHover {
  Vec2 point{};
  double time_s = 0.0;
  double altitude_sq_m2 = 0.0;  // H^2 of the UAV that hovered there
};

template <class T>
struct Sym2 {  // [a c; c b]
  T a = T(0.0), b = T(0.0), c = T(0.0);
};

template <class T>
struct StateInformation {  // J = [P Q; Q R] about (p0, v): 1/m^2, 1/(m m/s), 1/(m/s)^2
  Sym2<T> p, q, r;
};

// J += [B, t B; t B, t^2 B] for one hovering point at time t.
template <class T, class S>
void add_hover(StateInformation<T>& j, const Fim<T>& b, const S& t) {
  const T ta = b.a * t, tb = b.b * t, tc = b.c * t;
  j.p.a += b.a, j.p.b += b.b, j.p.c += b.c;
  j.q.a += ta, j.q.b += tb, j.q.c += tc;
  j.r.a += ta * t, j.r.b += tb * t, j.r.c += tc * t;
}

// trace(A(t) J^-1 A(t)^T), m^2 (see the top). Not finite when J is singular.
template <class T, class S>
T position_crb_at(const StateInformation<T>& j, const S& t) {
  const Sym2<T>& p = j.p;
  const T qa = j.q.a - t * p.a, qb = j.q.b - t * p.b, qc = j.q.c - t * p.c;
  const T ra = j.r.a - 2.0 * t * j.q.a + t * t * p.a;
  const T rb = j.r.b - 2.0 * t * j.q.b + t * t * p.b;
  const T rc = j.r.c - 2.0 * t * j.q.c + t * t * p.c;
  const T d = ra * rb - rc * rc;
  // M = Q' adj(R'), adj(R') = [rb, -rc; -rc, ra]; X = M Q' (symmetric).
  const T m11 = qa * rb - qc * rc, m12 = qc * ra - qa * rc;
  const T m21 = qc * rb - qb * rc, m22 = qb * ra - qc * rc;
  const T sa = p.a * d - (m11 * qa + m12 * qc);
  const T sb = p.b * d - (m21 * qc + m22 * qb);
  const T sc = p.c * d - (m11 * qc + m12 * qb);
  return d * (sa + sb) / (sa * sb - sc * sc);
}

}  // namespace isac
