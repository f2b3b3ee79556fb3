#include "list_flags.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <optional>
#include <string>

#include "flag_values.hpp"
#include "isac/support/printable.hpp"

namespace isac::app {

namespace {

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& i : items) out += (out.empty() ? "" : ", ") + i;
  return out;
}

[[noreturn]] void too_many_values(const std::string& text, double count) {
  throw UsageError(fmt::format("--values = '{}' gives {:.6g} values, more than the limit of {}",
                               printable(text), count, kMaxSweepValues));
}

}  // namespace

// "a,b,c" or "first:last:step" (three finite numbers, read whole).
std::vector<std::string> parse_values(const std::string& text) {
  std::vector<std::string> out;
  if (std::count(text.begin(), text.end(), ':') == 2) {
    const std::size_t c1 = text.find(':'), c2 = text.find(':', c1 + 1);
    const std::optional<double> first = read_number(text.substr(0, c1));
    const std::optional<double> last = read_number(text.substr(c1 + 1, c2 - c1 - 1));
    const std::optional<double> step = read_number(text.substr(c2 + 1));
    if (!first || !last || !step || !(*step > 0) || *last < *first) {
      throw UsageError("--values = '" + printable(text) +
                       "': a range is first:last:step of finite numbers with step > 0 and "
                       "last >= first");
    }
    // first + i step, not a running sum (which drifts: 0:1:0.1 gave 0.30000000000000004 and
    // 0.9999999999999999), written with 12 significant digits so that 0.1 steps stay 0.3, 1.
    // The count is checked before anything is made (0:1e18:1 would fill the memory).
    const double count = std::floor((*last - *first) / *step + 1e-9) + 1;
    if (!(count <= kMaxSweepValues)) too_many_values(text, count);
    const auto n = static_cast<long>(count) - 1;
    for (long i = 0; i <= n; ++i) out.push_back(fmt::format("{:.12g}", *first + i * *step));
    return out;
  }
  const auto commas = std::count(text.begin(), text.end(), ',');
  if (commas >= kMaxSweepValues) too_many_values(text, static_cast<double>(commas + 1));
  // Items end at commas outside brackets, so that an array value ([200,1300]) stays one item
  // (and is then refused whole as not a number, instead of as its first half).
  int depth = 0;
  std::string item;
  const auto finish = [&] {
    if (item.empty()) {
      throw UsageError(
          fmt::format("--values = '{}': item {} is empty; give values separated by "
                      "single commas",
                      printable(text), out.size() + 1));
    }
    out.push_back(item);
    item.clear();
  };
  for (const char c : text) {
    depth += c == '[' ? 1 : c == ']' ? -1 : 0;
    if (c == ',' && depth <= 0) {
      finish();
    } else {
      item += c;
    }
  }
  finish();
  return out;
}

// The swept values must be numbers: sweep.csv and the plots put them on an axis.
void check_numeric(const std::string& key, const std::vector<std::string>& values) {
  for (const std::string& v : values) {
    double x = 0.0;
    const auto [p, ec] = std::from_chars(v.data(), v.data() + v.size(), x);
    if (ec != std::errc() || p != v.data() + v.size() || !std::isfinite(x)) {
      throw UsageError(
          fmt::format("--values: '{}' for {} is not a finite number (a sweep plots "
                      "its values on an axis)",
                      printable(v, 40), key));
    }
  }
  // A value twice is the same point twice (one seed, identical rows): refused, not run twice.
  for (std::size_t i = 0; i < values.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (std::stod(values[j]) == std::stod(values[i])) {
        throw UsageError(
            fmt::format("--values: {} = {} is given twice (items {} and {}); each "
                        "value once",
                        key, values[i], j + 1, i + 1));
      }
    }
  }
}

// --etas read whole: every item a number in [0, 1], none empty, none twice (a repeated weight
// would be a second design of the same point).
std::vector<double> parse_etas(const std::string& text) {
  std::vector<double> etas;
  if (text.empty()) return etas;
  std::size_t begin = 0;
  while (true) {
    const std::size_t end = std::min(text.find(',', begin), text.size());
    const std::string item = text.substr(begin, end - begin);
    const std::optional<double> eta = read_number(item);
    if (item.empty()) {
      throw UsageError(
          fmt::format("--etas {}: item {} is empty; give numbers in [0, 1] "
                      "separated by single commas",
                      printable(text), etas.size() + 1));
    }
    if (!eta || *eta < 0.0 || *eta > 1.0) {
      throw UsageError(fmt::format("--etas {}: '{}' is not a number in [0, 1]", printable(text),
                                   printable(item)));
    }
    if (std::find(etas.begin(), etas.end(), *eta) != etas.end()) {
      throw UsageError(
          fmt::format("--etas {}: {} is given twice; each weight once", printable(text), item));
    }
    etas.push_back(*eta);
    if (end == text.size()) break;
    begin = end + 1;
  }
  return etas;
}

// Every name in `given` must be in `valid`; the error names the flag, the value and the
// allowed names.
void check_names(const std::string& flag, const std::vector<std::string>& given,
                 const std::vector<std::string>& valid) {
  for (std::size_t i = 0; i < given.size(); ++i) {
    const std::string& g = given[i];
    if (std::find(valid.begin(), valid.end(), g) == valid.end()) {
      throw UsageError(
          fmt::format("{}: unknown name '{}'; allowed: {}", flag, printable(g), join(valid)));
    }
    // A name twice would run twice and count twice in the profiles (fractions above 1).
    if (std::find(given.begin(), given.begin() + i, g) != given.begin() + i) {
      throw UsageError(fmt::format("{}: '{}' is given twice; each name once", flag, g));
    }
  }
}

}  // namespace isac::app
