// INTERNAL header of problems/scenario/: not public API (the contract is scenario_io.hpp; nothing
// outside this folder includes this file). Values as text, for the messages, the dumps and the key
// listing. fmt's "{}" is the shortest round-trip form, and it switches to an exponent before an
// integral double could overflow a TOML (int64) integer, so its output always reads back. Defined
// in value_text.cpp.
#pragma once

#include <string>
#include <string_view>

#include "isac/problems/scenario/key_table.hpp"

namespace isac::scenario_detail {

// A TOML basic string; written by hand because toml++ prints literal ('...') strings.
std::string toml_quoted(std::string_view text);

// "[x, y]".
std::string format_point(const Vec2& p);

// A field's value as written in TOML ("30", "[100, 100]", "\"sca\"").
std::string format_value(const FieldRef& ref);

// A key's choices, quoted and comma-separated ("\"sca\", \"direct\", \"sca+direct\"").
std::string format_choices(const KeyInfo& key);

// What a key accepts, for "expected ..." messages.
std::string expected_text(const KeyInfo& key);

}  // namespace isac::scenario_detail
