#include "isac/design/design_cache.hpp"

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

std::string design_key(const std::string& method, const ModelConstants& k, const StageSetup& s) {
  std::string key = method + "|" + model_key(k) + "|";
  put(key, s.start);
  put(key, static_cast<double>(s.n_waypoints));
  put(key, s.energy_budget_j);
  put(key, s.target_estimate);
  put(key, s.eta);
  put(key, s.vstr_mps);
  put(key, s.rate_floor_bps);
  put(key, s.rate_floor_fraction);
  put(key, s.crb_cap_m2);
  key += s.scaling + "|" + s.objective + "|";
  for (const Vec2& p : s.earlier_waypoints) put(key, p);
  key += "|";
  for (const Vec2& p : s.earlier_hover_points) put(key, p);
  key += "|";
  for (const Vec2& p : s.initial_waypoints) put(key, p);
  return key;
}

StageDesign DesignCache::design(const StageDesigner& designer, const ModelConstants& k,
                                const StageSetup& setup) {
  const std::string key = design_key(designer.name(), k, setup);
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
  StageDesign d = designer.design(k, setup);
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
