// The ISAC-UAV scenario: every parameter of ../shared/MODEL.md's key table, in SI units.
//
// Contract
//  - Fields hold SI values (m, s, W, J, Hz); decibel keys of the table are kept in dB
//    (their key names say so) and converted by the derived accessors below.
//  - `default_scenario()` is the embedded default (Tables I and II of the paper, the
//    Fig. 4 setting). Scenario files (TOML) and `--set section.key=value` overrides use
//    the key names of the MODEL.md table; see scenario_io.hpp.
//  - A Scenario is plain data: validate it with `validate_scenario` (scenario_io.hpp)
//    before use; the model code assumes a valid one.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "isac/problems/model/energy_charging.hpp"
#include "isac/problems/model/objective_names.hpp"

namespace isac {

using Vec2 = std::array<double, 2>;  // a ground position [x, y] in m

// Rotary-wing propulsion model of eq. (29), Table I.
struct PropulsionParams {
  double p0 = 80.0;     // blade profile power in hover, W
  double pi = 88.6;     // induced power in hover, W
  double utip = 120.0;  // rotor blade tip speed, m/s
  double v0 = 4.03;     // mean rotor induced velocity in hover, m/s
  double d0 = 0.6;      // fuselage drag ratio, dimensionless
  double rho = 1.225;   // air density, kg/m^3
  double s = 0.05;      // rotor solidity, dimensionless (clarification 1: not m^3)
  double a = 0.503;     // rotor disc area, m^2
  // Speed exponent of the parasite term 0.5 D0 rho s A V^e: 3 as in eq. (29) (drag force ~ V^2
  // times speed), or 2, the variant of some public code of this system (issue 9 item 5).
  int parasite_exponent = 3;

  // Every field, as doubles (the cache keys, problems/model/isac_model.hpp).
  template <class F>
  void for_each_field(F&& f) const {
    for (double v : {p0, pi, utip, v0, d0, rho, s, a, static_cast<double>(parasite_exponent)}) {
      f(v);
    }
  }
};
static_assert(sizeof(PropulsionParams) == 9 * sizeof(double),
              "PropulsionParams gained a field: list it in PropulsionParams::for_each_field");

struct ChannelParams {
  double alpha0_db = -50.0;       // comm reference channel gain at 1 m, dB
  double beta0_db = -47.0;        // radar reference channel gain at 1 m, dB
  double n0_dbm_per_hz = -170.0;  // noise power spectral density, dBm/Hz
  double bandwidth_hz = 1e6;      // B, Hz
  double power_dbm = 20.0;        // transmit power P, dBm
  double processing_gain = 0.1;   // Gp as a fraction of B (Gp = processing_gain * B)
  double a = 10.0;                // range-noise constant a of eq. (19), dimensionless
};

struct UavParams {
  double altitude_m = 200.0;  // H
  double vmax_mps = 30.0;     // Vmax
  double flight_s = 1.5;      // Tf, flight time between consecutive waypoints
  double hover_s = 1.0;       // Th, hover time at a hovering point
  double vstr_mps = 20.0;     // Vstr, speed of the straight initial path
  int mu = 5;                 // every mu-th waypoint is a hovering point
  Vec2 base{100.0, 100.0};    // charging base b, m
  double energy_j = 35000.0;  // E_tot, J
  PropulsionParams power;
  // What a flown stage is charged (problems/model/energy_charging.hpp): its exact energy, or
  // the V^2 variant's (designs use the exact P(V) either way).
  EnergyCharging energy_charging = EnergyCharging::exact;
};

struct AreaParams {
  double lx_m = 1500.0;
  double ly_m = 1500.0;
};

struct SceneParams {
  Vec2 user{1300.0, 1200.0};         // communication user c, m
  Vec2 target{200.0, 1300.0};        // true target t, m (used for evaluation only)
  Vec2 target_guess{1200.0, 700.0};  // initial target estimate, m (used for design)
};

struct DesignParams {
  double eta = 0.8;                                    // weight of the CRB in the objective, [0, 1]
  int n_stage = 25;                                    // N_stg, waypoints per stage
  std::string method = "sca";                          // "sca", "direct" or "sca+direct"
  ObjectiveScaling scaling = ObjectiveScaling::paper;  // clarification 3; log: docs/METHODS.md
  // What a stage design optimises (problems/model/objective_names.hpp): weighted (J of the
  // scaling above), rate-floor (min CRB~ s.t. Rbar >= rate_floor_bps) or crb-cap (max Rbar
  // s.t. CRB~ <= crb_cap_m2); in a mission both bind the running whole-mission
  // quantities (eqs. 33, 35-39) at every stage.
  DesignObjective objective = DesignObjective::weighted;
  double rate_floor_bps = 0.0;  // R_min, bit/s (rate-floor only)
  // rate-floor only, when > 0: each stage's floor is this fraction of the running mean rate of
  // that stage's comm-only design (the same earlier stages), and rate_floor_bps is ignored. A
  // floor every stage can meet, unlike a fixed floor above stage 1's comm-only rate.
  double rate_floor_fraction = 0.0;
  double crb_cap_m2 = 1.0;  // C_max, m^2 (crb-cap only)
  // crb-cap only, when > 0 (then >= 1): each stage's cap is this factor times the CRB~ of that
  // stage's sensing-only design, and crb_cap_m2 is ignored. Just above 1 it is the sensing end
  // completed lexicographically: the most rate at (nearly) the least CRB~.
  double crb_cap_factor = 0.0;
  // What a mission designs at each stage: the stage alone (the paper's Algorithm 1), or the
  // stage with a forecast of the rest of the mission (estimation/mission.hpp); floors and caps
  // then bind the forecast final mission values. The default because it measures better on the
  // default objective (docs/METHODS.md "Mission-level design").
  DesignHorizon horizon = DesignHorizon::mission;
  // Multistart: comma-separated start families (problems/model/start_paths.hpp start_families()),
  // or "auto": the method's default (design/stage_design.hpp default_starts).
  std::string starts = "auto";
  // The NLP solver of the stage methods (solvers/solver_catalog.hpp).
  std::string solver = "ipopt";
  // Several UAVs (issue 10, problems/model/fleet.hpp): the least distance between any two UAVs at
  // every time slot, m (0: none), and the objective over several targets: the sum of their CRB~
  // or the worst (largest) one.
  double min_separation_m = 0.0;
  TargetObjective target_objective = TargetObjective::sum;
  // Robust design (issue 22): each stage designs for this many points of the targets' posterior
  // (problems/model/target_design.cpp design_hypotheses; 2n: the cubature points, n = 2, or 4
  // with an estimated velocity), not at the point estimate. 0: the point estimate.
  int robust = 0;
  // What a robust design minimises over those points (problems/model/objective_names.hpp): the
  // CRB~ of their mean information, or the mean of their CRB~s (the expected CRB).
  RobustCriterion robust_criterion = RobustCriterion::mean_information;
};

// The fleet (issue 10): TOML arrays of tables [[uav]], [[user]] and [[target]]. An empty array
// stands for the single-UAV keys: no [[uav]] is the one UAV of [uav] serving user 0, no
// [[user]] the one user scene.user, no [[target]] the one target scene.target with the guess
// scene.target_guess. So a scenario without arrays is the U = T = 1 case it always was;
// problems/model/fleet.hpp resolves either form into one list per kind.
struct FleetUavParams : UavParams {
  int user = 0;  // index of the user this UAV serves (0-based into the users)
};

struct UserParams {
  Vec2 position{1300.0, 1200.0};  // m, at mission time 0
  // A moving user with a known track: position + velocity t (t the mission time, s), held
  // inside the area. {0, 0}: a fixed user.
  Vec2 velocity_mps{0.0, 0.0};
};

// A target: where it is, how it moves, and what the design and the tracker know of it
// (issue 22, MODEL.md "Moving targets"). It moves with a constant velocity, p(t) = position +
// velocity_mps t (t the mission time, s; it may leave the area), or with accel_noise_mps2 > 0 a
// random walk of the velocity about it (estimation/target_truth.hpp). The prior is Gaussian: its
// mean is (guess, guess_velocity_mps) at mission time 0, its standard deviations the two
// prior_*_std keys. The defaults are the paper's still target, tracked as it always was: the
// velocity known (prior_velocity_std_mps = 0: the tracker and the design take
// guess_velocity_mps as exact, and with it 0 the results are today's bit for bit) and no prior
// on the position (prior_position_std_m = 0: a flat prior over the area).
struct TargetParams {
  Vec2 position{200.0, 1300.0};         // true position at mission time 0, m (evaluation only)
  Vec2 guess{1200.0, 700.0};            // initial estimate, m (design; the prior's mean)
  Vec2 velocity_mps{0.0, 0.0};          // true velocity, m/s (evaluation only)
  Vec2 guess_velocity_mps{0.0, 0.0};    // the prior's mean velocity, m/s
  double prior_position_std_m = 0.0;    // per axis, m; 0: no prior on the position (flat)
  double prior_velocity_std_mps = 0.0;  // per axis, m/s; 0: the velocity is known (the guess's)
  // Process noise: white acceleration of this standard deviation over one second per axis, so
  // that the velocity is a random walk whose increment over dt has the variance
  // accel_noise_mps2^2 dt (1 s) (the continuous white-noise acceleration model; the truth and
  // the tracker share it). 0: the constant velocity above exactly.
  double accel_noise_mps2 = 0.0;

  // The paper's target: still, known to be, no position prior (every motion key at its default).
  bool plain() const {
    return velocity_mps == Vec2{0.0, 0.0} && guess_velocity_mps == Vec2{0.0, 0.0} &&
           prior_position_std_m == 0.0 && prior_velocity_std_mps == 0.0 && accel_noise_mps2 == 0.0;
  }
};

struct FleetParams {
  std::vector<FleetUavParams> uavs;
  std::vector<UserParams> users;
  std::vector<TargetParams> targets;
  bool empty() const { return uavs.empty() && users.empty() && targets.empty(); }
};

struct EstimationParams {
  int runs = 100;          // Monte Carlo runs
  std::uint64_t seed = 1;  // RNG seed (a file or --set: 0 to 2^63 - 1, TOML's integers)
};

struct Scenario {
  ChannelParams channel;
  UavParams uav;
  AreaParams area;
  SceneParams scene;
  DesignParams design;
  EstimationParams estimation;
  FleetParams fleet;  // empty: the single-UAV scenario above

  // Derived quantities (linear units). dB -> linear is 10^(dB/10); dBm -> W is 10^((dBm-30)/10).
  // The paper leaves the reference-distance units of alpha0, beta0 and a implicit; the units
  // below are the ones that make eqs. (3), (19) and w_k dimensionally consistent.
  double noise_power_w() const;      // sigma0^2 = N0 B, W (N0 in W/Hz)
  double tx_power_w() const;         // P, W
  double alpha0() const;             // comm gain at the 1 m reference distance, m^2
  double beta0() const;              // radar gain at the 1 m reference distance, linear
  double processing_gain() const;    // Gp = processing_gain * B, dimensionless
  double comm_snr_at_1m() const;     // P alpha0 / sigma0^2, m^2: R(n) = B log2(1 + this / d_c^2)
  double sensing_gamma() const;      // gamma = P Gp beta0 / (a sigma0^2), m^2:
                                     // w_k = gamma / d_k^6 + 8 / d_k^4 in 1/m^4
  double range_noise_coeff() const;  // 1 / gamma = a sigma0^2 / (P Gp beta0), 1/m^2:
                                     // sigma_k^2 = this * d_k^4 in m^2 (eq. 19)
};

Scenario default_scenario();

}  // namespace isac
