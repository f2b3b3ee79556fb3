// One stage of U >= 1 UAVs and T >= 1 targets as one exact NLP: U trajectory blocks, one
// shared sensing block over T targets (docs/MULTI_UAV.md, "The model"). The single UAV is the
// case U = T = 1: this is the direct P2(m) of eq. (40) for every scaling and objective.
//
//   target_objective "sum" (C = sum_j CRB~_j):
//     min   w_crb C(S_1..S_U) - w_rate sum_u Rbar_u(S_u)
//   target_objective "worst" (epigraph variable t, the block "worst_crb", m^2):
//     min   w_crb t - w_rate sum_u Rbar_u(S_u)    s.t.  CRB~_j(S_1..S_U) - t <= 0 for every j
//   scaling "log": w_crb ln C (or ln t) - w_rate ln R, R = (1/U) sum_u Rbar_u
//   s.t.  per UAV u: speed_1..N, energy (TrajectoryBlock::add_speed_limits / add_energy_limit),
//         box as bounds
//         objective "rate-floor": (R - R_min) / B >= 0;  "crb-cap": C / C_max - 1 <= 0 (per
//         target for "worst"), on the exact R and C
//         per pair a < b and slot i: ||s_a(i) - s_b(i)||^2 / d_min^2 >= 1  (min_separation_m > 0)
// with the weights of objective_weights: the rate term is the mean over the UAVs of their
// running mean rates, so that eta weighs the same two quantities for any number of UAVs (with
// the sum, a second UAV doubled the rate's weight and a fleet's design at eta leaned to
// communication: docs/MULTI_UAV.md).
// CRB~_j sums the hovering points of every UAV about target j (SensingBlock) with the earlier
// FIM of target j and the design prior. Rbar_u is UAV u's running mean rate to the user it
// serves, over its earlier waypoints and this stage's; with user_tracks the rate at slot i
// uses the user's position at slot i. A user served by several UAVs receives the sum of their
// rates (each UAV its own channel), so sum_u Rbar_u is also what the users receive.
//
// Everything except the waypoints (and t) is a parameter: starts, budgets, target estimates,
// earlier FIMs, earlier rate sums and counts, the weights, the floor and cap, 1 / d_min^2 and
// the user tracks.
// One compiled NLP therefore serves every stage of the same shape (shape_key): a new stage
// only changes parameter values (parameters()).
#pragma once

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "isac/problems/model/moving_target.hpp"
#include "isac/problems/model/objective_names.hpp"
#include "isac/problems/model/sensing_block.hpp"
#include "isac/problems/model/trajectory_block.hpp"
#include "isac/problems/nlp/nlp.hpp"

namespace isac {

// Relative tolerance of the exact feasibility checks (evaluate_multi_uav_stage).
constexpr double kFeasibilityTolerance = 1e-6;

struct MultiUavStage;
// The hovering slots a stage's target tracks give (0: still targets, no tracks).
int track_slots(const MultiUavStage& stage);
// Per target, whether its CRB~ is the posterior CRB of its state (target_states; empty: none).
std::vector<bool> state_targets(const MultiUavStage& stage);
// Sets the sensing block's tracks and states of `stage` (its target_tracks, target_states):
// one writer for the direct NLP and the SCA subproblem.
void set_target_motion(const SensingBlock& sensing, ParameterValues& p, const MultiUavStage& stage);

struct MultiUavStage {
  SceneConstants scene;
  std::vector<UavConstants> uavs;        // UavConstants::user: the user it serves (fixed user)
  std::vector<Vec2> starts;              // s_u(0), m, one per UAV
  std::vector<double> energy_budgets_j;  // E_u, J, one per UAV
  std::vector<Vec2> target_estimates;    // m, one per target
  int n_waypoints = 0;
  double eta = 0.5;
  double min_separation_m = 0.0;  // 0: no separation constraint
  // "sum": eta sum_j CRB~_j; "worst": eta max_j CRB~_j (an epigraph variable).
  TargetObjective target_objective = TargetObjective::sum;
  // Earlier stages (empty: the first stage). Per target: the FIM of every UAV's earlier
  // hovering points at its estimate, without the design prior (the NLP adds it). Per UAV: the
  // sum of R(n) over its earlier waypoints, bit/s. Every UAV flew earlier_waypoints before.
  std::vector<Fim<double>> earlier_fims;
  std::vector<double> earlier_rate_sums_bps;
  int earlier_waypoints = 0;
  // Moving users (optional): per UAV, its user's position at each of the stage's n_waypoints
  // slots, m (problems/model/fleet.hpp user_position_at). Empty: every user at UavConstants::user.
  std::vector<std::vector<Vec2>> user_tracks;
  // Moving targets (optional, issue 22): per target, where the design sees it at each of the
  // stage's hovering slots (hover_indices(n_waypoints, mu), in order), m: its predicted track.
  // Empty: every target at its target_estimates entry (still targets).
  std::vector<std::vector<Vec2>> target_tracks;
  // Robust designs: target_tracks[j] holds this many tracks one after the other (each one
  // position per hovering slot); with mean_information (below) the design's information is
  // their mean (weights 1 / this).
  int target_track_samples = 1;
  // Robust designs (target_track_samples > 1): with expected_crb, target j's CRB~ is the mean
  // over its samples s of tr(F_s^-1), F_s = earlier_sample_fims[j][s] (its own earlier
  // information, without the design prior: the NLP adds it) plus the stage's hovering points
  // against track s; earlier_fims is then unused. With mean_information, the CRB~ of the
  // samples' mean information (earlier_fims[j] plus the mean over the tracks). Targets whose
  // velocity is estimated take mean_information only.
  RobustCriterion robust_criterion = RobustCriterion::mean_information;
  std::vector<std::vector<Fim<double>>> earlier_sample_fims;  // expected_crb: per target, sample
  // Targets whose velocity is estimated (optional, with target_tracks): per target, what its
  // CRB~ is then: the posterior CRB of its position at crb_time_s from the information about
  // its state (p0, v) (problems/model/moving_target.hpp), `earlier` (the prior's, the design
  // prior I / L^2 on the position, and every earlier hovering point's along the track) plus the
  // stage's hovering points, slot k at slot_times_s[k]. A target with estimated false keeps the
  // position-only CRB~. Empty: every target's CRB~ is the position-only one.
  struct TargetState {
    bool estimated = false;
    StateInformation<double> earlier;
    std::vector<double> slot_times_s;
    double crb_time_s = 0.0;
  };
  std::vector<TargetState> target_states;
  // Per UAV, the speed of its straight start path (problems/model/fleet_paths.hpp), m/s. Empty:
  // UavStageStart's default (20 m/s) for every UAV.
  std::vector<double> vstr_mps;

  // The objective (docs/MULTI_UAV.md "Objectives"; for U = T = 1 the paper's, with clarification
  // 3's scalings and the project's log scaling of docs/METHODS.md). With the sensing term C = sum_j
  // CRB~_j ("sum") or max_j CRB~_j
  // ("worst") and the rate term R = (1/U) sum_u Rbar_u (the mean over the UAVs):
  //   "weighted", scaling "paper":      J = eta C - (1 - eta) R / B
  //   "weighted", scaling "reference":  J = eta C / C_ref - (1 - eta) R / R_ref, both refs at
  //                                     the stage's straight start paths (fleet_start_paths),
  //                                     earlier stages included
  //   "weighted", scaling "log":        J = eta ln(C / 1 m^2) - (1 - eta) ln(R / 1 bit/s)
  //   "rate-floor":  min C  s.t.  R >= rate_floor_bps  (the fleet's mean rate)
  //   "crb-cap":     max R  s.t.  C <= crb_cap_m2      ("worst": every CRB~_j <= C_max)
  // In a mission R and C are the running whole-mission values (earlier stages are data).
  DesignObjective objective = DesignObjective::weighted;
  ObjectiveScaling scaling = ObjectiveScaling::paper;
  double rate_floor_bps = 0.0;  // R_min of "rate-floor", bit/s, >= 0
  double crb_cap_m2 = 1.0;      // C_max of "crb-cap", m^2, > 0
  // "rate-floor", when > 0: R_min = this fraction of the stage's comm-only design's R (the
  // designer makes that design first; rate_floor_bps is then ignored), in [0, 1].
  double rate_floor_fraction = 0.0;
  // "crb-cap", when > 0: C_max = this factor times the stage's sensing-only design's C (the
  // designer makes that design first; crb_cap_m2 is then ignored), 0 or in [1, kMaxCrbCapFactor].
  double crb_cap_factor = 0.0;
  // A relative bound held from the previous stage (the mission horizon; NAN: none): the bound is
  // then the tighter of its own and this, within what the extreme design reaches (the floor
  // min(R, max(held, f R)), the cap max(C, min(held, k C))), so that a lexicographic end's
  // slack is spent once per mission, not once per stage.
  double held_bound = std::numeric_limits<double>::quiet_NaN();
  // Optional start paths for the designer, one per UAV of n_waypoints (empty: the start
  // families'). Not part of the shape.
  std::vector<std::vector<Vec2>> initial_paths;
};

// The weights of the objective above, the one definition every formulation and evaluation
// uses. J = crb C - rate sum_u Rbar_u, or with `logarithmic` J = crb ln C - rate ln R:
//   weighted paper      crb = eta,          rate = (1 - eta) / (U B)
//   weighted reference  crb = eta / C_ref,  rate = (1 - eta) / (U R_ref)
//   weighted log        crb = eta,          rate = 1 - eta            (logarithmic)
//   rate-floor          crb = 1,            rate = 0
//   crb-cap             crb = 0,            rate = 1 / (U B)
// (the rate weight of the linear forms applies to the sum over the UAVs: (1 - eta) / (U B) on
// the sum is (1 - eta) / B on the mean).
struct FleetObjectiveWeights {
  double crb = 0.0;   // 1/m^2 (dimensionless when logarithmic)
  double rate = 0.0;  // 1/(bit/s) (dimensionless when logarithmic)
  bool logarithmic = false;
};
FleetObjectiveWeights objective_weights(const MultiUavStage& stage);

// The pieces of the objectives that the exact NLP and the SCA subproblem share (each on its
// own R and CRB~: the exact ones, or their models):
//  - R as an expression: one UAV's rate, or the mean of several.
//  - The floor or cap of stage.objective: (R - R_min) / B >= 0 ("rate_floor"), or
//    C / C_max - 1 <= 0 ("crb_cap"; per target, "crb_cap_<j>", for "worst"), with R_min or
//    C_max the block returned (empty for "weighted"), whose value set_objective_bound sets.
expr::Expr rate_mean_of(const std::vector<expr::Expr>& rates);
ParameterBlock add_objective_bound(Nlp& nlp, const MultiUavStage& stage,
                                   const expr::Expr& rate_mean,
                                   const std::vector<expr::Expr>& crbs);
void set_objective_bound(ParameterValues& p, const ParameterBlock& block,
                         const MultiUavStage& stage);

// J of the weights at the sensing term C (m^2) and the rates of the UAVs (bit/s).
double objective_value(const FleetObjectiveWeights& w, double sensing_m2,
                       const std::vector<double>& rates_bps);

// The size of the objective's terms, |crb C| + |rate sum_u Rbar_u| (|crb| + |rate| when
// logarithmic: the terms of its first-order model): the scale for solver tolerances and the
// SCA's proximal weight. J itself can be 0 (reference scaling on its start path).
double objective_magnitude(const FleetObjectiveWeights& w, double sensing_m2,
                           const std::vector<double>& rates_bps);

// Throws std::invalid_argument naming the field, its value and what is allowed, for a stage
// whose sizes or values do not fit (uavs empty, one entry per UAV / target / slot, eta in
// [0, 1], min_separation_m >= 0, a floor >= 0, a cap > 0, ...).
void check_multi_uav_stage(const MultiUavStage& stage);

// What a compiled MultiUavStageNlp depends on beyond its parameters: U, T, N, every constant of
// the scene and of each UAV (exact, hexadecimal), the target objective, the objective (weighted,
// rate-floor, crb-cap) and whether it is logarithmic, whether there is a separation constraint
// and whether there are user tracks. Equal keys: one compiled NLP
// serves both stages (set parameters(stage)).
std::string multi_uav_shape_key(const MultiUavStage& stage);

// The largest MultiUavStage::crb_cap_factor (and design.crb_cap_factor's range in the key table).
inline constexpr double kMaxCrbCapFactor = 1e6;

// The stage under the exact model (P(V) without smoothing), at the design target estimates.
struct MultiUavStageMetrics {
  double objective = 0.0;             // J as above (t = the largest CRB~ for "worst")
  std::vector<double> crb_m2;         // per target: CRB~ with earlier stages and prior, m^2
  std::vector<double> rate_avg_bps;   // per UAV: Rbar, bit/s
  double sensing_m2 = 0.0;            // C: the sum or the largest of crb_m2, m^2
  double rate_mean_bps = 0.0;         // R: the mean of rate_avg_bps, bit/s
  std::vector<double> energy_j;       // per UAV: this stage's exact energy, J
  std::vector<double> max_speed_mps;  // per UAV
  double min_distance_m = 0.0;        // least distance of two UAVs over the slots (inf: U = 1)
  // Of speed, box and energy of every UAV and of the separation (0 when feasible); relative:
  // v / Vmax - 1, E / E_u - 1, 1 - d / d_min, the box relative to the area.
  double max_relative_violation = 0.0;
  double separation_violation = 0.0;  // 1 - min_distance / d_min (<= 0 when kept)
  // The floor or cap alone: 1 - R / R_min or C / C_max - 1 (<= 0 when met; 0 for "weighted"),
  // and whether it is met within kFeasibilityTolerance. Part of max_relative_violation.
  double constraint_violation = 0.0;
  bool constraint_met = true;
  bool feasible = false;  // max_relative_violation <= kFeasibilityTolerance
};

MultiUavStageMetrics evaluate_multi_uav_stage(const MultiUavStage& stage,
                                              const std::vector<std::vector<Vec2>>& paths);

class MultiUavStageNlp {
 public:
  // start_paths: one path of n_waypoints per UAV (m). Throws std::invalid_argument naming the
  // field when the stage does not pass check_multi_uav_stage or the paths' sizes do not agree.
  // `name`: the Nlp's (the problem set names its entries' NLPs after the entry).
  MultiUavStageNlp(const MultiUavStage& stage, const std::vector<std::vector<Vec2>>& start_paths,
                   const std::string& name = "multi_uav_P2");

  const Nlp& nlp() const { return nlp_; }
  const std::vector<TrajectoryBlock>& trajectories() const { return uavs_; }
  const SensingBlock& sensing() const { return sensing_; }
  // The epigraph variable t of "worst" (none for "sum", nor for "crb-cap", whose objective has
  // no sensing term).
  const std::optional<VariableBlock>& worst_crb_block() const { return worst_; }
  const ParameterBlock& weights_block() const { return weights_; }
  // Per UAV, its user's positions per slot (only with user tracks).
  const std::vector<ParameterBlock>& user_track_blocks() const { return tracks_; }

  // The parameter values of `stage` (by handle), which must have this NLP's shape (throws
  // std::invalid_argument naming the difference otherwise): CompiledNlp::set_parameters.
  ParameterValues parameters(const MultiUavStage& stage) const;

  // Waypoints of every UAV (m) from a variable vector, and back. `variables` sets t of "worst"
  // to the largest CRB~ of `paths` for `stage` (the constructor's stage when not given), so
  // the start point is feasible for the epigraph constraints.
  std::vector<std::vector<Vec2>> waypoints(const std::vector<double>& x) const;
  std::vector<double> variables(const std::vector<std::vector<Vec2>>& paths) const;
  std::vector<double> variables(const std::vector<std::vector<Vec2>>& paths,
                                const MultiUavStage& stage) const;

 private:
  MultiUavStage stage_;
  std::string shape_;
  Nlp nlp_;
  std::vector<TrajectoryBlock> uavs_;
  SensingBlock sensing_;
  std::optional<VariableBlock> worst_;
  ParameterBlock weights_, separation_, bounds_;
  std::vector<ParameterBlock> tracks_;
};

}  // namespace isac
