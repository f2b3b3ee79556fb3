// Fuzzes the Slurm job-array reader of `isac sweep` (slurm_array_shard, app/slurm_env.hpp): the
// input is up to five NUL-separated values for SLURM_ARRAY_TASK_ID, _MIN, _MAX, _COUNT and
// _STEP; a value that is the single byte 0x01 is unset. Bad variables must throw UsageError
// (exit 2); a shard that comes out must be one of its array (1 <= index <= count); a crash
// (the SIGFPE of a zero step, issue 23) or any other exception is a finding.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include "../app/flag_values.hpp"
#include "../app/slurm_env.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const char* const kNames[] = {"SLURM_ARRAY_TASK_ID", "SLURM_ARRAY_TASK_MIN",
                                       "SLURM_ARRAY_TASK_MAX", "SLURM_ARRAY_TASK_COUNT",
                                       "SLURM_ARRAY_TASK_STEP"};
  std::vector<std::string> values(5);
  std::vector<bool> set(5, false);
  std::string_view text(reinterpret_cast<const char*>(data), size);
  for (std::size_t i = 0; i < 5 && !text.empty(); ++i) {
    const std::size_t end = text.find('\0');
    values[i] = std::string(text.substr(0, end));
    set[i] = values[i] != "\x01";
    text = end == std::string_view::npos ? std::string_view() : text.substr(end + 1);
  }
  const auto getenv = [&](const char* name) -> const char* {
    for (std::size_t i = 0; i < 5; ++i) {
      if (std::string_view(name) == kNames[i]) return set[i] ? values[i].c_str() : nullptr;
    }
    return nullptr;
  };
  try {
    const auto shard = isac::app::slurm_array_shard(getenv);
    if (shard && (shard->shard.index < 1 || shard->shard.index > shard->shard.count)) std::abort();
  } catch (const isac::app::UsageError&) {
  }
  return 0;
}
