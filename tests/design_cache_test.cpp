// The keys of the design and compiled-problem caches (design/design_cache.hpp): a design may
// only be shared by problems that give the same design, so every number that shapes one must
// change the key, and the numbers a stage takes from its setup (base, battery) must not.
#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "fixtures.hpp"
#include "isac/design/design_cache.hpp"
#include "isac/problems/model/isac_model.hpp"

namespace isac {
namespace {

using test::default_constants;

using Edit = std::pair<std::string, std::function<void(ModelConstants&)>>;

// Written out here by name, independently of the for_each_field lists the key is built from.
std::vector<Edit> design_shaping_fields() {
  return {
      {"bandwidth_hz", [](ModelConstants& k) { k.bandwidth_hz *= 1.5; }},
      {"comm_snr_at_1m", [](ModelConstants& k) { k.comm_snr_at_1m *= 1.5; }},
      {"gamma", [](ModelConstants& k) { k.gamma *= 1.5; }},
      {"range_noise_coeff", [](ModelConstants& k) { k.range_noise_coeff *= 1.5; }},
      {"flight_s", [](ModelConstants& k) { k.flight_s *= 1.5; }},
      {"hover_s", [](ModelConstants& k) { k.hover_s *= 1.5; }},
      {"mu", [](ModelConstants& k) { k.mu += 1; }},
      {"lx", [](ModelConstants& k) { k.lx *= 1.5; }},
      {"ly", [](ModelConstants& k) { k.ly *= 1.5; }},
      {"prior_information", [](ModelConstants& k) { k.prior_information *= 1.5; }},
      {"altitude_sq", [](ModelConstants& k) { k.altitude_sq *= 1.5; }},
      {"vmax_mps", [](ModelConstants& k) { k.vmax_mps *= 1.5; }},
      {"user[0]", [](ModelConstants& k) { k.user[0] += 1.0; }},
      {"user[1]", [](ModelConstants& k) { k.user[1] += 1.0; }},
      {"cubic_smoothing_mps", [](ModelConstants& k) { k.cubic_smoothing_mps *= 1.5; }},
      {"power.p0", [](ModelConstants& k) { k.power.p0 *= 1.5; }},
      {"power.pi", [](ModelConstants& k) { k.power.pi *= 1.5; }},
      {"power.utip", [](ModelConstants& k) { k.power.utip *= 1.5; }},
      {"power.v0", [](ModelConstants& k) { k.power.v0 *= 1.5; }},
      {"power.d0", [](ModelConstants& k) { k.power.d0 *= 1.5; }},
      {"power.rho", [](ModelConstants& k) { k.power.rho *= 1.5; }},
      {"power.s", [](ModelConstants& k) { k.power.s *= 1.5; }},
      {"power.a", [](ModelConstants& k) { k.power.a *= 1.5; }},
      {"power.parasite_exponent", [](ModelConstants& k) { k.power.parasite_exponent = 2; }},
  };
}

TEST(DesignCacheKey, EveryNumberThatShapesADesignChangesTheModelKey) {
  const ModelConstants k = default_constants();
  const std::string base_key = model_key(k);
  for (const auto& [name, edit] : design_shaping_fields()) {
    ModelConstants changed = k;
    edit(changed);
    EXPECT_NE(model_key(changed), base_key) << name << " does not reach the cache key";
  }
}

TEST(DesignCacheKey, TheBaseAndTheBatteryDoNotChangeIt) {
  // A stage takes its start and budget from its MultiUavStage: UAVs that differ only in the
  // base or the battery share their stage designs.
  const ModelConstants k = default_constants();
  ModelConstants changed = k;
  changed.base = {700.0, 300.0};
  changed.energy_j *= 2.0;
  EXPECT_EQ(model_key(changed), model_key(k));
}

}  // namespace
}  // namespace isac
