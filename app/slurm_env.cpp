#include "slurm_env.hpp"

#include <fmt/format.h>

#include <charconv>
#include <string_view>

#include "flag_values.hpp"
#include "isac/support/printable.hpp"

namespace isac::app {

namespace {

std::optional<long> read_var(const std::function<const char*(const char*)>& getenv,
                             const char* name) {
  const char* text = getenv(name);
  if (text == nullptr) return std::nullopt;
  const std::string_view s(text);
  long v = 0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc() || p != s.data() + s.size() || v < 0 || v > 1'000'000'000) {
    throw UsageError(
        fmt::format("{} = '{}': expected a non-negative integer (set by Slurm for a "
                    "job array; unset it or pass --shard)",
                    name, printable(s, 40)));
  }
  return v;
}

}  // namespace

std::optional<SlurmShard> slurm_array_shard(const std::function<const char*(const char*)>& getenv) {
  const auto id = read_var(getenv, "SLURM_ARRAY_TASK_ID");
  if (!id) return std::nullopt;
  const auto min = read_var(getenv, "SLURM_ARRAY_TASK_MIN");
  const auto max = read_var(getenv, "SLURM_ARRAY_TASK_MAX");
  const auto count = read_var(getenv, "SLURM_ARRAY_TASK_COUNT");
  const auto step_var = read_var(getenv, "SLURM_ARRAY_TASK_STEP");
  const long step = step_var.value_or(1);
  const auto text = [](const std::optional<long>& v) {
    return v ? std::to_string(*v) : std::string("unset");
  };
  const std::string seen =
      fmt::format("SLURM_ARRAY_TASK_ID={}, _MIN={}, _MAX={}, _COUNT={}, _STEP={}", *id, text(min),
                  text(max), text(count), text(step_var));
  // The step divides below (the shard index is (id - first) / step), whichever variables are
  // set: a step of 0 is refused here, not met as a division by zero.
  if (step < 1) {
    throw UsageError(seen + ": SLURM_ARRAY_TASK_STEP must be at least 1; pass --shard i/n");
  }
  long first = 0, n = 0;
  if (min && max) {
    if (*max < *min || (*max - *min) % step != 0) {
      throw UsageError(seen + ": not an evenly stepped array range; pass --shard i/n");
    }
    first = *min;
    n = (*max - *min) / step + 1;
    if (count && *count != n) {
      throw UsageError(seen + fmt::format(": the array is not one range of {} tasks (e.g. "
                                          "--array=1,4,9); pass --shard i/n",
                                          n));
    }
  } else if (count) {  // only the count: ids 1..count, as --array=1-N gives
    first = 1;
    n = *count;
  } else {
    throw UsageError(seen + ": SLURM_ARRAY_TASK_ID without _MIN/_MAX or _COUNT; pass --shard");
  }
  if (*id < first || (*id - first) % step != 0 || (*id - first) / step >= n) {
    throw UsageError(seen + ": the task id is not in the array; pass --shard i/n");
  }
  SlurmShard s;
  s.shard = {static_cast<int>((*id - first) / step + 1), static_cast<int>(n)};
  s.description = seen;
  return s;
}

}  // namespace isac::app
