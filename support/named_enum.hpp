// Enums with names: one table per enum says which names its values have, and everything that
// reads or writes the names (scenario keys, command-line flags, result files, errors that list
// the allowed names) goes through it. Text becomes an enum once, at the edge where it enters the
// program; inside, code compares enums, so that a misspelt name cannot compile.
//
// An enum takes part by declaring, in its own namespace (found by argument-dependent lookup),
//
//   constexpr std::array<std::pair<E, std::string_view>, N> enum_names(E) { return {{...}}; }
//
// with every value once, in the order the names are listed to a user.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <ostream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "isac/support/printable.hpp"

namespace isac {

template <class E>
concept NamedEnum = std::is_enum_v<E> && requires(E e) {
  enum_names(e);
};

// The value's name. Every value is in its table (a test walks them), so the empty name is never
// returned for a value of the enum.
template <NamedEnum E>
constexpr std::string_view name_of(E value) {
  for (const auto& [v, name] : enum_names(E{}))
    if (v == value) return name;
  return {};
}

// The value of a name, or nothing when the name is not one of the enum's (exact spelling).
template <NamedEnum E>
constexpr std::optional<E> enum_named(std::string_view name) {
  for (const auto& [v, n] : enum_names(E{}))
    if (n == name) return v;
  return std::nullopt;
}

// Every name, in the table's order.
template <NamedEnum E>
std::vector<std::string_view> names_of() {
  std::vector<std::string_view> names;
  for (const auto& entry : enum_names(E{})) names.push_back(entry.second);
  return names;
}

// Every value, in the table's order.
template <NamedEnum E>
std::vector<E> values_of() {
  std::vector<E> values;
  for (const auto& entry : enum_names(E{})) values.push_back(entry.first);
  return values;
}

// "paper, reference, log": the names for an error message or a help text.
template <NamedEnum E>
std::string names_text(std::string_view separator = ", ") {
  std::string text;
  for (const auto& entry : enum_names(E{})) {
    if (!text.empty()) text += separator;
    text += entry.second;
  }
  return text;
}

// The value of `text`, or std::invalid_argument naming `what` (the field or flag), the text and
// the allowed names: "--approach = 'x' is not allowed; use one of tradeoff, comm-only, ...".
// The text is shown escaped and cut (support/printable.hpp).
template <NamedEnum E>
E parse_enum(std::string_view what, std::string_view text) {
  if (const std::optional<E> value = enum_named<E>(text)) return *value;
  throw std::invalid_argument(std::string(what) + " = '" + printable(text) +
                              "' is not allowed; use one of " + names_text<E>());
}

// Streams write the name (test messages, logs).
template <NamedEnum E>
std::ostream& operator<<(std::ostream& os, E value) {
  return os << name_of(value);
}

}  // namespace isac

// fmt::format("{}", value) writes the value's name.
template <isac::NamedEnum E>
struct fmt::formatter<E> : fmt::formatter<std::string_view> {
  template <class Context>
  auto format(E value, Context& ctx) const {
    return fmt::formatter<std::string_view>::format(isac::name_of(value), ctx);
  }
};
