#include "isac/problems/model/sensing_block.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>

namespace isac {

using expr::Expr;

SensingBlock SensingBlock::add(Nlp& nlp, const SceneConstants& scene, int n_targets,
                               const std::string& prefix, int track_slots,
                               const std::vector<bool>& state_targets, int track_samples,
                               RobustCriterion criterion) {
  if (n_targets < 1) {
    throw std::invalid_argument("sensing block: n_targets = " + std::to_string(n_targets) +
                                ", expected >= 1");
  }
  if (track_slots < 0) {
    throw std::invalid_argument("sensing block: track_slots = " + std::to_string(track_slots) +
                                ", expected >= 0 (0: still targets)");
  }
  if (!state_targets.empty() && static_cast<int>(state_targets.size()) != n_targets) {
    throw std::invalid_argument("sensing block: state_targets has " +
                                std::to_string(state_targets.size()) + " entries for " +
                                std::to_string(n_targets) +
                                " target(s); expected none or one per target");
  }
  if (track_samples < 1) {
    throw std::invalid_argument("sensing block: track_samples = " + std::to_string(track_samples) +
                                ", expected >= 1");
  }
  const bool expected = criterion == RobustCriterion::expected_crb;
  if (expected &&
      std::find(state_targets.begin(), state_targets.end(), true) != state_targets.end()) {
    throw std::invalid_argument("sensing block: the expected CRB takes no state target");
  }
  SensingBlock b;
  b.scene_ = scene;
  b.track_slots_ = track_slots;
  b.track_samples_ = track_samples;
  for (int j = 0; j < n_targets; ++j) {
    const std::string id = n_targets == 1 ? "" : std::to_string(j + 1);
    const std::string t = prefix + "target" + id, f = prefix + "earlier_fim" + id;
    b.targets_.push_back(nlp.add_parameters(t, {t + "_x", t + "_y"}, {0.0, 0.0}));
    b.earlier_.push_back(
        nlp.add_parameters(f, {f + "_a", f + "_b", f + "_c", f + "_det"}, {0.0, 0.0, 0.0, 0.0}));
    const std::vector<Expr> target = nlp.expr(b.targets_.back());
    const std::vector<Expr> fim = nlp.expr(b.earlier_.back());
    b.tx_.push_back(target[0]);
    b.ty_.push_back(target[1]);
    b.earlier_fim_.push_back({fim[0], fim[1], fim[2], fim[3]});
    if (track_slots > 0) {
      const std::string tr = prefix + "target_track" + id;
      std::vector<std::string> names;
      for (int sample = 1; sample <= track_samples; ++sample) {
        // (fmt: GCC 12 warns, -Wrestrict, a false positive, on "_" + std::to_string here.)
        const std::string of = track_samples == 1 ? "" : fmt::format("_{}", sample);
        for (int k = 1; k <= track_slots; ++k) {
          names.push_back(tr + of + "_x" + std::to_string(k));
          names.push_back(tr + of + "_y" + std::to_string(k));
        }
      }
      b.tracks_.push_back(nlp.add_parameters(tr, names, std::vector<double>(names.size(), 0.0)));
      b.track_xy_.push_back(nlp.expr(b.tracks_.back()));
    }
    if (expected) {
      const std::string fs = prefix + "earlier_fim_samples" + id;
      std::vector<std::string> names;
      for (int sample = 1; sample <= track_samples; ++sample)
        for (const char* n : {"a", "b", "c", "det"})
          names.push_back(fmt::format("{}_{}_{}", fs, sample, n));
      b.earlier_samples_.push_back(
          nlp.add_parameters(fs, names, std::vector<double>(names.size(), 0.0)));
      const std::vector<Expr> e = nlp.expr(b.earlier_samples_.back());
      std::vector<Fim<Expr>> per_sample;
      for (std::size_t at = 0; at < e.size(); at += 4)
        per_sample.push_back({e[at], e[at + 1], e[at + 2], e[at + 3]});
      b.earlier_sample_fim_.push_back(per_sample);
    }
    if (!state_targets.empty() && state_targets[static_cast<std::size_t>(j)]) {
      const std::string st = prefix + "target_state" + id;
      std::vector<std::string> names;
      for (const char* n : {"p_a", "p_b", "p_c", "q_a", "q_b", "q_c", "r_a", "r_b", "r_c"})
        names.push_back(st + "_" + n);
      for (int k = 1; k <= track_slots; ++k) names.push_back(st + "_t" + std::to_string(k));
      names.push_back(st + "_t_crb");
      b.states_.push_back(nlp.add_parameters(st, names, std::vector<double>(names.size(), 0.0)));
      b.state_.push_back(nlp.expr(*b.states_.back()));
    } else {
      b.states_.push_back(std::nullopt);
      b.state_.push_back({});
    }
  }
  return b;
}

void SensingBlock::check_slots(const HoverPoints& h, const char* who) const {
  if (static_cast<int>(h.x.size()) != track_slots_) {
    throw std::invalid_argument(fmt::format("{}: {} hovering points against a track of {} slots",
                                            who, h.x.size(), track_slots_));
  }
}

Fim<Expr> SensingBlock::fim(int j, const std::vector<HoverPoints>& hovers) const {
  Fim<Expr> f = earlier_fim_.at(static_cast<std::size_t>(j));
  for (const HoverPoints& h : hovers) {
    if (track_slots_ > 0) {  // the tracks below
      check_slots(h, "SensingBlock::fim");
      continue;
    }
    for (std::size_t i = 0; i < h.x.size(); ++i) {
      f += fim_of_hover_point(scene_, h.uav, h.x[i], h.y[i], tx_[j], ty_[j]);
    }
  }
  if (track_slots_ == 0) return f;
  // Per track (robust: their mean), per UAV, per slot: evaluate_multi_uav_stage's order.
  const std::vector<Expr>& t = track_xy_.at(static_cast<std::size_t>(j));
  const double w = 1.0 / track_samples_;
  for (int sample = 0; sample < track_samples_; ++sample) {
    for (const HoverPoints& h : hovers) {
      for (std::size_t i = 0; i < h.x.size(); ++i) {
        const std::size_t at = 2 * (static_cast<std::size_t>(sample) * h.x.size() + i);
        Fim<Expr> one = fim_of_hover_point(scene_, h.uav, h.x[i], h.y[i], t[at], t[at + 1]);
        if (track_samples_ > 1) one = scaled(one, w);
        f += one;
      }
    }
  }
  return f;
}

Expr SensingBlock::crb(int j, const std::vector<HoverPoints>& hovers) const {
  if (expected_crb()) return expected_crb_of(j, hovers);
  const std::vector<Expr>& s = state_.at(static_cast<std::size_t>(j));
  if (s.empty()) return crb_of_fim(fim(j, hovers));
  // The posterior CRB of the moving state: the earlier information, every UAV's slot k against
  // the track at slot k's time.
  StateInformation<Expr> info;
  info.p = {s[0], s[1], s[2]}, info.q = {s[3], s[4], s[5]}, info.r = {s[6], s[7], s[8]};
  // A stage without a hovering slot (shorter than mu): the earlier information alone.
  if (track_slots_ == 0) return position_crb_at(info, s[9]);
  const std::vector<Expr>& t = track_xy_.at(static_cast<std::size_t>(j));
  const double w = 1.0 / track_samples_;
  for (int sample = 0; sample < track_samples_; ++sample) {
    for (const HoverPoints& h : hovers) {
      check_slots(h, "SensingBlock::crb");
      for (std::size_t i = 0; i < h.x.size(); ++i) {
        const std::size_t at = 2 * (static_cast<std::size_t>(sample) * h.x.size() + i);
        Fim<Expr> one = fim_of_hover_point(scene_, h.uav, h.x[i], h.y[i], t[at], t[at + 1]);
        if (track_samples_ > 1) one = scaled(one, w);
        add_hover(info, one, s[9 + i]);
      }
    }
  }
  return position_crb_at(info, s[9 + static_cast<std::size_t>(track_slots_)]);
}

// The mean over the samples of each one's CRB~: its own earlier FIM, then per UAV, per slot,
// the slot against that sample's track (evaluate_multi_uav_stage's order).
// A stage without a hovering slot (shorter than mu) has no tracks: the earlier FIMs alone.
Expr SensingBlock::expected_crb_of(int j, const std::vector<HoverPoints>& hovers) const {
  std::vector<Expr> crbs;
  for (int sample = 0; sample < track_samples_; ++sample) {
    Fim<Expr> f = earlier_sample_fim_.at(static_cast<std::size_t>(j))[sample];
    for (const HoverPoints& h : hovers) {
      check_slots(h, "SensingBlock::crb");
      for (std::size_t i = 0; i < h.x.size(); ++i) {
        // (Looked up here: a slot-less stage has no track block, and never gets here.)
        const std::vector<Expr>& t = track_xy_.at(static_cast<std::size_t>(j));
        const std::size_t at = 2 * (static_cast<std::size_t>(sample) * h.x.size() + i);
        f += fim_of_hover_point(scene_, h.uav, h.x[i], h.y[i], t[at], t[at + 1]);
      }
    }
    crbs.push_back(crb_of_fim(f));
  }
  return expr::sum(crbs) * (1.0 / track_samples_);
}

void SensingBlock::set_earlier_samples(ParameterValues& p, int j,
                                       const std::vector<Fim<double>>& earlier) const {
  if (!expected_crb() || j < 0 || j >= n_targets() ||
      static_cast<int>(earlier.size()) != track_samples_) {
    throw std::invalid_argument("SensingBlock::set_earlier_samples: target " + std::to_string(j) +
                                ", " + std::to_string(earlier.size()) +
                                " FIMs; expected an expected-CRB block with one per sample (" +
                                std::to_string(track_samples_) + ")");
  }
  std::vector<double> v;
  for (const Fim<double>& f : earlier) v.insert(v.end(), {f.a, f.b, f.c, f.det});
  p.set(earlier_samples_[static_cast<std::size_t>(j)], v);
}

void SensingBlock::set(ParameterValues& p, int j, const Vec2& estimate,
                       const Fim<double>& earlier) const {
  if (j < 0 || j >= n_targets()) {
    throw std::invalid_argument("SensingBlock::set: target " + std::to_string(j) +
                                " does not exist: the block has " + std::to_string(n_targets()) +
                                " target(s), 0 to " + std::to_string(n_targets() - 1));
  }
  p.set(targets_[static_cast<std::size_t>(j)], {estimate[0], estimate[1]});
  p.set(earlier_[static_cast<std::size_t>(j)], {earlier.a, earlier.b, earlier.c, earlier.det});
}

void SensingBlock::set_state(ParameterValues& p, int j, const StateInformation<double>& e,
                             const std::vector<double>& slot_times_s, double crb_time_s) const {
  if (j < 0 || j >= n_targets() || !states_[static_cast<std::size_t>(j)] ||
      static_cast<int>(slot_times_s.size()) != track_slots_) {
    throw std::invalid_argument("SensingBlock::set_state: target " + std::to_string(j) + ", " +
                                std::to_string(slot_times_s.size()) +
                                " slot times; expected a state target of the block and one time "
                                "per track slot (" +
                                std::to_string(track_slots_) + ")");
  }
  std::vector<double> v{e.p.a, e.p.b, e.p.c, e.q.a, e.q.b, e.q.c, e.r.a, e.r.b, e.r.c};
  v.insert(v.end(), slot_times_s.begin(), slot_times_s.end());
  v.push_back(crb_time_s);
  p.set(*states_[static_cast<std::size_t>(j)], v);
}

void SensingBlock::set_track(ParameterValues& p, int j, const std::vector<Vec2>& track) const {
  if (track_slots_ == 0 || j < 0 || j >= n_targets() ||
      static_cast<int>(track.size()) != track_slots_ * track_samples_) {
    throw std::invalid_argument("SensingBlock::set_track: target " + std::to_string(j) + ", " +
                                std::to_string(track.size()) + " positions; the block has " +
                                std::to_string(n_targets()) + " target(s) and " +
                                std::to_string(track_slots_) + " track slots (0: no tracks)");
  }
  std::vector<double> v;
  for (const Vec2& q : track) v.push_back(q[0]), v.push_back(q[1]);
  p.set(tracks_[static_cast<std::size_t>(j)], v);
}

}  // namespace isac
