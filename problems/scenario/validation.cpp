// Validation of a scenario (validate_scenario; scenario_io.hpp): every key in use by its rule and
// range, then the derived quantities (linear units, SNR), the checks across keys (n_stage >= mu,
// vstr <= vmax), the energy budgets, and a fleet's common time slots, user indices, design
// options and base separation.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "isac/problems/model/fleet.hpp"
#include "isac/problems/model/moving_target.hpp"
#include "isac/problems/model/propulsion.hpp"
#include "isac/problems/scenario/key_names.hpp"
#include "isac/problems/scenario/key_table.hpp"
#include "isac/problems/scenario/scenario_io.hpp"
#include "isac/problems/scenario/value_text.hpp"
#include "isac/support/printable.hpp"

namespace isac {

using namespace scenario_detail;  // this folder's internal headers (key_table.hpp, ...)

namespace {

[[noreturn]] void invalid(const KeyRef& ref, const Scenario& s, std::string_view what) {
  // A string is shown as typed (escaped and cut by printable), the rest as in a dump.
  const FieldRef field = field_of(ref, s);
  const std::string* const* text = std::get_if<std::string*>(&field);
  const std::string value = text != nullptr ? "\"" + printable(**text) + "\"" : format_value(field);
  throw ScenarioError(fmt::format("{} = {} {}", ref.name(), value, what));
}

KeyRef section_ref(std::string_view name) { return {&key_or_throw(name), std::nullopt}; }

void check_number(const KeyRef& ref, double x, const Scenario& s) {
  const KeyInfo& key = *ref.key;
  if (!std::isfinite(x)) invalid(ref, s, "must be a finite number");
  if (key.rule == Rule::positive && !(x > 0)) invalid(ref, s, "must be > 0");
  if (key.rule == Rule::nonnegative && !(x >= 0)) invalid(ref, s, "must be >= 0");
  if (key.rule == Rule::unit_interval && !(x >= 0 && x <= 1)) invalid(ref, s, "must lie in [0, 1]");
  if (x > key.max) invalid(ref, s, fmt::format("must be <= {:g}", key.max));
}

void check_int(const KeyRef& ref, int n, const Scenario& s) {
  const KeyInfo& key = *ref.key;
  if (key.rule == Rule::at_least_one && n < 1) invalid(ref, s, "must be >= 1");
  if (key.rule == Rule::two_or_three && (n < 2 || n > 3)) invalid(ref, s, "must be 2 or 3");
  if (key.rule == Rule::nonnegative && n < 0) invalid(ref, s, "must be >= 0");
  if (n > key.max) invalid(ref, s, fmt::format("must be <= {:g}", key.max));
}

void check_point(const KeyRef& ref, const Vec2& p, const Scenario& s) {
  if (!std::isfinite(p[0]) || !std::isfinite(p[1])) invalid(ref, s, "must be finite");
  const double max = ref.key->max;
  if (std::abs(p[0]) > max || std::abs(p[1]) > max)
    invalid(ref, s, fmt::format("must have both components in [-{:g}, {:g}]", max, max));
  const double lx = s.area.lx_m;
  const double ly = s.area.ly_m;
  if (ref.key->rule == Rule::in_area && !(p[0] >= 0 && p[0] <= lx && p[1] >= 0 && p[1] <= ly))
    invalid(ref, s,
            fmt::format("lies outside the area [0, {}] x [0, {}] (area.lx_m x area.ly_m)", lx, ly));
}

void check_choice(const KeyRef& ref, const std::string& text, const Scenario& s) {
  const KeyInfo& key = *ref.key;
  const auto allowed = [&](std::string_view item) {
    return std::find(key.choices.begin(), key.choices.end(), item) != key.choices.end();
  };
  if (key.rule == Rule::choice && !allowed(text))
    invalid(ref, s, "is not allowed; use one of " + format_choices(key));
  if (key.rule == Rule::name) {
    const bool well_formed =
        !text.empty() && text.size() <= 64 && std::all_of(text.begin(), text.end(), [](char c) {
          return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-' || c == '+' ||
                 c == '_';
        });
    if (!well_formed) invalid(ref, s, "is not a name: use 1 to 64 of a-z, 0-9, '-', '+' and '_'");
  }
  if (key.rule != Rule::choice_list) return;
  const std::vector<std::string> items = split_list(text);
  if (items.empty()) invalid(ref, s, "is empty; give one or more of " + format_choices(key));
  if (items.size() > 1 && std::find(items.begin(), items.end(), "auto") != items.end())
    invalid(ref, s, "mixes \"auto\" with start families; give either \"auto\" or a list");
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (!allowed(items[i]))
      invalid(ref, s,
              fmt::format("has '{}', which is not allowed; use a comma-separated list of {}",
                          printable(items[i]), format_choices(key)));
    if (std::find(items.begin(), items.begin() + static_cast<std::ptrdiff_t>(i), items[i]) !=
        items.begin() + static_cast<std::ptrdiff_t>(i))
      invalid(ref, s, fmt::format("names '{}' twice", printable(items[i])));
  }
}

void check_key(const KeyRef& ref, const Scenario& s) {
  std::visit(Overloaded{[&](double* x) { check_number(ref, *x, s); },
                        [&](int* n) { check_int(ref, *n, s); },
                        [](std::uint64_t*) {},  // a seed: every value its type holds is allowed
                        [&](Vec2* p) { check_point(ref, *p, s); },
                        [&](std::string* t) { check_choice(ref, *t, s); },
                        [](const ChoiceRef&) {}},  // an enum holds one of its names by construction
             field_of(ref, s));
}

// The arrays' lengths first: every later check is at most quadratic in them.
void check_array_sizes(const Scenario& s) {
  for (const Array a : kArrays)
    if (array_size(s, a) > static_cast<std::size_t>(kMaxFleetElements))
      throw ScenarioError(fmt::format("{}: {} [[{}]] elements, more than the {} allowed",
                                      array_name(a), array_size(s, a), array_name(a),
                                      kMaxFleetElements));
}

// dB values that are finite can still under/overflow in linear units, which would turn the
// SNR or gamma into 0 or inf.
void check_linear(std::string_view key_name, double linear, const Scenario& s) {
  if (std::isfinite(linear) && linear > 0) return;
  invalid(section_ref(key_name), s, fmt::format("gives {} in linear units", linear));
}

// One UAV of the scenario: the [uav] section, or element k of [[uav]].
struct UavRef {
  const UavParams* params = nullptr;
  std::optional<std::size_t> element;

  KeyRef key(std::string_view uav_key) const { return {&key_or_throw(uav_key), element}; }
  // The keys' prefix in messages: "uav" or "uav[1]".
  std::string prefix() const { return element ? fmt::format("uav[{}]", *element) : "uav"; }
};

std::vector<UavRef> uavs_of(const Scenario& s) {
  if (s.fleet.uavs.empty()) return {UavRef{&s.uav, std::nullopt}};
  std::vector<UavRef> out;
  for (std::size_t i = 0; i < s.fleet.uavs.size(); ++i) out.push_back({&s.fleet.uavs[i], i});
  return out;
}

// How far a key's value is from its default, in decades of the linear quantity it enters a
// product as (a dB key: tenths of its dB; an int: its difference). The key farthest from its
// default is the one a derived-quantity error leads with: bandwidth 1e-300 next to default
// powers is the bandwidth's fault, channel.a = 1e-300 the range-noise constant's.
double decades_from_default(const KeyRef& ref, const Scenario& s) {
  const FieldRef given = field_of(ref, s);
  const FieldRef fallback = default_field(*ref.key);
  const Scenario defaults = default_scenario();
  const FieldRef base = ref.element ? fallback : field_of(KeyRef{ref.key, std::nullopt}, defaults);
  const double* x = std::get_if<double*>(&given) ? *std::get_if<double*>(&given) : nullptr;
  const double* x0 = std::get_if<double*>(&base) ? *std::get_if<double*>(&base) : nullptr;
  if (const int* const* n = std::get_if<int*>(&given); n != nullptr) {
    const int* const* n0 = std::get_if<int*>(&base);
    return n0 != nullptr ? std::abs(**n - **n0) : 0.0;
  }
  if (x == nullptr || x0 == nullptr) return 0.0;
  const std::string_view name = ref.key->name;
  if (name.ends_with("_db") || name.ends_with("_dbm") || name.ends_with("_dbm_per_hz"))
    return std::abs(*x - *x0) / 10.0;
  if (*x > 0 && *x0 > 0) return std::abs(std::log10(*x / *x0));
  return 0.0;
}

// A quantity derived from several keys out of its range: the error leads with the key farthest
// from its default and names every key of the product with its value.
[[noreturn]] void invalid_product(const Scenario& s, const std::vector<KeyRef>& keys,
                                  std::string_view what, double value, std::string_view allowed) {
  std::size_t lead = 0;
  std::string all;
  for (std::size_t i = 0; i < keys.size(); ++i) {
    if (decades_from_default(keys[i], s) > decades_from_default(keys[lead], s)) lead = i;
    all +=
        fmt::format("{}{} = {}", i ? ", " : "", keys[i].name(), format_value(field_of(keys[i], s)));
  }
  invalid(keys[lead], s,
          fmt::format("makes {} = {:.6g}, {} (it is the product of {}); change {} or another of "
                      "these keys",
                      what, value, allowed, all, keys[lead].name()));
}

std::vector<KeyRef> refs(std::initializer_list<std::string_view> names) {
  std::vector<KeyRef> out;
  for (const std::string_view n : names) out.push_back(section_ref(n));
  return out;
}

// The channel's derived quantities, each a product of several keys: every key alone is in its
// range, and still the product can overflow, underflow or leave the range in which the model's
// arithmetic (squares of SNRs, FIM entries ~ 1/sigma^4) stays finite. Measured before these
// checks: channel.processing_gain = 1e-300 ended in the estimator with a range of -1e149 m,
// channel.n0_dbm_per_hz = -3000 in Ipopt's Invalid_Number_Detected.
constexpr double kMaxDerivedMagnitude = 1e100;  // and 1 / it: the defaults are within 1e13

void check_derived(const Scenario& s) {
  check_linear("channel.alpha0_db", s.alpha0(), s);
  check_linear("channel.beta0_db", s.beta0(), s);
  check_linear("channel.power_dbm", s.tx_power_w(), s);
  check_linear("channel.n0_dbm_per_hz", s.noise_power_w(), s);
  const std::string allowed = fmt::format("which must lie in [{:g}, {:g}]",
                                          1.0 / kMaxDerivedMagnitude, kMaxDerivedMagnitude);
  const auto in_range = [](double v) {
    return std::isfinite(v) && v >= 1.0 / kMaxDerivedMagnitude && v <= kMaxDerivedMagnitude;
  };
  const std::vector<KeyRef> comm = refs(
      {"channel.power_dbm", "channel.alpha0_db", "channel.n0_dbm_per_hz", "channel.bandwidth_hz"});
  const std::vector<KeyRef> sensing =
      refs({"channel.power_dbm", "channel.processing_gain", "channel.beta0_db", "channel.a",
            "channel.n0_dbm_per_hz", "channel.bandwidth_hz"});
  if (!in_range(s.comm_snr_at_1m()))
    invalid_product(s, comm, "the comm SNR at 1 m P alpha0 / (N0 B)", s.comm_snr_at_1m(), allowed);
  if (!in_range(s.sensing_gamma()))
    invalid_product(s, sensing, "the sensing gain P Gp beta0 / (a N0 B)", s.sensing_gamma(),
                    allowed);
  if (!in_range(s.range_noise_coeff()))
    invalid_product(s, sensing, "the range-noise coefficient a N0 B / (P Gp beta0)",
                    s.range_noise_coeff(), allowed);
  // A range measurement must be far more than noise: its standard deviation sqrt(coeff) d^2
  // at the farthest slant range of the area (the diagonal at the highest UAV) at most a tenth
  // of that range, so that a negative measured range (which the estimator refuses) has
  // probability below 1e-23. The defaults give 1/600 of it.
  double h = s.uav.altitude_m;
  for (const FleetUavParams& u : s.fleet.uavs) h = std::max(h, u.altitude_m);
  const double d_max = std::sqrt(s.area.lx_m * s.area.lx_m + s.area.ly_m * s.area.ly_m + h * h);
  const double sigma = std::sqrt(s.range_noise_coeff()) * d_max * d_max;
  if (!(sigma <= 0.1 * d_max)) {
    std::vector<KeyRef> keys = sensing;
    for (const std::string_view k : {"area.lx_m", "area.ly_m"}) keys.push_back(section_ref(k));
    if (s.fleet.uavs.empty()) keys.push_back(section_ref("uav.altitude_m"));
    invalid_product(s, keys,
                    fmt::format("the range-noise standard deviation sqrt(a N0 B / (P Gp beta0)) "
                                "d^2 at the farthest slant range d = {:.6g} m",
                                d_max),
                    sigma, fmt::format("which must be at most a tenth of d, {:.6g} m", d_max / 10));
  }
}

// The propulsion model's least power (flying, at its best speed up to vmax, and hovering) is
// a product of the power keys: each in range, 1/utip^2 or 1/v0^2 of a tiny utip or v0 is inf.
void check_least_power(const Scenario& s, const UavRef& u) {
  const UavParams& uav = *u.params;
  const double p_fly = min_propulsion_power_w(uav.power, uav.vmax_mps);
  const double p_hover = propulsion_power_w(uav.power, 0.0);
  std::vector<KeyRef> keys;
  for (const std::string_view k :
       {"uav.power.p0", "uav.power.pi", "uav.power.utip", "uav.power.v0", "uav.power.d0",
        "uav.power.rho", "uav.power.s", "uav.power.a", "uav.vmax_mps"})
    keys.push_back(u.key(k));
  const std::string allowed = fmt::format("which must lie in (0, {:g}] W", kMaxDerivedMagnitude);
  const auto in_range = [](double v) {
    return std::isfinite(v) && v > 0 && v <= kMaxDerivedMagnitude;
  };
  if (!in_range(p_fly))
    invalid_product(s, keys, "the least flying power min_V P(V)", p_fly, allowed);
  if (!in_range(p_hover)) invalid_product(s, keys, "the hovering power P(0)", p_hover, allowed);
}

void check_cross_keys(const Scenario& s, const UavRef& u) {
  const std::string p = u.prefix();
  if (s.design.n_stage < u.params->mu)
    invalid(section_ref("design.n_stage"), s,
            fmt::format("must be >= {}.mu = {} (a stage needs a hovering point): raise "
                        "design.n_stage or lower {}.mu",
                        p, u.params->mu, p));
  // The model reads H only as H^2 (slant ranges, rates; the fused MLE refuses H^2 = 0): below
  // 1e-150 m the square would underflow towards 0, a UAV on the ground.
  constexpr double kMinAltitudeM = 1e-150;
  if (!(u.params->altitude_m >= kMinAltitudeM))
    invalid(u.key("uav.altitude_m"), s,
            fmt::format("must be >= {:g} (H^2 would underflow)", kMinAltitudeM));
  if (u.params->vstr_mps > u.params->vmax_mps)
    invalid(u.key("uav.vstr_mps"), s,
            fmt::format("must be <= {}.vmax_mps = {}: lower {}.vstr_mps or raise {}.vmax_mps", p,
                        u.params->vmax_mps, p, p));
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
void check_three_hover_energy(const Scenario& s, const UavRef& u) {
  const UavParams& uav = *u.params;
  const std::string p = u.prefix();
  double v_best = 0;
  const double p_fly = min_propulsion_power_w(uav.power, uav.vmax_mps, &v_best);
  const double p_hover = propulsion_power_w(uav.power, 0.0);
  const double n_fly = 3.0 * uav.mu;
  const double needed = uav.flight_s * n_fly * p_fly + uav.hover_s * 3.0 * p_hover;
  if (!std::isfinite(needed)) {
    std::vector<KeyRef> keys;
    for (const std::string_view k : {"uav.flight_s", "uav.hover_s", "uav.mu", "uav.power.p0",
                                     "uav.power.pi", "uav.power.utip", "uav.power.v0"})
      keys.push_back(u.key(k));
    invalid_product(s, keys, "the least energy of 3 hovering points", needed,
                    "which must be finite");
  }
  if (uav.energy_j >= needed) return;
  invalid(u.key("uav.energy_j"), s,
          fmt::format("cannot buy 3 hovering points: that needs at least {} J ({} waypoints "
                      "at the least power {} W at {:.4g} m/s for {} s each, plus 3 hovers "
                      "of {} s at P(0) = {} W); raise {p}.energy_j, or lower {p}.mu, "
                      "{p}.flight_s, {p}.hover_s or the power constants {p}.power.*",
                      readable(needed, 1), n_fly, readable(p_fly, 2), v_best, uav.flight_s,
                      uav.hover_s, readable(p_hover, 1), fmt::arg("p", p)));
}

// The mission budget: no approach flies more waypoints than the energy buys at the least power
// (every waypoint costs at least Tf P_min), so E_tot below the least energy of
// kMaxMissionWaypoints + 1 waypoints bounds every mission's length, time and memory. Each UAV
// of a fleet flies its own mission of at most that many.
// With uav.energy_charging = v2 a waypoint is charged with the V^2 parasite term, whose least
// power is lower, so the same E_tot buys more waypoints: the bound takes the charged power.
void check_waypoint_budget(const Scenario& s, const UavRef& u) {
  UavParams charged = *u.params;
  charged.power = charged_propulsion(charged.power, charged.energy_charging);
  const double too_many = std::min(least_stage_energy_j(*u.params, kMaxMissionWaypoints + 1),
                                   least_stage_energy_j(charged, kMaxMissionWaypoints + 1));
  if (u.params->energy_j < too_many) return;
  invalid(u.key("uav.energy_j"), s,
          fmt::format("buys more than {} waypoints (the mission budget; {} waypoints need only "
                      "{:.1f} J at the least power{}): must be < {:.1f} J with these {} keys",
                      kMaxMissionWaypoints, kMaxMissionWaypoints + 1, too_many,
                      charged.energy_charging == EnergyCharging::v2
                          ? ", charged with the V^2 term (uav.energy_charging = v2)"
                          : "",
                      too_many, u.prefix()));
}

// The UAVs fly in common time slots (problems/model/fleet.hpp): waypoint n of every UAV at one
// time.
void check_time_slots(const Scenario& s) {
  const std::vector<UavRef> uavs = uavs_of(s);
  for (std::size_t u = 1; u < uavs.size(); ++u)
    for (const std::string_view name : {"uav.flight_s", "uav.hover_s", "uav.mu"}) {
      const std::string first = format_value(field_of(uavs[0].key(name), s));
      if (format_value(field_of(uavs[u].key(name), s)) != first)
        invalid(uavs[u].key(name), s,
                fmt::format("must equal uav[0].{} = {}: the UAVs fly in common time slots "
                            "(waypoint n of every UAV at the same time)",
                            name.substr(4), first));
    }
}

void check_user_indices(const Scenario& s) {
  const std::size_t users = std::max<std::size_t>(1, s.fleet.users.size());
  for (std::size_t i = 0; i < s.fleet.uavs.size(); ++i) {
    if (static_cast<std::size_t>(s.fleet.uavs[i].user) < users) continue;  // >= 0: its rule
    invalid({&key_or_throw("uav.user"), i}, s,
            fmt::format("names no user: {}; the users are 0-based",
                        s.fleet.users.empty() ? "this scenario has one user, scene.user (user 0)"
                                              : count_text(s, Array::user)));
  }
}

// The UAVs are at their bases at mission time 0, the first slot the separation holds at.
void check_base_separation(const Scenario& s) {
  const double d_min = s.design.min_separation_m;
  const std::vector<UavRef> uavs = uavs_of(s);
  for (std::size_t b = 1; b < uavs.size(); ++b)
    for (std::size_t a = 0; a < b; ++a) {
      const Vec2& pa = uavs[a].params->base;
      const Vec2& pb = uavs[b].params->base;
      const double d = std::hypot(pa[0] - pb[0], pa[1] - pb[1]);
      if (d >= d_min) continue;
      invalid(uavs[b].key("uav.base"), s,
              fmt::format("is {:.6g} m from uav[{}].base = {}, less than design.min_separation_m "
                          "= {}: the UAVs start at their bases, so the bases must be that far "
                          "apart",
                          d, a, format_point(pa), d_min));
    }
}

// A prior's standard deviation is 0 (none, or a known velocity) or at least 1e-6 (m, m/s): its
// information 1 / std^2 must stay finite, and far smaller stds only stand for "known".
void check_prior_stds(const Scenario& s) {
  constexpr double kLeast = 1e-6;
  for (std::size_t i = 0; i < s.fleet.targets.size(); ++i) {
    const TargetParams& t = s.fleet.targets[i];
    for (const auto& [name, std] :
         {std::pair{"target.prior_position_std_m", t.prior_position_std_m},
          std::pair{"target.prior_velocity_std_mps", t.prior_velocity_std_mps}}) {
      if (std == 0.0 || std >= kLeast) continue;
      invalid({&key_or_throw(name), i}, s,
              "must be 0 (none; for the velocity: known) or at least 1e-6: its information "
              "1 / std^2 must stay finite");
    }
  }
}

}  // namespace

void validate_scenario(const Scenario& scenario) {
  check_array_sizes(scenario);
  // Points are checked after the area sizes they are compared with.
  const std::vector<KeyRef> fields = fields_in_use(scenario);
  for (const KeyRef& ref : fields)
    if (ref.key->rule != Rule::in_area) check_key(ref, scenario);
  for (const KeyRef& ref : fields)
    if (ref.key->rule == Rule::in_area) check_key(ref, scenario);
  check_derived(scenario);
  const std::vector<UavRef> uavs = uavs_of(scenario);
  for (const UavRef& u : uavs) check_cross_keys(scenario, u);
  check_time_slots(scenario);
  check_user_indices(scenario);
  for (const UavRef& u : uavs) {
    check_least_power(scenario, u);
    check_three_hover_energy(scenario, u);
    check_waypoint_budget(scenario, u);
  }
  check_base_separation(scenario);
  check_prior_stds(scenario);
  // A factor below 1 would cap the CRB~ below the least one found: no stage could meet it.
  const double factor = scenario.design.crb_cap_factor;
  if (factor > 0.0 && factor < 1.0)
    invalid(section_ref("design.crb_cap_factor"), scenario,
            "must be 0 (the fixed cap, design.crb_cap_m2) or >= 1 (a factor of the sensing-only "
            "design's CRB~)");
  // A relative bound belongs to its objective: with another one it would be ignored silently.
  const auto relative_needs = [&](std::string_view key, double value, DesignObjective objective) {
    if (value == 0.0 || scenario.design.objective == objective) return;
    invalid(section_ref(key), scenario,
            fmt::format("applies only with design.objective = \"{}\" (here \"{}\"): set it to 0 "
                        "or choose that objective",
                        name_of(objective), name_of(scenario.design.objective)));
  };
  relative_needs("design.rate_floor_fraction", scenario.design.rate_floor_fraction,
                 DesignObjective::rate_floor);
  relative_needs("design.crb_cap_factor", factor, DesignObjective::crb_cap);
  // The expected CRB is built for position-only CRB~s: a target whose velocity is estimated
  // (a posterior CRB of its state) keeps the mean information.
  if (scenario.design.robust_criterion == RobustCriterion::expected_crb) {
    if (scenario.design.robust == 0)
      invalid(section_ref("design.robust_criterion"), scenario,
              "applies only to a robust design: set design.robust > 0 (the points it averages)");
    for (std::size_t i = 0; i < scenario.fleet.targets.size(); ++i) {
      if (prior_of(scenario.fleet.targets[i]).estimates_velocity())
        invalid(section_ref("design.robust_criterion"), scenario,
                fmt::format("is built for targets whose velocity is known; target[{}] has "
                            "prior_velocity_std_mps > 0 (its velocity is estimated): use "
                            "\"mean-information\" there",
                            i));
    }
  }
}

}  // namespace isac
