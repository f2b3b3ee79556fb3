#include "isac/estimation/target_truth.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace isac {
namespace {

std::mt19937_64 truth_stream(std::uint64_t seed) {
  // Apart from the measurement streams (mission.cpp stream_seed): a tag they never use.
  std::seed_seq seq{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                    0x74727574u /* "trut" */, 0x68u /* "h" */};
  return std::mt19937_64(seq);
}

}  // namespace

TargetTruth::TargetTruth(const TargetParams& target, std::uint64_t seed)
    : motion_{target.position, target.velocity_mps},
      accel_noise_mps2_(target.accel_noise_mps2),
      rng_(truth_stream(seed)) {}

void TargetTruth::advance_through(std::vector<double> times_s) {
  for (const double t : times_s)  // before sorting: a NaN cannot be sorted
    if (!std::isfinite(t) || t < 0.0)
      throw std::invalid_argument("TargetTruth: time " + std::to_string(t) +
                                  " s; times are finite and >= 0");
  if (!noisy()) return;
  std::sort(times_s.begin(), times_s.end());
  for (const double t : times_s) {
    if (t == 0.0) continue;  // the state at time 0 is given
    const double last = drawn_.empty() ? 0.0 : drawn_.back().time_s;
    if (t < last) {
      if (std::any_of(drawn_.begin(), drawn_.end(),
                      [t](const TargetState& s) { return s.time_s == t; }))
        continue;
      throw std::logic_error("TargetTruth: time " + std::to_string(t) +
                             " s is before the last drawn, " + std::to_string(last) +
                             " s; the path is drawn forward only");
    }
    if (t == last) continue;  // drawn already
    const TargetState from =
        drawn_.empty() ? TargetState{0.0, motion_.position, motion_.velocity_mps} : drawn_.back();
    const double dt = t - from.time_s;
    const NoiseFactor l = process_noise_factor(accel_noise_mps2_, dt);
    std::normal_distribution<double> unit(0.0, 1.0);
    TargetState next{t, {}, {}};
    for (int a = 0; a < 2; ++a) {
      const double z_p = unit(rng_), z_v = unit(rng_);
      next.position_m[a] = from.position_m[a] + dt * from.velocity_mps[a] + l.l11 * z_p;
      next.velocity_mps[a] = from.velocity_mps[a] + l.l21 * z_p + l.l22 * z_v;
    }
    drawn_.push_back(next);
  }
}

TargetState TargetTruth::state_at(double time_s) {
  if (!noisy()) return {time_s, motion_.at(time_s), motion_.velocity_mps};
  if (time_s == 0.0) return {0.0, motion_.position, motion_.velocity_mps};
  advance_through({time_s});
  for (const TargetState& s : drawn_)
    if (s.time_s == time_s) return s;
  throw std::logic_error("TargetTruth: time not drawn");  // advance_through drew it
}

Vec2 TargetTruth::at(double time_s) { return state_at(time_s).position_m; }

}  // namespace isac
