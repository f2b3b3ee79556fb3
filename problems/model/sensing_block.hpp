// SensingBlock: the targets of a scene in an Nlp, shared by every UAV that senses them.
//
// For each target j the block holds, as parameters, the position estimate used in design and
// the FIM of all earlier hovering points at it (with the design prior of clarification 10);
// `fim(j, hovers)` adds the information of any hovering points, of any number of trajectory
// blocks (each with its own UAV's altitude), and `crb(j, hovers)` is CRB~ = tr(F^-1) of the
// sum, eq. (28), m^2. Every UAV's points about a target add up in one FIM: that is what
// several UAVs sensing one target means (eqs. 22-25 summed over UAVs).
//
// Blocks added (names carry the prefix given to `add`; with one target "target" and
// "earlier_fim", with several "target1", "earlier_fim1", ...):
//   target       the estimate (target_x, target_y), m
//   earlier_fim  a, b, c, det of the earlier FIM [a c; c b] (det = a b - c^2), 1/m^2, 1/m^4
//   target_track with track_slots > 0 (a moving target, issue 22): where the design sees the
//                target at each hovering slot, x1, y1, x2, y2, ..., m; the k-th hovering point
//                of every UAV's HoverPoints is seen against slot k (the UAVs hover in step);
//                with track_samples S > 1, S such tracks one after the other, and the
//                information is the mean over them (a robust design)
//   earlier_fim_samples  with RobustCriterion::expected_crb (tracks, S samples, no state
//                target): per sample s the earlier FIM a_s, b_s, c_s, det_s at that sample;
//                target j's CRB~ is then the mean over s of tr((earlier_s + F(track s))^-1)
//                (the earlier_fim block is unused)
//   target_state for a target whose velocity is estimated (state_targets, with tracks): its
//                CRB~ is the posterior CRB of moving_target.hpp: the earlier information
//                p_a, p_b, p_c, q_a, ..., r_c, the slot times t1, t2, ... (s) and the time of
//                the CRB (s)
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "isac/expr/expr.hpp"
#include "isac/problems/model/isac_model.hpp"
#include "isac/problems/model/moving_target.hpp"
#include "isac/problems/model/objective_names.hpp"
#include "isac/problems/model/trajectory_block.hpp"
#include "isac/problems/nlp/nlp.hpp"

namespace isac {

class SensingBlock {
 public:
  static SensingBlock add(Nlp& nlp, const SceneConstants& scene, int n_targets = 1,
                          const std::string& prefix = "", int track_slots = 0,
                          const std::vector<bool>& state_targets = {}, int track_samples = 1,
                          RobustCriterion criterion = RobustCriterion::mean_information);

  int n_targets() const { return static_cast<int>(targets_.size()); }
  const expr::Expr& target_x(int j) const { return tx_[j]; }
  const expr::Expr& target_y(int j) const { return ty_[j]; }
  // The earlier FIM of target j plus that of every hovering point in `hovers`.
  Fim<expr::Expr> fim(int j, const std::vector<HoverPoints>& hovers) const;
  expr::Expr crb(int j, const std::vector<HoverPoints>& hovers) const;

  // Parameter values of target j: its estimate (m) and the earlier FIM at it, which the caller
  // passes with the design prior already added (with_design_prior(scene, fim of the earlier
  // hovering points); nothing adds it here). Throws std::invalid_argument for a j outside
  // 0 .. n_targets() - 1.
  void set(ParameterValues& p, int j, const Vec2& estimate, const Fim<double>& earlier) const;
  // Target j's positions at the hovering slots (track_slots of them). Throws
  // std::invalid_argument for a block without tracks or a track of another length.
  void set_track(ParameterValues& p, int j, const std::vector<Vec2>& track) const;
  int track_slots() const { return track_slots_; }
  bool expected_crb() const { return !earlier_samples_.empty(); }
  // Target j's earlier FIM at each sample (expected_crb only), with the design prior already
  // added. Throws std::invalid_argument without expected_crb or for another number of FIMs.
  void set_earlier_samples(ParameterValues& p, int j,
                           const std::vector<Fim<double>>& earlier) const;
  // Target j's state information, slot times and CRB time (a state target only; throws
  // std::invalid_argument otherwise or for slot times of another length).
  void set_state(ParameterValues& p, int j, const StateInformation<double>& earlier,
                 const std::vector<double>& slot_times_s, double crb_time_s) const;

  const ParameterBlock& target_block(int j) const { return targets_[j]; }
  const ParameterBlock& earlier_fim_block(int j) const { return earlier_[j]; }

 private:
  // Throws std::invalid_argument (naming `who`) unless h has one point per track slot.
  void check_slots(const HoverPoints& h, const char* who) const;
  expr::Expr expected_crb_of(int j, const std::vector<HoverPoints>& hovers) const;

  SceneConstants scene_;
  int track_slots_ = 0;
  int track_samples_ = 1;  // tracks per target (robust designs: the mean of their information)
  std::vector<ParameterBlock> targets_, earlier_, tracks_;
  std::vector<ParameterBlock> earlier_samples_;                   // expected_crb: per target
  std::vector<std::vector<Fim<expr::Expr>>> earlier_sample_fim_;  // per target, per sample
  std::vector<std::vector<expr::Expr>> track_xy_;                 // per target: x1, y1, x2, y2, ...
  std::vector<std::optional<ParameterBlock>> states_;  // per target: its target_state block
  std::vector<std::vector<expr::Expr>> state_;         // 9 information, the slot times, t_crb
  std::vector<expr::Expr> tx_, ty_;
  std::vector<Fim<expr::Expr>> earlier_fim_;
};

}  // namespace isac
