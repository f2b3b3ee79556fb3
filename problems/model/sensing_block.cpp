#include "isac/problems/model/sensing_block.hpp"

#include <stdexcept>

namespace isac {

using expr::Expr;

SensingBlock SensingBlock::add(Nlp& nlp, const SceneConstants& scene, int n_targets,
                               const std::string& prefix, int track_slots) {
  if (n_targets < 1) {
    throw std::invalid_argument("sensing block: n_targets = " + std::to_string(n_targets) +
                                ", expected >= 1");
  }
  if (track_slots < 0) {
    throw std::invalid_argument("sensing block: track_slots = " + std::to_string(track_slots) +
                                ", expected >= 0 (0: still targets)");
  }
  SensingBlock b;
  b.scene_ = scene;
  b.track_slots_ = track_slots;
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
      for (int k = 1; k <= track_slots; ++k) {
        names.push_back(tr + "_x" + std::to_string(k));
        names.push_back(tr + "_y" + std::to_string(k));
      }
      b.tracks_.push_back(nlp.add_parameters(tr, names, std::vector<double>(names.size(), 0.0)));
      b.track_xy_.push_back(nlp.expr(b.tracks_.back()));
    }
  }
  return b;
}

Fim<Expr> SensingBlock::fim(int j, const std::vector<HoverPoints>& hovers) const {
  Fim<Expr> f = earlier_fim_.at(static_cast<std::size_t>(j));
  for (const HoverPoints& h : hovers) {
    if (track_slots_ > 0 && static_cast<int>(h.x.size()) != track_slots_) {
      throw std::invalid_argument("SensingBlock::fim: " + std::to_string(h.x.size()) +
                                  " hovering points against a track of " +
                                  std::to_string(track_slots_) + " slots");
    }
    for (std::size_t i = 0; i < h.x.size(); ++i) {
      if (track_slots_ == 0) {
        f += fim_of_hover_point(scene_, h.uav, h.x[i], h.y[i], tx_[j], ty_[j]);
      } else {
        const std::vector<Expr>& t = track_xy_.at(static_cast<std::size_t>(j));
        f += fim_of_hover_point(scene_, h.uav, h.x[i], h.y[i], t[2 * i], t[2 * i + 1]);
      }
    }
  }
  return f;
}

Expr SensingBlock::crb(int j, const std::vector<HoverPoints>& hovers) const {
  return crb_of_fim(fim(j, hovers));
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

void SensingBlock::set_track(ParameterValues& p, int j, const std::vector<Vec2>& track) const {
  if (track_slots_ == 0 || j < 0 || j >= n_targets() ||
      static_cast<int>(track.size()) != track_slots_) {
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
