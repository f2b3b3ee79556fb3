// The one key table (key_table.hpp, internal): every key of MODEL.md's table with its field, rule,
// range and description; and its records: which array a key belongs to, the field a KeyRef names
// in a scenario, and the fields a scenario uses.
#include "isac/problems/scenario/key_table.hpp"

#include <fmt/format.h>

#include "isac/problems/model/fleet.hpp"
#include "isac/problems/model/multi_uav_stage_nlp.hpp"
#include "isac/problems/model/objective_names.hpp"
#include "isac/problems/model/start_paths.hpp"
#include "isac/problems/scenario/key_names.hpp"
#include "isac/problems/scenario/scenario_io.hpp"

namespace isac::scenario_detail {

// A captureless accessor per key keeps the table a plain list; reads and writes share it.
#define ISAC_FIELD(member) +[](Scenario& s) -> FieldRef { return &s.member; }
#define ISAC_UAV(member) +[](UavParams& u) -> FieldRef { return &u.member; }
#define ISAC_ELEMENT(Record, member) +[](Record& e) -> FieldRef { return &e.member; }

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
      {"uav.altitude_m", ISAC_UAV(altitude_m), Rule::positive, 1e5, "flight altitude H, m"},
      {"uav.vmax_mps", ISAC_UAV(vmax_mps), Rule::positive, 1e4, "maximum speed Vmax, m/s"},
      {"uav.flight_s", ISAC_UAV(flight_s), Rule::positive, 1e5,
       "flight time Tf between waypoints, s"},
      {"uav.hover_s", ISAC_UAV(hover_s), Rule::positive, 1e5,
       "hover time Th at a hovering point, s"},
      {"uav.vstr_mps", ISAC_UAV(vstr_mps), Rule::positive, 1e4,
       "speed Vstr of the straight initial path, m/s (<= Vmax)"},
      {"uav.mu", ISAC_UAV(mu), Rule::at_least_one, kMaxDesignWaypoints,
       "every mu-th waypoint is a hovering point"},
      {"uav.base", ISAC_UAV(base), Rule::in_area, kNoMax, "charging base b [x, y], m"},
      {"uav.energy_j", ISAC_UAV(energy_j), Rule::positive, 1e9, "mission energy E_tot, J"},
      {"uav.energy_charging", ISAC_UAV(energy_charging), Rule::choice, kNoMax,
       "what a flown stage is charged: exact (its energy under the P(V) of the designs) or v2 "
       "(public code's accounting: the V^2 parasite term; designs keep the exact P(V), so the "
       "mission flies on after its true budget; the true energy is reported beside it)",
       names_of<EnergyCharging>()},
      {"uav.power.p0", ISAC_UAV(power.p0), Rule::positive, 1e6,
       "blade profile power in hover P0, W"},
      {"uav.power.pi", ISAC_UAV(power.pi), Rule::positive, 1e6, "induced power in hover PI, W"},
      {"uav.power.utip", ISAC_UAV(power.utip), Rule::positive, 1e6,
       "rotor blade tip speed Utip, m/s"},
      {"uav.power.v0", ISAC_UAV(power.v0), Rule::positive, 1e6,
       "mean rotor induced velocity in hover v0, m/s"},
      {"uav.power.d0", ISAC_UAV(power.d0), Rule::positive, 1e6, "fuselage drag ratio D0"},
      {"uav.power.rho", ISAC_UAV(power.rho), Rule::positive, 1e6, "air density rho, kg/m^3"},
      {"uav.power.s", ISAC_UAV(power.s), Rule::positive, 1e6,
       "rotor solidity s (dimensionless, clarification 1)"},
      {"uav.power.a", ISAC_UAV(power.a), Rule::positive, 1e6, "rotor disc area A, m^2"},
      {"uav.power.parasite_exponent", ISAC_UAV(power.parasite_exponent), Rule::two_or_three, 3,
       "speed exponent e of the parasite power 0.5 D0 rho s A V^e: 3 (eq. 29) or 2"},
      {"area.lx_m", ISAC_FIELD(area.lx_m), Rule::positive, 2e4, "area size Lx, m"},
      {"area.ly_m", ISAC_FIELD(area.ly_m), Rule::positive, 2e4, "area size Ly, m"},
      {"scene.user",
       ISAC_FIELD(scene.user),
       Rule::in_area,
       kNoMax,
       "communication user c [x, y], m",
       {},
       false,
       "user.position"},
      {"scene.target",
       ISAC_FIELD(scene.target),
       Rule::in_area,
       kNoMax,
       "true target t [x, y], m (evaluation only)",
       {},
       false,
       "target.position"},
      {"scene.target_guess",
       ISAC_FIELD(scene.target_guess),
       Rule::in_area,
       kNoMax,
       "initial target estimate [x, y], m (design)",
       {},
       false,
       "target.guess"},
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
       names_of<ObjectiveScaling>()},
      {"design.objective", ISAC_FIELD(design.objective), Rule::choice, kNoMax,
       "what a stage design optimises: the weighted objective, min CRB~ under a mean-rate "
       "floor, or max mean rate under a CRB~ cap (mission: the forecast final values with "
       "design.horizon = mission, the running whole-mission values with stage, where a stage "
       "out of reach is clipped)",
       names_of<DesignObjective>()},
      {"design.rate_floor_bps", ISAC_FIELD(design.rate_floor_bps), Rule::nonnegative, 1e13,
       "rate-floor: least mean rate Rbar, bit/s"},
      {"design.rate_floor_fraction", ISAC_FIELD(design.rate_floor_fraction), Rule::unit_interval, 1,
       "rate-floor: when > 0, each stage's floor is this fraction of its comm-only design's "
       "running mean rate (design.rate_floor_bps ignored); 0: the fixed floor"},
      {"design.crb_cap_m2", ISAC_FIELD(design.crb_cap_m2), Rule::positive, 1e12,
       "crb-cap: largest CRB~ at the design estimate, m^2"},
      {"design.crb_cap_factor", ISAC_FIELD(design.crb_cap_factor), Rule::nonnegative,
       kMaxCrbCapFactor,
       "crb-cap: when > 0 (then >= 1), each stage's cap is this factor times its sensing-only "
       "design's CRB~ (design.crb_cap_m2 ignored); 0: the fixed cap"},
      {"design.horizon", ISAC_FIELD(design.horizon), Rule::choice, kNoMax,
       "what a mission designs at each stage: the stage alone, or the stage with a forecast tail "
       "of every waypoint the energy left buys (only the stage is flown; floors and caps bind "
       "the forecast final mission values)",
       names_of<DesignHorizon>()},
      {"design.starts", ISAC_FIELD(design.starts), Rule::choice_list, kNoMax,
       "multistart: start families tried per stage design, comma-separated (the best is kept), "
       "or auto (the method's default: straight for sca and sca+direct; straight,user for direct, "
       "the user start alone for one UAV, weighted, paper scaling, eta < 1)",
       [] {
         std::vector<std::string_view> choices{"auto"};
         for (const std::string& f : start_families()) choices.emplace_back(f);
         return choices;
       }()},
      {"design.solver", ISAC_FIELD(design.solver), Rule::name, kNoMax,
       "NLP solver of the stage methods (isac solvers lists them)"},
      {"design.min_separation_m", ISAC_FIELD(design.min_separation_m), Rule::nonnegative, 1e5,
       "several UAVs: least distance between any two at every time slot, m (0: none; the "
       "bases too)"},
      {"design.target_objective", ISAC_FIELD(design.target_objective), Rule::choice, kNoMax,
       "several targets: minimise the sum of their CRB~ or the worst (largest) one",
       names_of<TargetObjective>()},
      {"design.robust", ISAC_FIELD(design.robust), Rule::nonnegative, 64,
       "robust design: this many points of the targets' posterior (2n: cubature points, n = 2, "
       "or 4 with an estimated velocity; else draws), their mean information or mean CRB~ "
       "(design.robust_criterion); 0: the point estimate"},
      {"design.robust_criterion", ISAC_FIELD(design.robust_criterion), Rule::choice, kNoMax,
       "robust design (design.robust > 0, targets whose velocity is known): minimise the CRB~ of "
       "the points' mean information, or the mean of their CRB~s (the expected CRB)",
       names_of<RobustCriterion>()},
      {"estimation.runs", ISAC_FIELD(estimation.runs), Rule::at_least_one, kMaxRuns,
       "Monte Carlo runs"},
      {"estimation.seed", ISAC_FIELD(estimation.seed), Rule::nonnegative, kNoMax, "RNG seed"},
      // The keys of array elements only; [[uav]] also takes every uav key above.
      {"uav.user", ISAC_ELEMENT(FleetUavParams, user), Rule::nonnegative, kMaxFleetElements - 1,
       "[[uav]]: the user this UAV serves, 0-based into the users"},
      {"user.position",
       ISAC_ELEMENT(UserParams, position),
       Rule::in_area,
       kNoMax,
       "[[user]]: position [x, y] at mission time 0, m",
       {},
       true},
      // 1e4 m/s, as uav.vmax_mps: a user's position over a mission (velocity times up to
      // 5000 waypoints of 1e5 s) stays finite; 1e308 made it inf.
      {"user.velocity_mps", ISAC_ELEMENT(UserParams, velocity_mps), Rule::finite, 1e4,
       "[[user]]: velocity [vx, vy], m/s: at position + velocity t, held in the area"},
      {"target.position",
       ISAC_ELEMENT(TargetParams, position),
       Rule::in_area,
       kNoMax,
       "[[target]]: true position [x, y], m (evaluation only)",
       {},
       true},
      {"target.guess",
       ISAC_ELEMENT(TargetParams, guess),
       Rule::in_area,
       kNoMax,
       "[[target]]: initial estimate [x, y], m (design)",
       {},
       true},
      // A moving target (issue 22): 1e4 m/s as user.velocity_mps (positions stay finite).
      {"target.velocity_mps", ISAC_ELEMENT(TargetParams, velocity_mps), Rule::finite, 1e4,
       "[[target]]: true velocity [vx, vy], m/s: at position + velocity t (evaluation only)"},
      {"target.guess_velocity_mps", ISAC_ELEMENT(TargetParams, guess_velocity_mps), Rule::finite,
       1e4, "[[target]]: the prior's mean velocity [vx, vy], m/s (design and tracking)"},
      {"target.prior_position_std_m", ISAC_ELEMENT(TargetParams, prior_position_std_m),
       Rule::nonnegative, 1e7,
       "[[target]]: prior standard deviation of the position per axis about the guess, m "
       "(0: no prior, flat over the area)"},
      {"target.prior_velocity_std_mps", ISAC_ELEMENT(TargetParams, prior_velocity_std_mps),
       Rule::nonnegative, 1e4,
       "[[target]]: prior standard deviation of the velocity per axis, m/s (0: the velocity is "
       "known to be guess_velocity_mps and not estimated)"},
      // 100 m/s^2 (10 g) is far beyond a ground target; the tracker's state stays finite.
      {"target.accel_noise_mps2", ISAC_ELEMENT(TargetParams, accel_noise_mps2), Rule::nonnegative,
       100.0,
       "[[target]]: process noise, the standard deviation of a white acceleration per axis over "
       "1 s, m/s^2: the velocity is a random walk (0: the constant velocity exactly)"},
  };
  return table;
}

#undef ISAC_FIELD
#undef ISAC_UAV
#undef ISAC_ELEMENT

Array array_of(const KeyInfo& key) {
  return std::visit(
      Overloaded{[](ScenarioAccess) { return Array::none; }, [](UavAccess) { return Array::uav; },
                 [](FleetUavAccess) { return Array::uav; }, [](UserAccess) { return Array::user; },
                 [](TargetAccess) { return Array::target; }},
      key.field);
}

bool section_key(const KeyInfo& key) {
  return std::holds_alternative<ScenarioAccess>(key.field) ||
         std::holds_alternative<UavAccess>(key.field);
}

bool element_key(const KeyInfo& key, Array a) { return a != Array::none && array_of(key) == a; }

std::string_view array_name(Array a) {
  switch (a) {
    case Array::uav:
      return "uav";
    case Array::user:
      return "user";
    case Array::target:
      return "target";
    case Array::none:
      break;
  }
  return "";
}

std::optional<Array> array_named(std::string_view name) {
  for (const Array a : kArrays)
    if (array_name(a) == name) return a;
  return std::nullopt;
}

std::size_t array_size(const Scenario& s, Array a) {
  switch (a) {
    case Array::uav:
      return s.fleet.uavs.size();
    case Array::user:
      return s.fleet.users.size();
    case Array::target:
      return s.fleet.targets.size();
    case Array::none:
      break;
  }
  return 0;
}

std::string_view element_tail(const KeyInfo& key) {
  return key.name.substr(key.name.find('.') + 1);
}

std::string KeyRef::name() const {
  if (!element) return std::string(key->name);
  return fmt::format("{}[{}].{}", array_name(array_of(*key)), *element, element_tail(*key));
}

FieldRef field_of(const KeyRef& ref, Scenario& s) {
  // The element exists: every KeyRef is made for an index inside its array.
  const std::size_t i = ref.element.value_or(0);
  return std::visit(
      Overloaded{[&](ScenarioAccess f) { return f(s); },
                 [&](UavAccess f) { return ref.element ? f(s.fleet.uavs.at(i)) : f(s.uav); },
                 [&](FleetUavAccess f) { return f(s.fleet.uavs.at(i)); },
                 [&](UserAccess f) { return f(s.fleet.users.at(i)); },
                 [&](TargetAccess f) { return f(s.fleet.targets.at(i)); }},
      ref.key->field);
}

FieldRef field_of(const KeyRef& ref, const Scenario& s) {
  return field_of(ref, const_cast<Scenario&>(s));
}

FieldRef default_field(const KeyInfo& key) {
  static Scenario scenario = default_scenario();
  static FleetUavParams uav;
  static UserParams user;
  static TargetParams target;
  return std::visit(
      Overloaded{[](ScenarioAccess f) { return f(scenario); }, [](UavAccess f) { return f(uav); },
                 [](FleetUavAccess f) { return f(uav); }, [](UserAccess f) { return f(user); },
                 [](TargetAccess f) { return f(target); }},
      key.field);
}

bool replaced(const KeyInfo& key, const Scenario& s) {
  if (key.replaced_by.empty()) return false;
  const KeyInfo* by = find_key(key.replaced_by);
  return by != nullptr && array_size(s, array_of(*by)) > 0;
}

bool in_use(const KeyInfo& key, const Scenario& s) {
  if (!section_key(key)) return false;
  if (std::holds_alternative<UavAccess>(key.field) && !s.fleet.uavs.empty()) return false;
  return !replaced(key, s);
}

std::vector<KeyRef> section_fields(const Scenario& s) {
  std::vector<KeyRef> out;
  for (const KeyInfo& key : key_table())
    if (in_use(key, s)) out.push_back({&key, std::nullopt});
  return out;
}

std::vector<KeyRef> element_fields(Array a, std::size_t i) {
  std::vector<KeyRef> out;
  for (const KeyInfo& key : key_table())
    if (element_key(key, a)) out.push_back({&key, i});
  return out;
}

std::vector<KeyRef> fields_in_use(const Scenario& s) {
  std::vector<KeyRef> out = section_fields(s);
  for (const Array a : kArrays)
    for (std::size_t i = 0; i < array_size(s, a); ++i) {
      const std::vector<KeyRef> element = element_fields(a, i);
      out.insert(out.end(), element.begin(), element.end());
    }
  return out;
}

std::string count_text(const Scenario& s, Array a) {
  const std::size_t n = array_size(s, a);
  const std::string_view an = array_name(a);
  if (n == 0) {
    const std::string_view single = a == Array::uav    ? "the [uav] section"
                                    : a == Array::user ? "scene.user"
                                                       : "scene.target with scene.target_guess";
    return fmt::format("this scenario has no [[{}]] elements (its one {} is {})", an, an, single);
  }
  if (n == 1) return fmt::format("this scenario has 1 [[{}]] element, {}[0]", an, an);
  return fmt::format("this scenario has {} [[{}]] elements, {}[0] to {}[{}]", n, an, an, an, n - 1);
}

}  // namespace isac::scenario_detail
