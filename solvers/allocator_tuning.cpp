#include "solvers/allocator_tuning.hpp"

#include <cstdlib>
#include <mutex>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace isac {
namespace {

bool user_tuned_malloc() {
  for (const char* name : {"GLIBC_TUNABLES", "MALLOC_MMAP_THRESHOLD_", "MALLOC_TRIM_THRESHOLD_",
                           "MALLOC_TOP_PAD_", "MALLOC_ARENA_MAX"}) {
    if (std::getenv(name) != nullptr) return true;
  }
  return false;
}

bool apply() {
#if defined(__GLIBC__)
  if (user_tuned_malloc()) return false;
  const bool ok = mallopt(M_MMAP_THRESHOLD, 256 << 20) == 1 &&
                  mallopt(M_TRIM_THRESHOLD, 1 << 30) == 1 && mallopt(M_TOP_PAD, 64 << 20) == 1;
  return ok;
#else
  return false;
#endif
}

}  // namespace

bool tune_allocator_for_solvers() {
  static std::once_flag once;
  bool changed = false;
  std::call_once(once, [&] { changed = apply(); });
  return changed;
}

}  // namespace isac
