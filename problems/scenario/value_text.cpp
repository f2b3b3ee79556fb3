// Values as text (value_text.hpp, internal): TOML strings and points, a field's value, a key's
// choices and what it accepts; and split_list (scenario_io.hpp), a comma-separated list's items.
#include "isac/problems/scenario/value_text.hpp"

#include <fmt/format.h>

#include <variant>
#include <vector>

#include "isac/problems/scenario/scenario_io.hpp"

namespace isac::scenario_detail {

std::string toml_quoted(std::string_view text) {
  std::string out = "\"";
  for (const char c : text) {
    const auto code = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (code < 0x20 || code == 0x7f) {
      out += fmt::format("\\u{:04X}", code);
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::string format_point(const Vec2& p) { return fmt::format("[{}, {}]", p[0], p[1]); }

std::string format_value(const FieldRef& ref) {
  return std::visit(Overloaded{[](double* x) { return fmt::format("{}", *x); },
                               [](int* x) { return fmt::format("{}", *x); },
                               [](std::uint64_t* x) { return fmt::format("{}", *x); },
                               [](Vec2* p) { return format_point(*p); },
                               [](std::string* t) { return toml_quoted(*t); },
                               [](const ChoiceRef& c) { return toml_quoted(c.get(c.field)); }},
                    ref);
}

std::string format_choices(const KeyInfo& key) {
  std::string out;
  for (std::string_view c : key.choices) out += (out.empty() ? "" : ", ") + toml_quoted(c);
  return out;
}

std::string expected_text(const KeyInfo& key) {
  return std::visit(
      Overloaded{[](double*) -> std::string { return "a number"; },
                 [](int*) -> std::string { return "an integer"; },
                 // TOML's integers are signed 64-bit: a file or --set reaches 2^63 - 1.
                 [](std::uint64_t*) -> std::string {
                   return "an integer from 0 to 9223372036854775807 (TOML's largest; the --seed "
                          "flag takes 0 to 2^64 - 1)";
                 },
                 [](Vec2*) -> std::string { return "a point [x, y] of two numbers"; },
                 [&](std::string*) {
                   return std::string(key.rule == Rule::choice_list ? "a comma-separated list of "
                                                                    : "a string, one of ") +
                          format_choices(key);
                 },
                 [&](const ChoiceRef&) { return "a string, one of " + format_choices(key); }},
      default_field(key));
}

}  // namespace isac::scenario_detail

namespace isac {

std::vector<std::string> split_list(std::string_view text) {
  std::vector<std::string> items;
  std::size_t begin = 0;
  while (begin <= text.size()) {
    std::size_t end = text.find(',', begin);
    if (end == std::string_view::npos) end = text.size();
    std::string_view item = text.substr(begin, end - begin);
    while (!item.empty() && item.front() == ' ') item.remove_prefix(1);
    while (!item.empty() && item.back() == ' ') item.remove_suffix(1);
    if (!item.empty()) items.emplace_back(item);
    begin = end + 1;
  }
  return items;
}

}  // namespace isac
