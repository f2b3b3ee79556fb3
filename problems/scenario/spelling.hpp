// INTERNAL header of problems/scenario/: not public API (the contract is scenario_io.hpp; nothing
// outside this folder includes this file). The messages of UnknownKeyError (scenario_io.hpp): the
// keys with the nearest names as suggestions, or what was named in place of a key (a section, an
// array). Defined in spelling.cpp.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

#include "isac/problems/scenario/key_table.hpp"

namespace isac::scenario_detail {

// "unknown key 'uavv.vmax_mps'; did you mean 'uav.vmax_mps'?" for a name outside the arrays, or
// that the name is a section or an array of elements.
std::string unknown_key_message(std::string_view name);

// The same for key `tail` of element i of array a ("uav[0].enrgy_j"), suggesting the element's
// keys, or that `tail` is a section of them ("uav[0].power").
std::string unknown_element_key_message(Array a, std::size_t i, std::string_view tail);

}  // namespace isac::scenario_detail
