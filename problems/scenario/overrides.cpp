// `--set section.key=value` overrides (apply_override; scenario_io.hpp): the key named (an
// element's too, "uav[1].energy_j"), the value parsed as TOML (a string key also takes it
// unquoted), and a uav key of a [[uav]] scenario set in every element.
#include <fmt/format.h>
#include <toml++/toml.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <variant>

#include "isac/problems/scenario/key_names.hpp"
#include "isac/problems/scenario/key_table.hpp"
#include "isac/problems/scenario/scenario_io.hpp"
#include "isac/problems/scenario/toml_value.hpp"
#include "isac/problems/scenario/value_text.hpp"
#include "isac/support/printable.hpp"

namespace isac {

using namespace scenario_detail;  // this folder's internal headers (key_table.hpp, ...)

namespace {

std::string_view trim(std::string_view text) {
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first == std::string_view::npos) return {};
  return text.substr(first, text.find_last_not_of(" \t\r\n") - first + 1);
}

bool is_quoted(std::string_view text) {
  return text.size() >= 2 && (text.front() == '"' || text.front() == '\'') &&
         text.back() == text.front();
}

// The value of an override parsed as the TOML value of a one-key document.
toml::table parse_override_value(const KeyRef& ref, std::string_view text) {
  const auto fail = [&] {
    std::string why = expected_text(*ref.key);
    // TOML has no literal for a number beyond the doubles, and "expected a number" would puzzle.
    const std::string copy(text);
    char* end = nullptr;
    errno = 0;
    const double x = std::strtod(copy.c_str(), &end);
    if (!copy.empty() && end == copy.c_str() + copy.size() && errno == ERANGE && std::isinf(x))
      why += fmt::format(" (it is beyond the largest double, {:.3g})",
                         std::numeric_limits<double>::max());
    return ScenarioError(fmt::format("{} = {}: expected {}", ref.name(), printable(text), why));
  };
  toml::table doc;
  try {
    const std::string doc_text = "v = " + std::string(text);
    doc = toml::parse(std::string_view(doc_text), std::string_view("--set"));
  } catch (const toml::parse_error&) {
    throw fail();
  }
  if (doc.size() != 1 || !doc.contains("v")) throw fail();  // "1\nw = 2" smuggles in keys
  return doc;
}

// One field set from the text of an override.
void assign_text(const KeyRef& ref, std::string_view text, Scenario& s) {
  // A shell eats the quotes of --set design.method="direct", so bare strings are taken as is.
  const FieldRef field = field_of(ref, s);
  if (std::string* const* text_field = std::get_if<std::string*>(&field);
      text_field != nullptr && !is_quoted(text)) {
    **text_field = std::string(text);
    return;
  }
  if (const ChoiceRef* choice = std::get_if<ChoiceRef>(&field);
      choice != nullptr && !is_quoted(text)) {
    assign_choice(ref, *choice, text);
    return;
  }
  const toml::table doc = parse_override_value(ref, text);
  assign(ref, *doc.get("v"), s);
}

// *to = *from for two fields of one kind.
void copy_value(const FieldRef& from, const FieldRef& to) {
  std::visit(Overloaded{[&](auto* target) { *target = *std::get<decltype(target)>(from); },
                        [&](const ChoiceRef& target) {
                          const ChoiceRef& source = std::get<ChoiceRef>(from);
                          target.set(target.field, source.get(source.field));
                        }},
             to);
}

}  // namespace

void apply_override(Scenario& scenario, std::string_view assignment) {
  const std::size_t eq = assignment.find('=');
  if (eq == std::string_view::npos || trim(assignment.substr(0, eq)).empty())
    throw ScenarioError(
        fmt::format("override '{}' is not of the form section.key=value", printable(assignment)));
  const std::string_view name = trim(assignment.substr(0, eq));
  const std::string_view text = trim(assignment.substr(eq + 1));
  if (const std::optional<ElementName> element = parse_element_name(name)) {
    assign_text(element_ref_or_throw(*element, name, scenario), text, scenario);
    return;
  }
  const KeyInfo& key = key_or_throw(name);
  if (const std::string why = not_in_use_message(key, scenario); !why.empty())
    throw ScenarioError(why);
  const KeyRef ref{&key, std::nullopt};
  if (!std::holds_alternative<UavAccess>(key.field) || scenario.fleet.uavs.empty()) {
    assign_text(ref, text, scenario);
    return;
  }
  // A uav key on a [[uav]] scenario sets every element: parsed once (a bad value is named by the
  // key as given), then copied.
  Scenario parsed = default_scenario();
  assign_text(ref, text, parsed);
  for (std::size_t i = 0; i < scenario.fleet.uavs.size(); ++i)
    copy_value(field_of(ref, parsed), field_of(KeyRef{&key, i}, scenario));
}

}  // namespace isac
