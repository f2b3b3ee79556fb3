// `isac keys`: every scenario key of the one key table (problems/scenario/scenario_io.cpp), as the
// text listing of scenario_key_help(), or with --json as JSON for scripts (scripts/repro/isac.py):
//
//   {"keys": [{"name": "uav.energy_j", "array": null, "kind": "number", "default": 35000.0,
//              "default_text": "35000", "required": false, "meaning": "mission energy E_tot, J",
//              "range": {"text": "(0, 1e+09]", "min": 0.0, "min_inclusive": false,
//                        "max": 1e9, "max_inclusive": true},
//              "choices": null, "choice_list": false}, ...],
//    "values": {"channel.alpha0_db": {"text": "-50", "value": -50.0}, ...}}
//
// "keys": the section keys, then the element keys ("uav[K].energy_j", "array": "uav"), in the
// order of the text listing. kind is number, integer, point ([x, y]) or string; default_text
// is the default as TOML, as `--set` takes it (null, like default, for a key every element must
// give: "required": true); range (numbers and integers with a limit) gives its bounds, null for
// an infinite one; choices are the allowed strings, choice_list true when the value is a
// comma-separated list of them.
// "values": every key in use in the scenario that --scenario and --set give (the embedded
// default without them), after isac's own parsing and validation (a bad key or value is refused
// as by every command, exit 2): "text" is the value as TOML, as `--set` takes it back, "value"
// the same as JSON (as result.json's "scenario" writes it); a fleet's element fields are named
// "uav[1].energy_j".
//
// Where each field comes from. The key table is private to scenario_io.cpp; its public API gives
// the names (scenario_keys, scenario_element_keys), the values (scenario_value for the TOML
// text, scenario_to_json for the JSON value and so the kind) and the text listing
// (scenario_key_help). The meaning, range and choices exist only in the listing, so they are read
// back from its rows: a row must be `name kind default meaning[, range R][ (choices)]` in the
// listing's columns, the name, kind and default known beforehand, and the row rebuilt from the
// parsed fields must equal the original. Anything else is an internal error (the listing changed
// its layout), never a guess.
#include "keys_command.hpp"

#include <fmt/format.h>

#include <charconv>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "isac/problems/scenario/scenario_io.hpp"

namespace isac::app {

namespace {

using nlohmann::json;
// The output keeps its fields in the order written (name first), the values in table order.
using ojson = nlohmann::ordered_json;

ojson ordered(const json& j) { return ojson::parse(j.dump()); }

[[noreturn]] void layout_changed(const std::string& what) {
  throw std::logic_error("isac keys --json: " + what +
                         " (the layout of scenario_key_help changed; update app/keys_command.cpp)");
}

// Where the listing's columns start: kind, default and meaning (from its header line).
struct Columns {
  std::size_t kind = 0, def = 0, meaning = 0;
};

Columns columns_of(const std::string& header) {
  const Columns c{header.find("kind"), header.find("default"), header.find("meaning")};
  if (header.rfind("key ", 0) != 0 || c.kind == std::string::npos || c.def == std::string::npos ||
      c.meaning == std::string::npos || !(c.kind < c.def) || !(c.def < c.meaning))
    layout_changed("the header line is '" + header + "'");
  return c;
}

// The rows of the listing by key name (its first word), and the columns.
struct Listing {
  Columns columns;
  std::vector<std::string> names;  // in listing order
  std::map<std::string, std::string> rows;
};

Listing listing() {
  Listing out;
  std::istringstream in(scenario_key_help());
  std::string line;
  if (!std::getline(in, line)) layout_changed("the listing is empty");
  out.columns = columns_of(line);
  while (std::getline(in, line)) {
    const std::string name = line.substr(0, line.find(' '));
    out.names.push_back(name);
    if (!out.rows.emplace(name, line).second) layout_changed("two rows for " + name);
  }
  return out;
}

// "/uav/power/p0" for "uav.power.p0".
std::string pointer_of(std::string_view dotted) {
  std::string out = "/";
  for (const char c : dotted) out += c == '.' ? '/' : c;
  return out;
}

// An element key of the listing, "uav[K].power.p0": its array and its name inside the element.
struct ElementKey {
  std::string array, tail;
  std::string name(std::size_t i) const { return fmt::format("{}[{}].{}", array, i, tail); }
  std::string pointer(std::size_t i) const {
    return fmt::format("/{}/{}{}", array, i, pointer_of(tail));
  }
};

ElementKey element_key(const std::string& name) {
  const std::size_t open = name.find("[K].");
  if (open == std::string::npos) layout_changed("element key '" + name + "' is not array[K].key");
  return {name.substr(0, open), name.substr(open + 4)};
}

// The kind of a value as scenario_to_json writes it: the JSON name and the listing's.
struct Kind {
  std::string json_name, listing_name;
};

Kind kind_of(const json& value, const std::string& key) {
  if (value.is_number_float()) return {"number", "number"};
  if (value.is_number_integer()) return {"integer", "integer"};
  if (value.is_array() && value.size() == 2) return {"point", "[x, y]"};
  if (value.is_string()) return {"string", "string"};
  layout_changed("the value of " + key + " is " + value.dump() + ", of no known kind");
}

// A TOML basic string, as the listing quotes the choices.
std::string toml_quoted(std::string_view s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

// `"a", "b", "c"` -> {a, b, c}; nothing when the text is not such a list.
std::optional<std::vector<std::string>> quoted_list(std::string_view text) {
  std::vector<std::string> out;
  std::size_t i = 0;
  while (true) {
    if (i >= text.size() || text[i] != '"') return std::nullopt;
    std::string item;
    for (++i; i < text.size() && text[i] != '"'; ++i) {
      if (text[i] == '\\' && i + 1 < text.size()) ++i;
      item += text[i];
    }
    if (i >= text.size()) return std::nullopt;
    out.push_back(std::move(item));
    ++i;
    if (i == text.size()) return out;
    if (text.substr(i, 2) != ", ") return std::nullopt;
    i += 2;
  }
}

// One bound of a range: a number, or null for -inf / inf.
std::optional<ojson> bound(std::string_view text) {
  if (text == "inf" || text == "-inf") return ojson(nullptr);
  double x = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), x);
  if (ec != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return ojson(x);
}

// "(0, 1e+09]" -> {"text", "min", "min_inclusive", "max", "max_inclusive"}; nothing when the
// text is not an interval.
std::optional<ojson> range_of(std::string_view text) {
  if (text.size() < 5 || (text.front() != '(' && text.front() != '[') ||
      (text.back() != ')' && text.back() != ']'))
    return std::nullopt;
  const std::size_t comma = text.find(", ");
  if (comma == std::string_view::npos) return std::nullopt;
  const std::optional<ojson> lo = bound(text.substr(1, comma - 1));
  const std::optional<ojson> hi = bound(text.substr(comma + 2, text.size() - comma - 3));
  if (!lo || !hi) return std::nullopt;
  return ojson{{"text", std::string(text)},
               {"min", *lo},
               {"min_inclusive", text.front() == '['},
               {"max", *hi},
               {"max_inclusive", text.back() == ']'}};
}

constexpr std::string_view kRangeMark = ", range ";
constexpr std::string_view kListMark = " (comma-separated: ";

// One key's entry: name, array (null outside the arrays), kind and default (given), and the
// meaning, range and choices read back from its listing row.
ojson key_entry(const Listing& l, const std::string& name, const json& array, const json& value,
                const std::string& default_text) {
  const auto row_at = l.rows.find(name);
  if (row_at == l.rows.end()) layout_changed("no row for " + name);
  const std::string& row = row_at->second;
  const Columns& c = l.columns;
  const Kind kind = kind_of(value, name);
  const std::string default_cell =
      row.size() > c.def ? row.substr(c.def, row.find_first_of(' ', c.def) - c.def) : "";
  const bool required = array.is_string() && default_cell == "required";
  const std::string shown_default = required ? "required" : default_text;
  const std::string prefix = fmt::format("{:<{}}{:<{}}{:<{}}", name, c.kind, kind.listing_name,
                                         c.def - c.kind, shown_default, c.meaning - c.def);
  if (row.rfind(prefix, 0) != 0)
    layout_changed(
        fmt::format("the row of {} is '{}', expected it to start with '{}'", name, row, prefix));
  std::string meaning = row.substr(prefix.size());
  ojson range = nullptr, choices = nullptr;
  bool choice_list = false;
  if (kind.json_name == "string" && meaning.ends_with(')')) {
    std::size_t at = meaning.rfind(kListMark);
    std::size_t skip = kListMark.size();
    choice_list = at != std::string::npos;
    if (!choice_list) {
      at = meaning.rfind(" (\"");
      skip = 2;
    }
    if (at != std::string::npos) {
      const std::string inner = meaning.substr(at + skip, meaning.size() - at - skip - 1);
      if (const auto items = quoted_list(inner)) {
        choices = *items;
        meaning.erase(at);
      } else {
        choice_list = false;
      }
    }
  } else if (kind.json_name == "number" || kind.json_name == "integer") {
    if (const std::size_t at = meaning.rfind(kRangeMark); at != std::string::npos) {
      if (const auto r = range_of(std::string_view(meaning).substr(at + kRangeMark.size()))) {
        range = *r;
        meaning.erase(at);
      }
    }
  }
  // The row again from the parsed fields: it must be the original.
  std::string rebuilt = prefix + meaning;
  if (range.is_object()) rebuilt += std::string(kRangeMark) + range.at("text").get<std::string>();
  if (choices.is_array()) {
    std::string list;
    for (const ojson& ch : choices)
      list += (list.empty() ? "" : ", ") + toml_quoted(ch.get<std::string>());
    rebuilt += (choice_list ? std::string(kListMark) : std::string(" (")) + list + ")";
  }
  if (rebuilt != row)
    layout_changed(fmt::format("the row of {} reads back as '{}', not '{}'", name, rebuilt, row));
  return ojson{{"name", name},
               {"array", ordered(array)},
               {"kind", kind.json_name},
               {"default", required ? ojson(nullptr) : ordered(value)},
               {"default_text", required ? ojson(nullptr) : ojson(default_text)},
               {"required", required},
               {"meaning", meaning},
               {"range", range},
               {"choices", choices},
               {"choice_list", choice_list}};
}

// A scenario with one element of every array, each at its defaults (for the element keys').
Scenario one_element_each() {
  Scenario s = default_scenario();
  s.fleet.uavs.emplace_back();
  s.fleet.users.emplace_back();
  s.fleet.targets.emplace_back();
  return s;
}

std::size_t array_size(const Scenario& s, const std::string& array) {
  if (array == "uav") return s.fleet.uavs.size();
  if (array == "user") return s.fleet.users.size();
  if (array == "target") return s.fleet.targets.size();
  layout_changed("unknown array '" + array + "'");
}

ojson key_table_json() {
  const Listing l = listing();
  const Scenario defaults = default_scenario();
  const json default_json = scenario_to_json(defaults);
  const Scenario elements = one_element_each();
  const json element_json = scenario_to_json(elements);
  std::map<std::string, ojson> by_name;
  for (const std::string& name : scenario_keys()) {
    by_name[name] =
        key_entry(l, name, nullptr, default_json.at(json::json_pointer(pointer_of(name))),
                  scenario_value(defaults, name));
  }
  for (const std::string& name : scenario_element_keys()) {
    const ElementKey e = element_key(name);
    by_name[name] = key_entry(l, name, e.array, element_json.at(json::json_pointer(e.pointer(0))),
                              scenario_value(elements, e.name(0)));
  }
  if (by_name.size() != l.names.size())
    layout_changed(
        fmt::format("the listing has {} rows for {} keys", l.names.size(), by_name.size()));
  ojson out = ojson::array();
  for (const std::string& name : l.names) {
    const auto at = by_name.find(name);
    if (at == by_name.end()) layout_changed("the listing's row '" + name + "' is no key");
    out.push_back(at->second);
  }
  return out;
}

// Every key in use in `s` with its value as TOML text and as JSON.
ojson values_json(const Scenario& s) {
  const json sj = scenario_to_json(s);
  ojson out = ojson::object();
  for (const std::string& name : scenario_keys()) {
    std::string text;
    try {
      text = scenario_value(s, name);
    } catch (const ScenarioError&) {
      continue;  // not in use in this scenario (replaced by an array's elements)
    }
    json::json_pointer p(pointer_of(name));
    if (!sj.contains(p)) {
      // A uav key of [[uav]] elements, which agree on it (scenario_value checked): uav[0]'s.
      if (!(name.rfind("uav.", 0) == 0 && sj.contains("uav") && sj.at("uav").is_array()))
        layout_changed("scenario_to_json has no " + name);
      p = json::json_pointer("/uav/0" + pointer_of(std::string_view(name).substr(4)));
    }
    out[name] = {{"text", text}, {"value", ordered(sj.at(p))}};
  }
  // Element by element: uav[0]'s fields, uav[1]'s, ..., then the users', then the targets'.
  std::vector<std::string> arrays;
  std::map<std::string, std::vector<ElementKey>> keys_of;
  for (const std::string& key : scenario_element_keys()) {
    const ElementKey e = element_key(key);
    if (!keys_of.contains(e.array)) arrays.push_back(e.array);
    keys_of[e.array].push_back(e);
  }
  for (const std::string& a : arrays)
    for (std::size_t i = 0; i < array_size(s, a); ++i)
      for (const ElementKey& e : keys_of[a])
        out[e.name(i)] = {{"text", scenario_value(s, e.name(i))},
                          {"value", ordered(sj.at(json::json_pointer(e.pointer(i))))}};
  return out;
}

struct KeysFlags {
  bool json = false;
  ScenarioFlags scenario;
};

}  // namespace

Command add_keys_command(CLI::App& root) {
  auto f = std::make_shared<KeysFlags>();
  CLI::App* cmd = root.add_subcommand("keys", "List the scenario keys with defaults and meaning");
  cmd->add_flag("--json", f->json,
                "As JSON: the key table (kind, default, meaning, range, choices) and every key's "
                "value in the scenario of --scenario and --set (default: the embedded one)");
  add_scenario_flags(*cmd, f->scenario);
  return {cmd, [f] {
            if (!f->json) {
              if (!f->scenario.file.empty() || !f->scenario.sets.empty())
                throw UsageError(
                    "isac keys: --scenario and --set need --json (the listing shows the "
                    "defaults; --json adds the values of the scenario they give)");
              std::cout << scenario_key_help();
              return kExitOk;
            }
            const Scenario s = load_scenario(f->scenario);
            const ojson out{{"keys", key_table_json()}, {"values", values_json(s)}};
            std::cout << out.dump(2) << "\n";
            return kExitOk;
          }};
}

}  // namespace isac::app
