// INTERNAL header of problems/scenario/: not public API (the contract is scenario_io.hpp; nothing
// outside this folder includes this file). Key lookup by name. A name is a key's
// ("uav.energy_j", "scene.user"), or an element's: the array, the index in brackets and the key
// inside the element ("uav[1].energy_j", "uav[0].power.p0"). Defined in key_names.cpp.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "isac/problems/scenario/key_table.hpp"

namespace isac::scenario_detail {

// Any key of the table by its name, element keys ("user.position") included.
const KeyInfo* find_key(std::string_view name);

// The key of array a's elements named `tail` inside the element ("energy_j", "power.p0").
const KeyInfo* find_element_key(Array a, std::string_view tail);

// Whether `name` is a section of the keys `names` ("uav", "uav.power"; "power" in an element).
template <class Names>
bool is_prefix_of_any(std::string_view name, const Names& names) {
  for (std::string_view key : names)
    if (key.size() > name.size() && key.starts_with(name) && key[name.size()] == '.') return true;
  return false;
}

// The names of the section keys ([uav] included), in table order.
std::vector<std::string_view> section_key_names();

// The names inside the element of array a's keys ("energy_j", "power.p0"), in table order.
std::vector<std::string_view> element_key_tails(Array a);

// Whether `name` is a section of the section keys ("uav", "uav.power").
bool is_section(std::string_view name);

// The key named `name`; an unknown name throws UnknownKeyError (spelling.hpp's message).
const KeyInfo& key_or_throw(std::string_view name);

// An element name taken apart: "uav[1].power.p0" -> {uav, 1, "power.p0"}.
struct ElementName {
  Array array = Array::none;
  std::size_t index = 0;
  std::string_view tail;
};

// std::nullopt for a name without '[' (a section key's); throws for a malformed element name.
std::optional<ElementName> parse_element_name(std::string_view name);

// The field an element name names in `s`: an unknown key or an index past the end of the array
// throws, saying which keys or elements there are.
KeyRef element_ref_or_throw(const ElementName& e, std::string_view name, const Scenario& s);

// A section key that is not the scenario's own field: an element key named without an element,
// or a single-UAV key an array replaces. Empty when the key is in use.
std::string not_in_use_message(const KeyInfo& key, const Scenario& s);

}  // namespace isac::scenario_detail
