// `isac keys`: the scenario key table as text, or as JSON for scripts (keys_command.cpp).
#pragma once

#include "cli_common.hpp"

namespace isac::app {

Command add_keys_command(CLI::App& root);

}  // namespace isac::app
