// The shard of a sweep from a Slurm job array: `sbatch --array=1-8 ... isac sweep ...` runs
// eight tasks, each with SLURM_ARRAY_TASK_ID and the array's SLURM_ARRAY_TASK_MIN/_MAX/
// _STEP/_COUNT in its environment; task k of the array is shard (k - min) / step + 1 of
// (max - min) / step + 1. Arrays that are not one evenly stepped range (--array=1,4,9) have
// no such order and are refused: pass --shard. With _COUNT alone, the ids are 1.._COUNT.
#pragma once

#include <functional>
#include <optional>
#include <string>

#include "isac/estimation/studies/sweep_file.hpp"

namespace isac::app {

struct SlurmShard {
  SweepShard shard;
  std::string description;  // the variables it came from, for the output
};

// nullopt when SLURM_ARRAY_TASK_ID is unset. Throws UsageError naming the variable when the
// variables are malformed or inconsistent. `getenv` is std::getenv outside the tests.
std::optional<SlurmShard> slurm_array_shard(const std::function<const char*(const char*)>& getenv);

}  // namespace isac::app
