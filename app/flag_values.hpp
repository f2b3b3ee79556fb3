// What the flag readers share, without CLI11 (whose header alone costs about 6 s per
// translation unit to compile, measured): the bad-input error and the whole-number reader.
// cli_common.hpp includes this; readers that need no CLI::App (budget, Slurm, list flags)
// include only this.
#pragma once

#include <optional>
#include <stdexcept>
#include <string>

namespace isac::app {

// A bad-input error raised by a command (exit code 2).
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// `text` as a finite number, read whole (no spaces or trailing characters), or nothing.
std::optional<double> read_number(const std::string& text);

}  // namespace isac::app
