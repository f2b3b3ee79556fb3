// INTERNAL header of problems/scenario/: not public API (the contract is scenario_io.hpp; nothing
// outside this folder includes this file). A parsed TOML value and a key's field: the value's text
// in messages, and its assignment to the field as the key's kind. The TOML reader and the --set
// overrides (a value parsed as a one-key TOML document) share them. Defined in toml_value.cpp.
#pragma once

#include <toml++/toml.h>

#include <string>

#include "isac/problems/scenario/key_table.hpp"

namespace isac::scenario_detail {

// A TOML value as the user wrote it, in the same style as format_value.
std::string node_text(const toml::node& node);

// Stores `node` in the field `ref` names in `s`; a value not of the key's kind throws
// ScenarioError "key = value: expected ..." (expected_text), an integer beyond int says so.
void assign(const KeyRef& ref, const toml::node& node, Scenario& s);

// Stores the name `text` in a ChoiceRef field; a name not of the key's enum throws ScenarioError
// "key = "text" is not allowed; use one of ..." (the choices of format_choices).
void assign_choice(const KeyRef& ref, const ChoiceRef& field, std::string_view text);

}  // namespace isac::scenario_detail
