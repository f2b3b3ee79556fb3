// Key lookup by name (key_names.hpp, internal): a key of the table by its name, an element name
// ("uav[1].energy_j") taken apart and resolved to its field, and the messages for a key named
// where it is not in use.
#include "isac/problems/scenario/key_names.hpp"

#include <fmt/format.h>

#include "isac/problems/scenario/scenario_io.hpp"
#include "isac/problems/scenario/spelling.hpp"
#include "isac/support/printable.hpp"

namespace isac::scenario_detail {

const KeyInfo* find_key(std::string_view name) {
  for (const KeyInfo& key : key_table())
    if (key.name == name) return &key;
  return nullptr;
}

const KeyInfo* find_element_key(Array a, std::string_view tail) {
  for (const KeyInfo& key : key_table())
    if (element_key(key, a) && element_tail(key) == tail) return &key;
  return nullptr;
}

std::vector<std::string_view> section_key_names() {
  std::vector<std::string_view> names;
  for (const KeyInfo& key : key_table())
    if (section_key(key)) names.push_back(key.name);
  return names;
}

std::vector<std::string_view> element_key_tails(Array a) {
  std::vector<std::string_view> tails;
  for (const KeyInfo& key : key_table())
    if (element_key(key, a)) tails.push_back(element_tail(key));
  return tails;
}

bool is_section(std::string_view name) { return is_prefix_of_any(name, section_key_names()); }

const KeyInfo& key_or_throw(std::string_view name) {
  if (const KeyInfo* key = find_key(name)) return *key;
  throw UnknownKeyError(unknown_key_message(name));
}

std::optional<ElementName> parse_element_name(std::string_view name) {
  const std::size_t open = name.find('[');
  if (open == std::string_view::npos) return std::nullopt;
  const std::string_view head = name.substr(0, open);
  // A name with other characters before its '[' is no key at all (a control sequence pasted
  // into --set), not an array that has no elements.
  if (head.empty() ||
      head.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_.") != std::string_view::npos)
    throw UnknownKeyError(
        fmt::format("unknown key '{}': a key name has only a-z, 0-9, '_' and '.' (as in "
                    "'uav.energy_j'), and an element's index follows uav, user or target (as "
                    "in 'uav[1].energy_j')",
                    printable(name)));
  const std::optional<Array> array = array_named(head);
  if (!array)
    throw UnknownKeyError(
        fmt::format("unknown key '{}': only the arrays uav, user and target have elements, as in "
                    "'uav[1].energy_j' (0-based)",
                    printable(name)));
  const std::size_t close = name.find(']', open);
  const std::string_view digits = close == std::string_view::npos
                                      ? name.substr(open + 1)
                                      : name.substr(open + 1, close - open - 1);
  if (close == std::string_view::npos || digits.empty() || digits.size() > 6 ||
      digits.find_first_not_of("0123456789") != std::string_view::npos)
    throw ScenarioError(
        fmt::format("'{}': the element index must be a whole number 0, 1, 2, ... (0-based), as in "
                    "'{}[1].{}'",
                    printable(name), array_name(*array), element_key_tails(*array).front()));
  const std::string_view rest = name.substr(close + 1);
  if (rest.empty())
    throw ScenarioError(
        fmt::format("'{}' is an element, not a key; name one of its keys, e.g. '{}.{}'",
                    printable(name), name.substr(0, close + 1), element_key_tails(*array).front()));
  if (rest.front() != '.' || rest.size() == 1)
    throw ScenarioError(fmt::format(
        "'{}' is not of the form array[index].key, as in 'uav[1].energy_j'", printable(name)));
  std::size_t index = 0;
  for (const char c : digits) index = index * 10 + static_cast<std::size_t>(c - '0');
  return ElementName{*array, index, rest.substr(1)};
}

KeyRef element_ref_or_throw(const ElementName& e, std::string_view name, const Scenario& s) {
  const KeyInfo* key = find_element_key(e.array, e.tail);
  if (key == nullptr) throw UnknownKeyError(unknown_element_key_message(e.array, e.index, e.tail));
  if (e.index >= array_size(s, e.array))
    throw ScenarioError(fmt::format("{}: there is no {}[{}]: {}", printable(name),
                                    array_name(e.array), e.index, count_text(s, e.array)));
  return {key, e.index};
}

std::string not_in_use_message(const KeyInfo& key, const Scenario& s) {
  if (!section_key(key)) {
    const Array a = array_of(key);
    return fmt::format(
        "'{}' is a key of the [[{}]] elements: name the element, e.g. '{}[0].{}' (0-based); {}",
        key.name, array_name(a), array_name(a), element_tail(key), count_text(s, a));
  }
  if (replaced(key, s)) {
    const KeyInfo& by = key_or_throw(key.replaced_by);
    const Array a = array_of(by);
    return fmt::format(
        "{} is the single-{} key and {}, which replace it: give {}[K].{} instead (K = 0, 1, ...)",
        key.name, array_name(a), count_text(s, a), array_name(a), element_tail(by));
  }
  return {};
}

}  // namespace isac::scenario_detail
