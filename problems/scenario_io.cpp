#include "isac/problems/scenario_io.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <variant>

#include "isac/problems/printable.hpp"
#include "isac/problems/propulsion.hpp"
#include "isac/problems/solver_catalog.hpp"
#include "isac/problems/stage.hpp"

namespace isac {
namespace {

// A pointer to the field a key names; the variant's alternative is the key's kind
// (number, integer, point, string).
using FieldRef = std::variant<double*, int*, Vec2*, std::string*>;

// The check validate_scenario applies to one key on its own (cross-key checks are separate).
enum class Rule {
  finite,
  positive,
  nonnegative,
  unit_interval,
  at_least_one,
  two_or_three,  // an integer exponent: 2 or 3 (its range [2, 3])
  in_area,
  choice,
  choice_list  // a comma-separated list of distinct choices, at least one
};

constexpr double kNoMax = std::numeric_limits<double>::infinity();

struct KeyInfo {
  std::string_view name;  // "section.key"
  FieldRef (*field)(Scenario&);
  Rule rule;
  // Upper limit of a number or integer key (kNoMax: none); with the rule's lower limit it is the
  // key's documented range (docs/CLI.md "Ranges and budgets"). The limits keep every derived
  // quantity finite; the run's time and memory are bounded by the waypoint budgets
  // (kMaxMissionWaypoints, kMaxDesignWaypoints), checked in validate_scenario.
  double max;
  std::string_view description;
  std::vector<std::string_view> choices = {};  // allowed values of a Rule::choice string
};

// A captureless accessor per key keeps the table a plain list; reads and writes share it.
#define ISAC_FIELD(member) [](Scenario& s) -> FieldRef { return &s.member; }

// The one key table (MODEL.md "Scenario keys"), in the order of that table.
const std::vector<KeyInfo>& key_table() {
  static const std::vector<KeyInfo> table = {
      {"channel.alpha0_db", ISAC_FIELD(channel.alpha0_db), Rule::finite, 300,
       "comm reference channel gain at 1 m, dB"},
      {"channel.beta0_db", ISAC_FIELD(channel.beta0_db), Rule::finite, 300,
       "radar reference channel gain at 1 m, dB"},
      {"channel.n0_dbm_per_hz", ISAC_FIELD(channel.n0_dbm_per_hz), Rule::finite, 300,
       "noise power spectral density N0, dBm/Hz; sigma0^2 = N0 B"},
      {"channel.bandwidth_hz", ISAC_FIELD(channel.bandwidth_hz), Rule::positive, 1e12,
       "bandwidth B, Hz"},
      {"channel.power_dbm", ISAC_FIELD(channel.power_dbm), Rule::finite, 300,
       "transmit power P, dBm"},
      {"channel.processing_gain", ISAC_FIELD(channel.processing_gain), Rule::positive, 1e6,
       "radar processing gain Gp as a fraction of B"},
      {"channel.a", ISAC_FIELD(channel.a), Rule::positive, 1e12,
       "range-noise constant a of eq. 19"},
      {"uav.altitude_m", ISAC_FIELD(uav.altitude_m), Rule::positive, 1e5, "flight altitude H, m"},
      {"uav.vmax_mps", ISAC_FIELD(uav.vmax_mps), Rule::positive, 1e4, "maximum speed Vmax, m/s"},
      {"uav.flight_s", ISAC_FIELD(uav.flight_s), Rule::positive, 1e5,
       "flight time Tf between waypoints, s"},
      {"uav.hover_s", ISAC_FIELD(uav.hover_s), Rule::positive, 1e5,
       "hover time Th at a hovering point, s"},
      {"uav.vstr_mps", ISAC_FIELD(uav.vstr_mps), Rule::positive, 1e4,
       "speed Vstr of the straight initial path, m/s (<= Vmax)"},
      {"uav.mu", ISAC_FIELD(uav.mu), Rule::at_least_one, kMaxDesignWaypoints,
       "every mu-th waypoint is a hovering point"},
      {"uav.base", ISAC_FIELD(uav.base), Rule::in_area, kNoMax, "charging base b [x, y], m"},
      {"uav.energy_j", ISAC_FIELD(uav.energy_j), Rule::positive, 1e9, "mission energy E_tot, J"},
      {"uav.power.p0", ISAC_FIELD(uav.power.p0), Rule::positive, 1e6,
       "blade profile power in hover P0, W"},
      {"uav.power.pi", ISAC_FIELD(uav.power.pi), Rule::positive, 1e6,
       "induced power in hover PI, W"},
      {"uav.power.utip", ISAC_FIELD(uav.power.utip), Rule::positive, 1e6,
       "rotor blade tip speed Utip, m/s"},
      {"uav.power.v0", ISAC_FIELD(uav.power.v0), Rule::positive, 1e6,
       "mean rotor induced velocity in hover v0, m/s"},
      {"uav.power.d0", ISAC_FIELD(uav.power.d0), Rule::positive, 1e6, "fuselage drag ratio D0"},
      {"uav.power.rho", ISAC_FIELD(uav.power.rho), Rule::positive, 1e6, "air density rho, kg/m^3"},
      {"uav.power.s", ISAC_FIELD(uav.power.s), Rule::positive, 1e6,
       "rotor solidity s (dimensionless, clarification 1)"},
      {"uav.power.a", ISAC_FIELD(uav.power.a), Rule::positive, 1e6, "rotor disc area A, m^2"},
      {"uav.power.parasite_exponent", ISAC_FIELD(uav.power.parasite_exponent), Rule::two_or_three,
       3, "speed exponent e of the parasite power 0.5 D0 rho s A V^e: 3 (eq. 29) or 2"},
      {"area.lx_m", ISAC_FIELD(area.lx_m), Rule::positive, 2e4, "area size Lx, m"},
      {"area.ly_m", ISAC_FIELD(area.ly_m), Rule::positive, 2e4, "area size Ly, m"},
      {"scene.user", ISAC_FIELD(scene.user), Rule::in_area, kNoMax,
       "communication user c [x, y], m"},
      {"scene.target", ISAC_FIELD(scene.target), Rule::in_area, kNoMax,
       "true target t [x, y], m (evaluation only)"},
      {"scene.target_guess", ISAC_FIELD(scene.target_guess), Rule::in_area, kNoMax,
       "initial target estimate [x, y], m (design)"},
      {"design.eta", ISAC_FIELD(design.eta), Rule::unit_interval, 1,
       "weight of the CRB in the objective, [0, 1]"},
      {"design.n_stage", ISAC_FIELD(design.n_stage), Rule::at_least_one, kMaxDesignWaypoints,
       "waypoints per stage N_stg (>= mu)"},
      {"design.method",
       ISAC_FIELD(design.method),
       Rule::choice,
       kNoMax,
       "stage solver: SCA (Section IV), the direct NLP, or SCA then direct",
       {"sca", "direct", "sca+direct"}},
      {"design.scaling", ISAC_FIELD(design.scaling), Rule::choice, kNoMax,
       "weighted objective's scaling (clarification 3; log: eta ln CRB~ - (1 - eta) ln Rbar)",
       [] {
         std::vector<std::string_view> choices;
         for (const std::string& c : objective_scalings()) choices.emplace_back(c);
         return choices;
       }()},
      {"design.objective", ISAC_FIELD(design.objective), Rule::choice, kNoMax,
       "what a stage design optimises: the weighted objective, min CRB~ under a mean-rate "
       "floor, or max mean rate under a CRB~ cap (mission: running whole-mission values; a stage "
       "out of reach is clipped)",
       [] {
         std::vector<std::string_view> choices;
         for (const std::string& c : design_objectives()) choices.emplace_back(c);
         return choices;
       }()},
      {"design.rate_floor_bps", ISAC_FIELD(design.rate_floor_bps), Rule::nonnegative, 1e13,
       "rate-floor: least mean rate Rbar, bit/s"},
      {"design.crb_cap_m2", ISAC_FIELD(design.crb_cap_m2), Rule::positive, 1e12,
       "crb-cap: largest CRB~ at the design estimate, m^2"},
      {"design.starts", ISAC_FIELD(design.starts), Rule::choice_list, kNoMax,
       "multistart: start families tried per stage design, comma-separated (the best is kept), "
       "or auto (direct: straight,user; sca, sca+direct: straight)",
       [] {
         std::vector<std::string_view> choices{"auto"};
         for (const std::string& f : start_families()) choices.emplace_back(f);
         return choices;
       }()},
      {"design.solver", ISAC_FIELD(design.solver), Rule::choice, kNoMax,
       "NLP solver of the stage methods (isac solvers lists them)",
       [] {
         std::vector<std::string_view> choices;
         for (const SolverEntry& e : solver_catalog()) choices.push_back(e.name);
         return choices;
       }()},
      {"estimation.runs", ISAC_FIELD(estimation.runs), Rule::at_least_one, kMaxRuns,
       "Monte Carlo runs"},
      {"estimation.seed", ISAC_FIELD(estimation.seed), Rule::nonnegative, kNoMax, "RNG seed"},
  };
  return table;
}

#undef ISAC_FIELD

template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};
template <class... F>
Overloaded(F...) -> Overloaded<F...>;

FieldRef field_of(const KeyInfo& key, Scenario& s) { return key.field(s); }

// Reads share the writers' accessor; nothing is written through the pointer it returns.
FieldRef field_of(const KeyInfo& key, const Scenario& s) {
  return key.field(const_cast<Scenario&>(s));
}

// ---------------------------------------------------------------------------------------------
// Formatting. fmt's "{}" is the shortest round-trip form, and it switches to an exponent before
// an integral double could overflow a TOML (int64) integer, so its output always reads back.

// A TOML basic string; written by hand because toml++ prints literal ('...') strings.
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
                               [](Vec2* p) { return format_point(*p); },
                               [](std::string* t) { return toml_quoted(*t); }},
                    ref);
}

std::string_view kind_name(const FieldRef& ref) {
  return std::visit(
      Overloaded{[](double*) { return "number"; }, [](int*) { return "integer"; },
                 [](Vec2*) { return "[x, y]"; }, [](std::string*) { return "string"; }},
      ref);
}

std::string format_choices(const KeyInfo& key) {
  std::string out;
  for (std::string_view c : key.choices) out += (out.empty() ? "" : ", ") + toml_quoted(c);
  return out;
}

// What a key accepts, for "expected ..." messages.
std::string expected_text(const KeyInfo& key, const Scenario& s) {
  return std::visit(Overloaded{[](double*) -> std::string { return "a number"; },
                               [](int*) -> std::string { return "an integer"; },
                               [](Vec2*) -> std::string { return "a point [x, y] of two numbers"; },
                               [&](std::string*) {
                                 return std::string(key.rule == Rule::choice_list
                                                        ? "a comma-separated list of "
                                                        : "a string, one of ") +
                                        format_choices(key);
                               }},
                    field_of(key, s));
}

// A TOML value as the user wrote it, in the same style as format_value.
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

// The allowed range of a number or integer key, "(0, 1e+09]", from its rule and max; empty for
// points and strings (their rules say what is allowed).
std::string range_text(const KeyInfo& key) {
  const std::string max = key.max == kNoMax ? "inf)" : fmt::format("{:g}]", key.max);
  switch (key.rule) {
    case Rule::finite:
      return key.max == kNoMax ? "" : "(-inf, " + max;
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
      return "";
  }
  return "";
}

// ---------------------------------------------------------------------------------------------
// Key lookup.

const KeyInfo* find_key(std::string_view name) {
  for (const KeyInfo& key : key_table())
    if (key.name == name) return &key;
  return nullptr;
}

bool is_section(std::string_view name) {
  for (const KeyInfo& key : key_table())
    if (key.name.size() > name.size() && key.name.starts_with(name) && key.name[name.size()] == '.')
      return true;
  return false;
}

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

// The keys nearest to `name` (up to three tied ones, those of the name's own section first),
// or none when even the nearest differs in more than about half of the name.
std::vector<std::string_view> nearest_keys(std::string_view name) {
  // Keys are short: a long name is far from all of them, and its edit distances would take
  // minutes (a 75 MB key from a file).
  if (name.size() > 100) return {};
  std::size_t best = std::numeric_limits<std::size_t>::max();
  std::vector<std::string_view> keys;
  for (const KeyInfo& key : key_table()) {
    const std::size_t d = key_distance(name, key.name);
    if (d < best) keys.clear(), best = d;
    if (d == best) keys.push_back(key.name);
  }
  if (best > std::max<std::size_t>(2, name.size() / 2)) return {};
  const std::string_view section = name.substr(0, name.find('.') + 1);
  std::stable_partition(keys.begin(), keys.end(), [&](std::string_view k) {
    return !section.empty() && k.starts_with(section);
  });
  if (keys.size() > 3) keys.resize(3);
  return keys;
}

std::string unknown_key_message(std::string_view name) {
  if (is_section(name)) {
    std::string_view first;
    for (const KeyInfo& key : key_table())
      if (first.empty() && key.name.starts_with(std::string(name) + ".")) first = key.name;
    return fmt::format("'{}' is a section of keys, not a key; name one of its keys, e.g. '{}'",
                       printable(name), first);
  }
  const std::vector<std::string_view> near = nearest_keys(name);
  std::string out = fmt::format("unknown key '{}'", printable(name));
  if (near.empty()) return out + " (no key has a similar name)";
  for (std::size_t i = 0; i < near.size(); ++i)
    out += fmt::format("{}'{}'",
                       i == 0                ? "; did you mean "
                       : i + 1 < near.size() ? ", "
                                             : " or ",
                       near[i]);
  return out + "?";
}

const KeyInfo& key_or_throw(std::string_view name) {
  if (const KeyInfo* key = find_key(name)) return *key;
  throw UnknownKeyError(unknown_key_message(name));
}

// ---------------------------------------------------------------------------------------------
// Assignment of a parsed TOML value to a key.

[[noreturn]] void throw_type_error(const KeyInfo& key, const toml::node& node, const Scenario& s) {
  throw ScenarioError(fmt::format("{} = {}: expected {}", key.name, printable(node_text(node)),
                                  expected_text(key, s)));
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

template <class T>
void store(std::optional<T> value, T* field, const KeyInfo& key, const toml::node& node,
           const Scenario& s) {
  if (!value) throw_type_error(key, node, s);
  *field = *value;
}

void assign(const KeyInfo& key, const toml::node& node, Scenario& s) {
  std::visit(
      Overloaded{[&](double* f) { store(as_number(node), f, key, node, s); },
                 [&](int* f) {
                   if (const auto x = as_number(node);
                       x && std::isfinite(*x) && std::trunc(*x) == *x && !as_int(node))
                     throw ScenarioError(fmt::format("{} = {}: expected an integer from {} to {}",
                                                     key.name, printable(node_text(node)),
                                                     std::numeric_limits<int>::min(),
                                                     std::numeric_limits<int>::max()));
                   store(as_int(node), f, key, node, s);
                 },
                 [&](Vec2* f) { store(as_point(node), f, key, node, s); },
                 [&](std::string* f) { store(node.value_exact<std::string>(), f, key, node, s); }},
      field_of(key, s));
}

// ---------------------------------------------------------------------------------------------
// Files.

std::string location(const toml::source_region& where, std::string_view source) {
  return fmt::format("{}:{}:{}: ", printable(source, 200), where.begin.line, where.begin.column);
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
  try {
    if (key == nullptr && is_section(name))
      throw ScenarioError(fmt::format("{} = {}: '{}' is a section of keys, not a value", name,
                                      printable(node_text(node)), name));
    assign(key_or_throw(name), node, s);
  } catch (const UnknownKeyError& e) {
    throw UnknownKeyError(location(node.source(), source) + e.what());
  } catch (const ScenarioError& e) {
    throw ScenarioError(location(node.source(), source) + e.what());
  }
}

void apply_table(const toml::table& table, const std::string& prefix, std::string_view source,
                 Scenario& s) {
  for (const auto& [k, node] : table) {
    const std::string name =
        prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    apply_node(name, node, source, s);
  }
}

toml::table parse_toml(std::string_view text, std::string_view source) {
  try {
    return toml::parse(text, source);
  } catch (const toml::parse_error& e) {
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

// ---------------------------------------------------------------------------------------------
// Overrides.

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
toml::table parse_override_value(const KeyInfo& key, std::string_view text, const Scenario& s) {
  const auto fail = [&] {
    std::string why = expected_text(key, s);
    // TOML has no literal for a number beyond the doubles, and "expected a number" would puzzle.
    const std::string copy(text);
    char* end = nullptr;
    errno = 0;
    const double x = std::strtod(copy.c_str(), &end);
    if (!copy.empty() && end == copy.c_str() + copy.size() && errno == ERANGE && std::isinf(x))
      why += fmt::format(" (it is beyond the largest double, {:.3g})",
                         std::numeric_limits<double>::max());
    return ScenarioError(fmt::format("{} = {}: expected {}", key.name, printable(text), why));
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

// ---------------------------------------------------------------------------------------------
// Validation.

[[noreturn]] void invalid(const KeyInfo& key, const Scenario& s, std::string_view what) {
  // A string is shown as typed (escaped and cut by printable), the rest as in a dump.
  const FieldRef field = field_of(key, s);
  const std::string* const* text = std::get_if<std::string*>(&field);
  const std::string value = text != nullptr ? "\"" + printable(**text) + "\"" : format_value(field);
  throw ScenarioError(fmt::format("{} = {} {}", key.name, value, what));
}

void check_number(const KeyInfo& key, double x, const Scenario& s) {
  if (!std::isfinite(x)) invalid(key, s, "must be a finite number");
  if (key.rule == Rule::positive && !(x > 0)) invalid(key, s, "must be > 0");
  if (key.rule == Rule::nonnegative && !(x >= 0)) invalid(key, s, "must be >= 0");
  if (key.rule == Rule::unit_interval && !(x >= 0 && x <= 1)) invalid(key, s, "must lie in [0, 1]");
  if (x > key.max) invalid(key, s, fmt::format("must be <= {:g}", key.max));
}

void check_int(const KeyInfo& key, int n, const Scenario& s) {
  if (key.rule == Rule::at_least_one && n < 1) invalid(key, s, "must be >= 1");
  if (key.rule == Rule::two_or_three && (n < 2 || n > 3)) invalid(key, s, "must be 2 or 3");
  if (key.rule == Rule::nonnegative && n < 0) invalid(key, s, "must be >= 0");
  if (n > key.max) invalid(key, s, fmt::format("must be <= {:g}", key.max));
}

void check_point(const KeyInfo& key, const Vec2& p, const Scenario& s) {
  if (!std::isfinite(p[0]) || !std::isfinite(p[1])) invalid(key, s, "must be finite");
  const double lx = s.area.lx_m;
  const double ly = s.area.ly_m;
  if (key.rule == Rule::in_area && !(p[0] >= 0 && p[0] <= lx && p[1] >= 0 && p[1] <= ly))
    invalid(key, s,
            fmt::format("lies outside the area [0, {}] x [0, {}] (area.lx_m x area.ly_m)", lx, ly));
}

void check_choice(const KeyInfo& key, const std::string& text, const Scenario& s) {
  const auto allowed = [&](std::string_view item) {
    return std::find(key.choices.begin(), key.choices.end(), item) != key.choices.end();
  };
  if (key.rule == Rule::choice && !allowed(text))
    invalid(key, s, "is not allowed; use one of " + format_choices(key));
  if (key.rule != Rule::choice_list) return;
  const std::vector<std::string> items = split_list(text);
  if (items.empty()) invalid(key, s, "is empty; give one or more of " + format_choices(key));
  if (items.size() > 1 && std::find(items.begin(), items.end(), "auto") != items.end())
    invalid(key, s, "mixes \"auto\" with start families; give either \"auto\" or a list");
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (!allowed(items[i]))
      invalid(key, s,
              fmt::format("has '{}', which is not allowed; use a comma-separated list of {}",
                          printable(items[i]), format_choices(key)));
    if (std::find(items.begin(), items.begin() + static_cast<std::ptrdiff_t>(i), items[i]) !=
        items.begin() + static_cast<std::ptrdiff_t>(i))
      invalid(key, s, fmt::format("names '{}' twice", printable(items[i])));
  }
}

void check_key(const KeyInfo& key, const Scenario& s) {
  std::visit(
      Overloaded{[&](double* x) { check_number(key, *x, s); },
                 [&](int* n) { check_int(key, *n, s); }, [&](Vec2* p) { check_point(key, *p, s); },
                 [&](std::string* t) { check_choice(key, *t, s); }},
      field_of(key, s));
}

// dB values that are finite can still under/overflow in linear units, which would turn the
// SNR or gamma into 0 or inf.
void check_linear(std::string_view key_name, double linear, const Scenario& s) {
  if (std::isfinite(linear) && linear > 0) return;
  invalid(key_or_throw(key_name), s, fmt::format("gives {} in linear units", linear));
}

void check_derived(const Scenario& s) {
  check_linear("channel.alpha0_db", s.alpha0(), s);
  check_linear("channel.beta0_db", s.beta0(), s);
  check_linear("channel.power_dbm", s.tx_power_w(), s);
  check_linear("channel.n0_dbm_per_hz", s.noise_power_w(), s);
}

void check_cross_keys(const Scenario& s) {
  if (s.design.n_stage < s.uav.mu)
    invalid(key_or_throw("design.n_stage"), s,
            fmt::format("must be >= uav.mu = {} (a stage needs a hovering point): raise "
                        "design.n_stage or lower uav.mu",
                        s.uav.mu));
  if (s.uav.vstr_mps > s.uav.vmax_mps)
    invalid(key_or_throw("uav.vstr_mps"), s,
            fmt::format("must be <= uav.vmax_mps = {}: lower uav.vstr_mps or raise uav.vmax_mps",
                        s.uav.vmax_mps));
}

// `x` with `decimals` fixed decimals, or in exponent form once that would print hundreds of
// digits (uav.power.p0 = 1e300 is a valid number).
std::string readable(double x, int decimals) {
  if (std::abs(x) < 1e9) return fmt::format("{:.{}f}", x, decimals);
  return fmt::format("{:.6g}", x);
}

// Clarification 6: the mission must afford 3 hovering points, i.e. 3 mu waypoints flown at the
// power-minimising speed plus 3 hovers. This is least_stage_energy_j(uav, 3 mu), written out
// in doubles so that a huge mu cannot overflow 3 mu.
void check_three_hover_energy(const Scenario& s) {
  const UavParams& uav = s.uav;
  double v_best = 0;
  const double p_fly = min_propulsion_power_w(uav.power, uav.vmax_mps, &v_best);
  const double p_hover = propulsion_power_w(uav.power, 0.0);
  const double n_fly = 3.0 * uav.mu;
  const double needed = uav.flight_s * n_fly * p_fly + uav.hover_s * 3.0 * p_hover;
  if (uav.energy_j >= needed) return;
  invalid(key_or_throw("uav.energy_j"), s,
          fmt::format("cannot buy 3 hovering points: that needs at least {} J ({} waypoints "
                      "at the least power {} W at {:.4g} m/s for {} s each, plus 3 hovers "
                      "of {} s at P(0) = {} W); raise uav.energy_j, or lower uav.mu, "
                      "uav.flight_s, uav.hover_s or the power constants uav.power.*",
                      readable(needed, 1), n_fly, readable(p_fly, 2), v_best, uav.flight_s,
                      uav.hover_s, readable(p_hover, 1)));
}

// The mission budget: no approach flies more waypoints than the energy buys at the least power
// (every waypoint costs at least Tf P_min), so E_tot below the least energy of
// kMaxMissionWaypoints + 1 waypoints bounds every mission's length, time and memory.
void check_waypoint_budget(const Scenario& s) {
  const double too_many = least_stage_energy_j(s.uav, kMaxMissionWaypoints + 1);
  if (s.uav.energy_j < too_many) return;
  invalid(key_or_throw("uav.energy_j"), s,
          fmt::format("buys more than {} waypoints (the mission budget; {} waypoints need only "
                      "{:.1f} J at the least power): must be < {:.1f} J with these uav keys",
                      kMaxMissionWaypoints, kMaxMissionWaypoints + 1, too_many, too_many));
}

}  // namespace

// -------------------------------------------------------------------------------------------
// Public API.

Scenario parse_scenario_toml(std::string_view toml_text, std::string_view source_name) {
  Scenario s = default_scenario();
  apply_table(parse_toml(toml_text, source_name), "", source_name, s);
  return s;
}

Scenario load_scenario_file(const std::string& path) {
  return parse_scenario_toml(read_text_file(path), path);
}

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

void apply_override(Scenario& scenario, std::string_view assignment) {
  const std::size_t eq = assignment.find('=');
  if (eq == std::string_view::npos || trim(assignment.substr(0, eq)).empty())
    throw ScenarioError(
        fmt::format("override '{}' is not of the form section.key=value", printable(assignment)));
  const KeyInfo& key = key_or_throw(trim(assignment.substr(0, eq)));
  const std::string_view text = trim(assignment.substr(eq + 1));
  // A shell eats the quotes of --set design.method="direct", so bare strings are taken as is.
  const FieldRef field = field_of(key, scenario);
  if (std::string* const* text_field = std::get_if<std::string*>(&field);
      text_field != nullptr && !is_quoted(text)) {
    **text_field = std::string(text);
    return;
  }
  const toml::table doc = parse_override_value(key, text, scenario);
  assign(key, *doc.get("v"), scenario);
}

void validate_scenario(const Scenario& scenario) {
  // Points are checked after the area sizes they are compared with.
  for (const KeyInfo& key : key_table())
    if (key.rule != Rule::in_area) check_key(key, scenario);
  for (const KeyInfo& key : key_table())
    if (key.rule == Rule::in_area) check_key(key, scenario);
  check_derived(scenario);
  check_cross_keys(scenario);
  check_three_hover_energy(scenario);
  check_waypoint_budget(scenario);
}

Scenario load_scenario(const std::string& path, const std::vector<std::string>& overrides) {
  Scenario s = path.empty() ? default_scenario() : load_scenario_file(path);
  for (const std::string& assignment : overrides) apply_override(s, assignment);
  validate_scenario(s);
  return s;
}

nlohmann::json scenario_to_json(const Scenario& scenario) {
  nlohmann::json out = nlohmann::json::object();
  for (const KeyInfo& key : key_table()) {
    std::string pointer(1, '/');  // "/" + name trips a GCC 12 -Wrestrict false positive
    pointer += key.name;
    std::replace(pointer.begin(), pointer.end(), '.', '/');
    out[nlohmann::json::json_pointer(pointer)] =
        std::visit([](auto* field) { return nlohmann::json(*field); }, field_of(key, scenario));
  }
  return out;
}

std::string scenario_to_toml(const Scenario& scenario) {
  std::string out = "# ISAC-UAV scenario: every key of the MODEL.md table, SI units.\n";
  std::string_view section;
  for (const KeyInfo& key : key_table()) {
    const std::size_t dot = key.name.rfind('.');
    if (key.name.substr(0, dot) != section) {
      section = key.name.substr(0, dot);
      out += fmt::format("\n[{}]\n", section);
    }
    const std::string line =
        fmt::format("{} = {}", key.name.substr(dot + 1), format_value(field_of(key, scenario)));
    out += fmt::format("{:<32}# {}\n", line, key.description);
  }
  return out;
}

std::vector<std::string> scenario_keys() {
  std::vector<std::string> keys;
  for (const KeyInfo& key : key_table()) keys.emplace_back(key.name);
  return keys;
}

std::string scenario_value(const Scenario& scenario, std::string_view key) {
  return format_value(field_of(key_or_throw(key), scenario));
}

std::string scenario_key_help() {
  const Scenario defaults = default_scenario();
  std::string out = fmt::format("{:<30}{:<9}{:<14}{}\n", "key", "kind", "default", "meaning");
  for (const KeyInfo& key : key_table()) {
    const FieldRef ref = field_of(key, defaults);
    std::string line = fmt::format("{:<30}{:<9}{:<14}{}", key.name, kind_name(ref),
                                   format_value(ref), key.description);
    if (const std::string range = range_text(key); !range.empty()) line += ", range " + range;
    if (key.rule == Rule::choice) line += " (" + format_choices(key) + ")";
    if (key.rule == Rule::choice_list) line += " (comma-separated: " + format_choices(key) + ")";
    out += line + "\n";
  }
  return out;
}

}  // namespace isac
