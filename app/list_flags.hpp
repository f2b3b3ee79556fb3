// The list-valued flags, read whole and checked before anything runs: every item given once,
// none empty, each of the allowed kind. They throw UsageError naming the flag, the item and what
// is allowed (control bytes escaped). fuzz/flag_lists_fuzz.cpp feeds them arbitrary text.
#pragma once

#include <string>
#include <vector>

namespace isac::app {

// sweep --values: "a,b,c" (items end at commas outside brackets, so an array value stays one
// item) or "first:last:step" (finite numbers, step > 0, at most kMaxSweepValues values, the
// count checked before any value is made). No empty item.
constexpr long kMaxSweepValues = 1000;
std::vector<std::string> parse_values(const std::string& text);

// The swept values as numbers (sweep.csv and the plots put them on an axis), each once.
void check_numeric(const std::string& key, const std::vector<std::string>& values);

// pareto --etas: numbers in [0, 1], comma-separated, each once, no empty item; "" gives none
// (the default weights).
std::vector<double> parse_etas(const std::string& text);

// compare --problems and --solvers: every name in `valid`, each once.
void check_names(const std::string& flag, const std::vector<std::string>& given,
                 const std::vector<std::string>& valid);

}  // namespace isac::app
