// Spelling hints for unknown keys (spelling.hpp, internal): the edit distance of a name to every
// key and to its dotted tails, the nearest keys, and the "did you mean" messages.
#include "isac/problems/scenario/spelling.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <limits>
#include <optional>
#include <vector>

#include "isac/problems/scenario/key_names.hpp"
#include "isac/support/printable.hpp"

namespace isac::scenario_detail {
namespace {

std::size_t levenshtein(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];  // row[i-1][j-1]
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

// How far `name` is from `key`: the edit distance to the key or to one of its dotted tails
// ("energy_j" and "power.p0" are tails of "uav.energy_j" and "uav.power.p0"), where a name that
// a tail starts with counts as one edit ("uav.energy" and "vmax" are cut-short names).
std::size_t key_distance(std::string_view name, std::string_view key) {
  std::size_t best = std::numeric_limits<std::size_t>::max();
  for (std::string_view tail = key;;) {
    std::size_t d = levenshtein(name, tail);
    if (tail.size() > name.size() && tail.starts_with(name) && name.size() >= 2)
      d = std::min<std::size_t>(d, 1);
    best = std::min(best, d);
    const std::size_t dot = tail.find('.');
    if (dot == std::string_view::npos) return best;
    tail.remove_prefix(dot + 1);
  }
}

// The names among `candidates` nearest to `name` (up to three tied ones, those of the name's own
// section first), or none when even the nearest differs in more than about half of the name.
std::vector<std::string_view> nearest_names(std::string_view name,
                                            const std::vector<std::string_view>& candidates) {
  // Keys are short: a long name is far from all of them, and its edit distances would take
  // minutes (a 75 MB key from a file).
  if (name.size() > 100) return {};
  std::size_t best = std::numeric_limits<std::size_t>::max();
  std::vector<std::string_view> keys;
  for (std::string_view key : candidates) {
    const std::size_t d = key_distance(name, key);
    if (d < best) keys.clear(), best = d;
    if (d == best) keys.push_back(key);
  }
  if (best > std::max<std::size_t>(2, name.size() / 2)) return {};
  const std::string_view section = name.substr(0, name.find('.') + 1);
  std::stable_partition(keys.begin(), keys.end(), [&](std::string_view k) {
    return !section.empty() && k.starts_with(section);
  });
  if (keys.size() > 3) keys.resize(3);
  return keys;
}

// "unknown key 'x'; did you mean 'a', 'b' or 'c'?"; `shown` turns a candidate into its name.
template <class Shown>
std::string unknown_message(std::string_view name, const std::vector<std::string_view>& near,
                            Shown shown) {
  std::string out = fmt::format("unknown key '{}'", printable(name));
  if (near.empty()) return out + " (no key has a similar name)";
  for (std::size_t i = 0; i < near.size(); ++i)
    out += fmt::format("{}'{}'",
                       i == 0                ? "; did you mean "
                       : i + 1 < near.size() ? ", "
                                             : " or ",
                       shown(near[i]));
  return out + "?";
}

}  // namespace

std::string unknown_key_message(std::string_view name) {
  if (is_section(name)) {
    std::string_view first;
    for (std::string_view key : section_key_names())
      if (first.empty() && key.starts_with(std::string(name) + ".")) first = key;
    return fmt::format("'{}' is a section of keys, not a key; name one of its keys, e.g. '{}'",
                       printable(name), first);
  }
  if (const std::optional<Array> a = array_named(name))
    return fmt::format(
        "'{}' is an array of elements [[{}]], not a key; name a key of one, e.g. "
        "'{}[0].{}'",
        printable(name), array_name(*a), array_name(*a), element_key_tails(*a).front());
  const std::vector<std::string_view> near = nearest_names(name, section_key_names());
  return unknown_message(name, near, [](std::string_view k) { return std::string(k); });
}

std::string unknown_element_key_message(Array a, std::size_t i, std::string_view tail) {
  const std::string element = fmt::format("{}[{}]", array_name(a), i);
  const std::vector<std::string_view> tails = element_key_tails(a);
  if (is_prefix_of_any(tail, tails)) {
    std::string_view first;
    for (std::string_view k : tails)
      if (first.empty() && k.starts_with(std::string(tail) + ".")) first = k;
    return fmt::format(
        "'{}.{}' is a section of keys, not a key; name one of its keys, e.g. "
        "'{}.{}'",
        element, printable(tail), element, first);
  }
  const std::vector<std::string_view> near = nearest_names(tail, tails);
  return unknown_message(element + "." + std::string(tail), near,
                         [&](std::string_view k) { return element + "." + std::string(k); });
}

}  // namespace isac::scenario_detail
