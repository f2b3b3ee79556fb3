// Reading a scenario from TOML (load_scenario_file, parse_scenario_toml; scenario_io.hpp): the
// file (at most 1 MiB) parsed by toml++, its sections, keys and arrays of tables applied to the
// default scenario through the key table, an error prefixed with "file:line:column: ".
#include <fmt/format.h>
#include <toml++/toml.h>

#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "isac/problems/scenario/key_names.hpp"
#include "isac/problems/scenario/key_table.hpp"
#include "isac/problems/scenario/scenario_io.hpp"
#include "isac/problems/scenario/spelling.hpp"
#include "isac/problems/scenario/toml_value.hpp"
#include "isac/support/printable.hpp"

namespace isac {

using namespace scenario_detail;  // this folder's internal headers (key_table.hpp, ...)

namespace {

std::string location(const toml::source_region& where, std::string_view source) {
  return fmt::format("{}:{}:{}: ", printable(source, 200), where.begin.line, where.begin.column);
}

// Runs `apply`, prefixing a ScenarioError with the node's place in the file.
template <class Apply>
void at_node(const toml::node& node, std::string_view source, Apply apply) {
  try {
    apply();
  } catch (const UnknownKeyError& e) {
    throw UnknownKeyError(location(node.source(), source) + e.what());
  } catch (const ScenarioError& e) {
    throw ScenarioError(location(node.source(), source) + e.what());
  }
}

void apply_table(const toml::table& table, const std::string& prefix, std::string_view source,
                 Scenario& s);

void apply_node(const std::string& name, const toml::node& node, std::string_view source,
                Scenario& s) {
  const KeyInfo* key = find_key(name);
  const toml::table* sub = node.as_table();
  // Recurse into sections, and into unknown non-empty tables so that a misspelt section
  // reports its keys with suggestions ("uavv.vmax_mps" -> "uav.vmax_mps").
  if (key == nullptr && sub != nullptr && (is_section(name) || !sub->empty())) {
    apply_table(*sub, name, source, s);
    return;
  }
  at_node(node, source, [&] {
    if (key == nullptr && is_section(name))
      throw ScenarioError(fmt::format("{} = {}: '{}' is a section of keys, not a value", name,
                                      printable(node_text(node)), name));
    if (key == nullptr) throw UnknownKeyError(unknown_key_message(name));
    if (!section_key(*key)) throw ScenarioError(not_in_use_message(*key, s));  // [uav] user = 1
    assign({key, std::nullopt}, node, s);
  });
}

void apply_table(const toml::table& table, const std::string& prefix, std::string_view source,
                 Scenario& s) {
  for (const auto& [k, node] : table) {
    const std::string name =
        prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    apply_node(name, node, source, s);
  }
}

// The keys of element i of array a, from its table (`prefix`: the subtable, "power").
void apply_element_table(const toml::table& table, Array a, std::size_t i,
                         const std::string& prefix, std::string_view source, Scenario& s) {
  for (const auto& [k, node] : table) {
    const std::string tail =
        prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    const KeyInfo* key = find_element_key(a, tail);
    const toml::table* sub = node.as_table();
    if (key == nullptr && sub != nullptr &&
        (is_prefix_of_any(tail, element_key_tails(a)) || !sub->empty())) {
      apply_element_table(*sub, a, i, tail, source, s);
      continue;
    }
    const toml::node& where = node;
    at_node(where, source, [&] {
      if (key == nullptr) throw UnknownKeyError(unknown_element_key_message(a, i, tail));
      assign({key, i}, where, s);
    });
  }
}

template <class Record>
void resize_array(std::vector<Record>& list, std::size_t n) {
  list.assign(n, Record{});
}

// An array of tables [[uav]], [[user]] or [[target]]: one element per table, each key of it
// applied, the required keys present.
void apply_array(Array a, const toml::node& node, std::string_view source, Scenario& s) {
  const std::string_view an = array_name(a);
  const toml::array* list = node.as_array();
  at_node(node, source, [&] {
    if (node.is_table())
      throw ScenarioError(fmt::format(
          "[{}] is a table: the {}s are an array of tables, write [[{}]] (one table per {})", an,
          an, an, an));
    if (list == nullptr)
      throw ScenarioError(
          fmt::format("{} = {}: expected an array of tables, one [[{}]] table per {}{}", an,
                      printable(node_text(node)), an, an,
                      a == Array::uav ? " (or the one UAV's [uav] table)" : ""));
    // An empty array would leave the single-UAV defaults in place, silently: a file that names
    // the array means to list its elements.
    if (list->empty())
      throw ScenarioError(fmt::format(
          "{} = []: an empty array; give at least one [[{}]] table, or leave {} out for the "
          "default",
          an, an, an));
    if (list->size() > static_cast<std::size_t>(kMaxFleetElements))
      throw ScenarioError(fmt::format("{}: {} [[{}]] elements, more than the {} allowed", an,
                                      list->size(), an, kMaxFleetElements));
  });
  if (a == Array::uav) resize_array(s.fleet.uavs, list->size());
  if (a == Array::user) resize_array(s.fleet.users, list->size());
  if (a == Array::target) resize_array(s.fleet.targets, list->size());
  for (std::size_t i = 0; i < list->size(); ++i) {
    const toml::node& item = *list->get(i);
    const toml::table* table = item.as_table();
    at_node(item, source, [&] {
      if (table == nullptr)
        throw ScenarioError(fmt::format("{}[{}] = {}: expected a table of {} keys, [[{}]]", an, i,
                                        printable(node_text(item)), an, an));
    });
    apply_element_table(*table, a, i, "", source, s);
    for (const KeyInfo& key : key_table()) {
      if (!element_key(key, a) || !key.required || table->contains(element_tail(key))) continue;
      at_node(item, source, [&] {
        throw ScenarioError(fmt::format("{}[{}] lacks {} ({}): every [[{}]] element gives it", an,
                                        i, element_tail(key), key.description, an));
      });
    }
  }
}

// A single-UAV key given next to the array that replaces it (scene.user with [[user]]).
void check_replaced_keys(const toml::table& doc, std::string_view source, const Scenario& s) {
  for (const KeyInfo& key : key_table()) {
    if (!replaced(key, s)) continue;
    const toml::node_view<const toml::node> given = doc.at_path(key.name);
    if (!given) continue;
    const toml::node& node = *given.node();
    at_node(node, source, [&] { throw ScenarioError(not_in_use_message(key, s)); });
  }
}

void apply_document(const toml::table& doc, std::string_view source, Scenario& s) {
  for (const auto& [k, node] : doc) {
    const std::string name(k.str());
    const std::optional<Array> a = array_named(name);
    // [uav] is the one UAV's table (uav = 3 a section given as a value); every other value of
    // these names is an array of tables.
    if (a && (*a != Array::uav || node.is_array()))
      apply_array(*a, node, source, s);
    else
      apply_node(name, node, source, s);
  }
  check_replaced_keys(doc, source, s);
}

toml::table parse_toml(std::string_view text, std::string_view source) {
  try {
    return toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    // toml++ names its compile-time limit; the user needs the limit and that it is the nesting.
    if (e.description().find("TOML_MAX_NESTED_VALUES") != std::string_view::npos) {
      throw ScenarioError(location(e.source(), source) +
                          "arrays or tables nested too deeply (toml++ allows 256 levels; a "
                          "scenario nests at most 3: [[uav]], its [power], a position array)");
    }
    throw ScenarioError(location(e.source(), source) + printable(e.description(), 200));
  }
}

// A scenario is a few kB; a bigger file is a mistake (a data file, /dev/zero), refused before
// it is read whole.
constexpr std::size_t kMaxScenarioBytes = 1 << 20;

std::string read_text_file(const std::string& path) {
  std::error_code ec;
  const std::string shown = printable(path, 200);
  if (!std::filesystem::exists(path, ec))
    throw ScenarioError(fmt::format("scenario file '{}' does not exist", shown));
  if (std::filesystem::is_directory(path, ec))
    throw ScenarioError(fmt::format("scenario file '{}' is a directory", shown));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioError(fmt::format("cannot read scenario file '{}'", shown));
  std::string text(kMaxScenarioBytes + 1, '\0');  // read one byte more to see an excess
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (in.bad()) throw ScenarioError(fmt::format("cannot read scenario file '{}'", shown));
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (text.size() > kMaxScenarioBytes)
    throw ScenarioError(
        fmt::format("scenario file '{}' is larger than {} bytes (1 MiB); a "
                    "scenario is a TOML file of a few kB",
                    shown, kMaxScenarioBytes));
  return text;
}

}  // namespace

Scenario parse_scenario_toml(std::string_view toml_text, std::string_view source_name) {
  Scenario s = default_scenario();
  apply_document(parse_toml(toml_text, source_name), source_name, s);
  return s;
}

Scenario load_scenario_file(const std::string& path) {
  return parse_scenario_toml(read_text_file(path), path);
}

}  // namespace isac
