// What a flown stage is charged against the battery (uav.energy_charging; MODEL.md "The V^2
// variant"), as an enum with one name table (support/named_enum.hpp).
#pragma once

#include <array>
#include <string_view>
#include <utility>

#include "isac/support/named_enum.hpp"

namespace isac {

enum class EnergyCharging {
  exact,  // the exact P(V) of uav.power.parasite_exponent, as every design uses (the default)
  // The accounting of public code of this system: designs keep the exact P(V), but a flown
  // stage is charged with the V^2 parasite term, so a mission flies on after its true budget is
  // spent (for comparison only; results say so and report the true energy beside it).
  v2,
};
constexpr std::array<std::pair<EnergyCharging, std::string_view>, 2> enum_names(EnergyCharging) {
  return {{{EnergyCharging::exact, "exact"}, {EnergyCharging::v2, "v2"}}};
}

}  // namespace isac
