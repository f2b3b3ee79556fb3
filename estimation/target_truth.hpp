// The simulated truth of one target's motion (MODEL.md "Moving targets"): a constant velocity,
// or with process noise the continuous white-noise acceleration model.
//
// Contract
//  - The state per axis is (position, velocity). Between two times t < t' (dt = t' - t) it moves
//    as x' = F x + w, F = [1 dt; 0 1], w ~ N(0, q [dt^3/3 dt^2/2; dt^2/2 dt]) with
//    q = accel_noise_mps2^2 (1 s) (TargetParams::accel_noise_mps2): the exact discretisation of
//    the continuous model, so the distribution of the path at the times asked for does not
//    depend on which other times were asked for.
//  - The path is drawn lazily, forward in time, from its own random stream (one per target and
//    seed, apart from the measurement noise's: with accel_noise_mps2 = 0 nothing is drawn and
//    every measurement is what it was without process noise, bit for bit).
//  - at(t) answers any time that was drawn (advance_through) and any time later than all of
//    them (it draws it); a new time earlier than the last one drawn would need a bridge between
//    two drawn states and throws std::logic_error (a mission draws each stage's hover times and
//    its end once, for every UAV at once, before it measures: mission.cpp fly_stage).
//  - Without process noise at(t) is TargetMotion::at(t) with the same arithmetic.
//  - Units: m, s, m/s.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "isac/problems/model/moving_target.hpp"
#include "isac/problems/model/process_noise.hpp"
#include "isac/problems/scenario/scenario.hpp"

namespace isac {

class TargetTruth {
 public:
  // From mission time 0 at (target.position, target.velocity_mps); `seed` picks the stream.
  TargetTruth(const TargetParams& target, std::uint64_t seed);

  // Draws the path at every time of `times_s` not drawn yet (in increasing order).
  void advance_through(std::vector<double> times_s);
  // The position at `time_s` (see the contract), m.
  Vec2 at(double time_s);
  // The state at `time_s` (as at()).
  TargetState state_at(double time_s);

  const TargetMotion& mean_motion() const { return motion_; }
  bool noisy() const { return accel_noise_mps2_ > 0.0; }
  // Every state drawn so far, in time order (empty without process noise).
  const std::vector<TargetState>& drawn() const { return drawn_; }

 private:
  TargetMotion motion_;
  double accel_noise_mps2_ = 0.0;
  std::mt19937_64 rng_;
  std::vector<TargetState> drawn_;  // increasing times, after time 0
};

}  // namespace isac
