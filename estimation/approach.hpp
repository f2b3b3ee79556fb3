// The approaches a mission can fly (isac mission --approach, sweep's --approaches), as an enum
// with one name table (support/named_enum.hpp): the paper's design and its benchmarks.
#pragma once

#include <array>
#include <string_view>
#include <utility>

#include "isac/support/named_enum.hpp"

namespace isac {

enum class Approach {
  tradeoff,      // Algorithm 1 with the scenario's objective at design.eta
  comm_only,     // weighted designs at eta = 0 whatever design.objective
  sensing_only,  // weighted designs at eta = 1 whatever design.objective
  straight,      // the straight start path, nothing designed
  one_stage,     // one design of the whole mission at the initial guess
};
constexpr std::array<std::pair<Approach, std::string_view>, 5> enum_names(Approach) {
  return {{{Approach::tradeoff, "tradeoff"},
           {Approach::comm_only, "comm-only"},
           {Approach::sensing_only, "sensing-only"},
           {Approach::straight, "straight"},
           {Approach::one_stage, "one-stage"}}};
}

}  // namespace isac
