// INTERNAL header of problems/scenario/: not public API (the contract is scenario_io.hpp; nothing
// outside this folder includes this file). The one key table and the plumbing on it: the kinds of
// field a key names (FieldRef), where the field lives (Access), the rule validate_scenario applies
// to it (Rule), the table (key_table), and the records: which array a key belongs to and the field
// one key names in one scenario (KeyRef, field_of). Defined in key_table.cpp.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "isac/problems/scenario/scenario.hpp"
#include "isac/support/named_enum.hpp"

namespace isac::scenario_detail {

// A field that holds one of an enum's names (support/named_enum.hpp), with the enum's table
// behind captureless functions so that a FieldRef stays a plain value for every enum.
struct ChoiceRef {
  template <NamedEnum E>
  ChoiceRef(E* f)  // NOLINT(google-explicit-constructor): a FieldRef alternative like E* itself
      : field(f),
        get([](const void* p) { return name_of(*static_cast<const E*>(p)); }),
        set([](void* p, std::string_view name) {
          const std::optional<E> value = enum_named<E>(name);
          if (value) *static_cast<E*>(p) = *value;
          return value.has_value();
        }) {}

  void* field;
  std::string_view (*get)(const void* field);       // the field's name
  bool (*set)(void* field, std::string_view name);  // false: not one of the names
};

// A pointer to the field a key names; the variant's alternative is the key's kind
// (number, integer, seed (an unsigned 64-bit integer), point, string, or one of an enum's names).
using FieldRef = std::variant<double*, int*, std::uint64_t*, Vec2*, std::string*, ChoiceRef>;

// Where a key's field lives, as a captureless accessor of its record. A scenario key is a field
// of the Scenario; a uav key a field of one UAV, read from [uav] or from each [[uav]] element
// under the same name; the others exist in array elements only ([[uav]]'s user, [[user]],
// [[target]]).
using ScenarioAccess = FieldRef (*)(Scenario&);
using UavAccess = FieldRef (*)(UavParams&);
using FleetUavAccess = FieldRef (*)(FleetUavParams&);
using UserAccess = FieldRef (*)(UserParams&);
using TargetAccess = FieldRef (*)(TargetParams&);
using Access = std::variant<ScenarioAccess, UavAccess, FleetUavAccess, UserAccess, TargetAccess>;

// The arrays of tables (scenario.hpp FleetParams); `none`: a key outside them.
enum class Array { none, uav, user, target };
constexpr std::array<Array, 3> kArrays = {Array::uav, Array::user, Array::target};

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
  choice_list,  // a comma-separated list of distinct choices, at least one
  // A name whose list lives in a layer above the scenarios (design.solver: the solver catalog
  // of solvers/solver_catalog.hpp, which check_design_solver applies): here only its form.
  name
};

constexpr double kNoMax = std::numeric_limits<double>::infinity();

struct KeyInfo {
  std::string_view name;  // "section.key"; an element key "array.key" ("user.position")
  Access field;
  Rule rule;
  // Upper limit of a number or integer key (kNoMax: none); with the rule's lower limit it is the
  // key's documented range (docs/CLI.md "Ranges and budgets"). The limits keep every derived
  // quantity finite; the run's time and memory are bounded by the waypoint budgets
  // (kMaxMissionWaypoints, kMaxDesignWaypoints), checked in validate_scenario.
  double max;
  std::string_view description;
  // Allowed values of a Rule::choice string; a ChoiceRef key's are its enum's (names_of<E>()).
  std::vector<std::string_view> choices = {};
  // An element key every element must give (a user's position); the others default.
  bool required = false;
  // A single-UAV key that an array replaces, named by the element key that takes its place
  // ("user.position" for scene.user): when that array has elements the key is not used, and
  // giving it is an error (docs/CLI.md "Several UAVs").
  std::string_view replaced_by = {};
};

// The one key table (MODEL.md "Scenario keys"), in the order of that table.
const std::vector<KeyInfo>& key_table();

// A visitor of one lambda per alternative, for std::visit on FieldRef and Access.
template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};
template <class... F>
Overloaded(F...) -> Overloaded<F...>;

// ---------------------------------------------------------------------------------------------
// Records: which array a key belongs to, and the field one key names in one scenario.

Array array_of(const KeyInfo& key);

// A key of the scenario's sections, [uav] included; the others are element keys only.
bool section_key(const KeyInfo& key);

// A key of the elements of array `a`: every uav key for [[uav]].
bool element_key(const KeyInfo& key, Array a);

std::string_view array_name(Array a);

std::optional<Array> array_named(std::string_view name);

std::size_t array_size(const Scenario& s, Array a);

// An element key's name inside its element: "power.p0" for uav.power.p0.
std::string_view element_tail(const KeyInfo& key);

// One field of one scenario: a key, and for a field of an array element its index (0-based).
// A uav key without an element is the [uav] section's.
struct KeyRef {
  const KeyInfo* key = nullptr;
  std::optional<std::size_t> element;

  // "uav[1].energy_j", or the key's own name outside the arrays.
  std::string name() const;
};

FieldRef field_of(const KeyRef& ref, Scenario& s);

// Reads share the writers' accessor; nothing is written through the pointer it returns.
FieldRef field_of(const KeyRef& ref, const Scenario& s);

// The key's field in a default record: its kind, and the default an element that does not give
// the key gets.
FieldRef default_field(const KeyInfo& key);

// Whether a section key is used by the scenario: [uav] is not when [[uav]] has elements, nor a
// single-UAV key that an array with elements replaces.
bool replaced(const KeyInfo& key, const Scenario& s);
bool in_use(const KeyInfo& key, const Scenario& s);

// The fields the scenario uses outside the arrays, in table order.
std::vector<KeyRef> section_fields(const Scenario& s);

// The fields of element i of array a, in table order.
std::vector<KeyRef> element_fields(Array a, std::size_t i);

// Every field the scenario uses: the sections', then every element's.
std::vector<KeyRef> fields_in_use(const Scenario& s);

// "this scenario has 2 [[uav]] elements, uav[0] to uav[1]", or what stands for an empty array.
std::string count_text(const Scenario& s, Array a);

}  // namespace isac::scenario_detail
