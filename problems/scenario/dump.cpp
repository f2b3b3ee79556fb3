// Writing a scenario and its keys out (scenario_io.hpp): the JSON and TOML dumps of every key in
// use, one key's value as TOML text (scenario_value), and the key listing of `isac keys`
// (scenario_keys, scenario_element_keys, scenario_key_help).
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "isac/problems/scenario/key_names.hpp"
#include "isac/problems/scenario/key_table.hpp"
#include "isac/problems/scenario/scenario_io.hpp"
#include "isac/problems/scenario/value_text.hpp"

namespace isac {

using namespace scenario_detail;  // this folder's internal headers (key_table.hpp, ...)

namespace {

std::string_view kind_name(const FieldRef& ref) {
  return std::visit(
      Overloaded{[](double*) { return "number"; }, [](int*) { return "integer"; },
                 [](std::uint64_t*) { return "integer"; }, [](Vec2*) { return "[x, y]"; },
                 [](std::string*) { return "string"; }, [](const ChoiceRef&) { return "string"; }},
      ref);
}

// The allowed range of a number or integer key, "(0, 1e+09]", from its rule and max; empty for
// points and strings (their rules say what is allowed).
std::string range_text(const KeyInfo& key) {
  const std::string max = key.max == kNoMax ? "inf)" : fmt::format("{:g}]", key.max);
  switch (key.rule) {
    case Rule::finite: {
      if (key.max == kNoMax) return "";
      // A point's limit bounds each component (user.velocity_mps): [-max, max].
      const FieldRef field = default_field(key);
      if (std::holds_alternative<Vec2*>(field))
        return fmt::format("[-{:g}, {:g}]", key.max, key.max);
      return "(-inf, " + max;
    }
    case Rule::positive:
      return "(0, " + max;
    case Rule::nonnegative:
      return "[0, " + max;
    case Rule::unit_interval:
      return "[0, 1]";
    case Rule::at_least_one:
      return "[1, " + max;
    case Rule::two_or_three:
      return "[2, " + max;
    case Rule::in_area:
    case Rule::choice:
    case Rule::choice_list:
    case Rule::name:
      return "";
  }
  return "";
}

// "/uav/power/p0" for "uav.power.p0".
nlohmann::json::json_pointer json_pointer_of(std::string_view dotted) {
  std::string pointer(1, '/');  // "/" + name trips a GCC 12 -Wrestrict false positive
  pointer += dotted;
  std::replace(pointer.begin(), pointer.end(), '.', '/');
  return nlohmann::json::json_pointer(pointer);
}

nlohmann::json json_value(const FieldRef& field) {
  return std::visit(
      Overloaded{[](auto* value) { return nlohmann::json(*value); },
                 [](const ChoiceRef& c) { return nlohmann::json(std::string(c.get(c.field))); }},
      field);
}

}  // namespace

nlohmann::json scenario_to_json(const Scenario& scenario) {
  nlohmann::json out = nlohmann::json::object();
  for (const KeyRef& ref : section_fields(scenario))
    out[json_pointer_of(ref.key->name)] = json_value(field_of(ref, scenario));
  for (const Array a : kArrays) {
    if (array_size(scenario, a) == 0) continue;
    nlohmann::json list = nlohmann::json::array();
    for (std::size_t i = 0; i < array_size(scenario, a); ++i) {
      nlohmann::json element = nlohmann::json::object();
      for (const KeyRef& ref : element_fields(a, i))
        element[json_pointer_of(element_tail(*ref.key))] = json_value(field_of(ref, scenario));
      list.push_back(std::move(element));
    }
    out[std::string(array_name(a))] = std::move(list);
  }
  return out;
}

std::string scenario_to_toml(const Scenario& scenario) {
  std::string out = "# ISAC-UAV scenario: every key of the MODEL.md table, SI units.\n";
  std::string_view section;
  for (const KeyRef& ref : section_fields(scenario)) {
    const KeyInfo& key = *ref.key;
    const std::size_t dot = key.name.rfind('.');
    if (key.name.substr(0, dot) != section) {
      section = key.name.substr(0, dot);
      out += fmt::format("\n[{}]\n", section);
    }
    const std::string line =
        fmt::format("{} = {}", key.name.substr(dot + 1), format_value(field_of(ref, scenario)));
    out += fmt::format("{:<32}# {}\n", line, key.description);
  }
  // The arrays last: a table header after them would open a table inside their last element.
  for (const Array a : kArrays)
    for (std::size_t i = 0; i < array_size(scenario, a); ++i) {
      out += fmt::format("\n[[{}]]  # {}[{}]\n", array_name(a), array_name(a), i);
      for (const KeyRef& ref : element_fields(a, i)) {
        const std::string line =
            fmt::format("{} = {}", element_tail(*ref.key), format_value(field_of(ref, scenario)));
        out += fmt::format("{:<32}# {}\n", line, ref.key->description);
      }
    }
  return out;
}

std::vector<std::string> scenario_keys() {
  std::vector<std::string> keys;
  for (const KeyInfo& key : key_table())
    if (section_key(key)) keys.emplace_back(key.name);
  return keys;
}

std::vector<std::string> scenario_element_keys() {
  std::vector<std::string> keys;
  for (const Array a : kArrays)
    for (const KeyInfo& key : key_table())
      if (element_key(key, a))
        keys.push_back(fmt::format("{}[K].{}", array_name(a), element_tail(key)));
  return keys;
}

std::string scenario_value(const Scenario& scenario, std::string_view key) {
  if (const std::optional<ElementName> element = parse_element_name(key))
    return format_value(field_of(element_ref_or_throw(*element, key, scenario), scenario));
  const KeyInfo& info = key_or_throw(key);
  if (const std::string why = not_in_use_message(info, scenario); !why.empty())
    throw ScenarioError(why);
  const KeyRef ref{&info, std::nullopt};
  if (!std::holds_alternative<UavAccess>(info.field) || scenario.fleet.uavs.empty())
    return format_value(field_of(ref, scenario));
  // A uav key of a [[uav]] scenario: the elements' common value.
  const std::string first = format_value(field_of(KeyRef{&info, 0}, scenario));
  for (std::size_t i = 1; i < scenario.fleet.uavs.size(); ++i) {
    const KeyRef other{&info, i};
    const std::string value = format_value(field_of(other, scenario));
    if (value != first)
      throw ScenarioError(fmt::format(
          "{} differs between the [[uav]] elements ({}[0].{} = {}, {} = {}): name one, e.g. {}",
          info.name, "uav", element_tail(info), first, other.name(), value, other.name()));
  }
  return first;
}

std::string scenario_key_help() {
  // 33: the longest name (uav[K].power.parasite_exponent, 30 characters) and three spaces.
  const auto row = [](std::string_view name, const KeyInfo& key) {
    const FieldRef ref = default_field(key);
    std::string line = fmt::format("{:<33}{:<9}{:<14}{}", name, kind_name(ref),
                                   key.required ? "required" : format_value(ref), key.description);
    if (const std::string range = range_text(key); !range.empty()) line += ", range " + range;
    if (key.rule == Rule::choice) line += " (" + format_choices(key) + ")";
    if (key.rule == Rule::choice_list) line += " (comma-separated: " + format_choices(key) + ")";
    return line + "\n";
  };
  std::string out = fmt::format("{:<33}{:<9}{:<14}{}\n", "key", "kind", "default", "meaning");
  for (const KeyInfo& key : key_table())
    if (section_key(key)) out += row(key.name, key);
  // Element K (0-based) of [[uav]], [[user]] and [[target]]; `--set uav[1].energy_j=20000`.
  for (const Array a : kArrays)
    for (const KeyInfo& key : key_table())
      if (element_key(key, a))
        out += row(fmt::format("{}[K].{}", array_name(a), element_tail(key)), key);
  return out;
}

}  // namespace isac
