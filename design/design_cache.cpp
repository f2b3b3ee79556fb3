#include "isac/design/design_cache.hpp"

#include <fmt/format.h>

#include <cstdio>

namespace isac {
namespace {

void put(std::string& key, double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%a,", v);
  key += buf;
}

void put(std::string& key, const Vec2& p) {
  put(key, p[0]);
  put(key, p[1]);
}

}  // namespace

std::string model_key(const ModelConstants& k) {
  std::string key;
  const auto add = [&key](double v) { put(key, v); };
  k.scene().for_each_field(add);
  k.uav().for_each_design_field(add);
  return key;
}

std::string design_key(const std::string& method, const MultiUavStage& s) {
  // The shape (U, T, N, every constant, the objectives' forms), then every number of the stage.
  std::string key = fmt::format("{}|{}|{}|{}|{}|", method, multi_uav_shape_key(s), s.objective,
                                s.scaling, s.target_objective);
  for (const Vec2& p : s.starts) put(key, p);
  for (double e : s.energy_budgets_j) put(key, e);
  for (const Vec2& p : s.target_estimates) put(key, p);
  put(key, s.eta);
  put(key, s.min_separation_m);
  put(key, s.rate_floor_bps);
  put(key, s.rate_floor_fraction);
  put(key, s.crb_cap_m2);
  put(key, s.crb_cap_factor);
  put(key, s.held_bound);
  key += "|";
  for (const Fim<double>& f : s.earlier_fims)
    put(key, f.a), put(key, f.b), put(key, f.c), put(key, f.det);
  key += "|";
  for (double r : s.earlier_rate_sums_bps) put(key, r);
  put(key, static_cast<double>(s.earlier_waypoints));
  key += "|";
  for (double v : s.vstr_mps) put(key, v);
  for (const std::vector<Vec2>& track : s.user_tracks) {
    key += "|";
    for (const Vec2& p : track) put(key, p);
  }
  for (const std::vector<Vec2>& track : s.target_tracks) {
    key += fmt::format("|t{}", s.target_track_samples);
    for (const Vec2& p : track) put(key, p);
  }
  // (The shape key says expected_crb; these are its per-sample earlier FIMs.)
  for (const std::vector<Fim<double>>& per_sample : s.earlier_sample_fims) {
    key += "|e";
    for (const Fim<double>& f : per_sample)
      put(key, f.a), put(key, f.b), put(key, f.c), put(key, f.det);
  }
  for (const MultiUavStage::TargetState& t : s.target_states) {
    key += t.estimated ? "|s" : "|-";
    if (!t.estimated) continue;
    for (const Sym2<double>* b : {&t.earlier.p, &t.earlier.q, &t.earlier.r})
      put(key, b->a), put(key, b->b), put(key, b->c);
    for (double v : t.slot_times_s) put(key, v);
    put(key, t.crb_time_s);
  }
  for (const std::vector<Vec2>& path : s.initial_paths) {
    key += "|";
    for (const Vec2& p : path) put(key, p);
  }
  return key;
}

StageDesign DesignCache::design(const StageDesigner& designer, const MultiUavStage& stage) {
  const std::string key = design_key(designer.name(), stage);
  {
    std::lock_guard lock(mutex_);
    auto it = designs_.find(key);
    if (it != designs_.end()) {
      ++hits_;
      StageDesign d = it->second;
      d.from_cache = true;
      return d;
    }
  }
  StageDesign d = designer.design(stage);
  std::lock_guard lock(mutex_);
  designs_.emplace(key, d);
  return d;
}

std::size_t DesignCache::size() const {
  std::lock_guard lock(mutex_);
  return designs_.size();
}

int DesignCache::hits() const {
  std::lock_guard lock(mutex_);
  return hits_;
}

}  // namespace isac
