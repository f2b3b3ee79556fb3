// A parsed TOML value and a key's field (toml_value.hpp, internal): the value as text, and the
// value stored in the field when it is of the key's kind (number, integer, point, string).
#include "isac/problems/scenario/toml_value.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <variant>

#include "isac/problems/scenario/scenario_io.hpp"
#include "isac/problems/scenario/value_text.hpp"
#include "isac/support/printable.hpp"

namespace isac::scenario_detail {

std::string node_text(const toml::node& node) {
  if (const auto* v = node.as_floating_point()) return fmt::format("{}", v->get());
  if (const auto* v = node.as_integer()) return fmt::format("{}", v->get());
  if (const auto* v = node.as_string()) return toml_quoted(v->get());
  if (const auto* v = node.as_array()) {
    std::string out;
    for (const toml::node& e : *v) out += (out.empty() ? "" : ", ") + node_text(e);
    return "[" + out + "]";
  }
  std::ostringstream os;
  os << toml::node_view<const toml::node>(node);
  return os.str();
}

namespace {

[[noreturn]] void throw_type_error(const KeyRef& ref, const toml::node& node) {
  throw ScenarioError(fmt::format("{} = {}: expected {}", ref.name(), printable(node_text(node)),
                                  expected_text(*ref.key)));
}

std::optional<double> as_number(const toml::node& node) {
  if (const auto* v = node.as_floating_point()) return v->get();
  if (const auto* v = node.as_integer()) return static_cast<double>(v->get());
  return std::nullopt;
}

// An integer, or a float with an integral value (a computed "5.0" means 5), inside int range.
std::optional<int> as_int(const toml::node& node) {
  const std::optional<double> x = as_number(node);
  constexpr double kLowest = std::numeric_limits<int>::min();
  constexpr double kHighest = std::numeric_limits<int>::max();
  if (!x || !std::isfinite(*x) || std::trunc(*x) != *x || *x < kLowest || *x > kHighest)
    return std::nullopt;
  return static_cast<int>(*x);
}

std::optional<Vec2> as_point(const toml::node& node) {
  const toml::array* a = node.as_array();
  if (a == nullptr || a->size() != 2) return std::nullopt;
  const std::optional<double> x = as_number(*a->get(0));
  const std::optional<double> y = as_number(*a->get(1));
  if (!x || !y) return std::nullopt;
  return Vec2{*x, *y};
}

// The integers a key takes, by its rule and limit (not the int type's range, which is what
// the field happens to be stored in): "expected 2 or 3", "expected an integer from 0 to ...".
std::string int_range_text(const KeyInfo& key) {
  if (key.rule == Rule::two_or_three) return "expected 2 or 3";
  const long long lo = key.rule == Rule::at_least_one  ? 1
                       : key.rule == Rule::nonnegative ? 0
                                                       : std::numeric_limits<int>::min();
  const long long hi = key.max < static_cast<double>(std::numeric_limits<int>::max())
                           ? static_cast<long long>(key.max)
                           : std::numeric_limits<int>::max();
  return fmt::format("expected an integer from {} to {}", lo, hi);
}

// A seed: a non-negative TOML integer (TOML's integers are signed 64-bit, so at most 2^63 - 1;
// the --seed flag takes the whole uint64 range), or a float with such an integral value.
std::optional<std::uint64_t> as_seed(const toml::node& node) {
  if (const auto* v = node.as_integer()) {
    if (v->get() < 0) return std::nullopt;
    return static_cast<std::uint64_t>(v->get());
  }
  const std::optional<double> x = as_number(node);
  if (!x || !std::isfinite(*x) || std::trunc(*x) != *x || *x < 0 || *x > 9007199254740992.0)
    return std::nullopt;  // beyond 2^53 a double is no longer every integer
  return static_cast<std::uint64_t>(*x);
}

template <class T>
void store(std::optional<T> value, T* field, const KeyRef& ref, const toml::node& node) {
  if (!value) throw_type_error(ref, node);
  *field = *value;
}

}  // namespace

void assign_choice(const KeyRef& ref, const ChoiceRef& field, std::string_view text) {
  if (!field.set(field.field, text))
    throw ScenarioError(fmt::format("{} = \"{}\" is not allowed; use one of {}", ref.name(),
                                    printable(text), format_choices(*ref.key)));
}

void assign(const KeyRef& ref, const toml::node& node, Scenario& s) {
  std::visit(
      Overloaded{[&](double* f) { store(as_number(node), f, ref, node); },
                 [&](int* f) {
                   if (const auto x = as_number(node);
                       x && std::isfinite(*x) && std::trunc(*x) == *x && !as_int(node))
                     throw ScenarioError(fmt::format("{} = {}: {}", ref.name(),
                                                     printable(node_text(node)),
                                                     int_range_text(*ref.key)));
                   store(as_int(node), f, ref, node);
                 },
                 [&](std::uint64_t* f) { store(as_seed(node), f, ref, node); },
                 [&](Vec2* f) { store(as_point(node), f, ref, node); },
                 [&](std::string* f) { store(node.value_exact<std::string>(), f, ref, node); },
                 [&](const ChoiceRef& f) {
                   const std::optional<std::string> text = node.value_exact<std::string>();
                   if (!text) throw_type_error(ref, node);
                   assign_choice(ref, f, *text);
                 }},
      field_of(ref, s));
}

}  // namespace isac::scenario_detail
