#include "isac/solvers/allocator_tuning.hpp"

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
  // Each setting on its own: one that a C library rejects does not stop the others.
  const bool mmap = mallopt(M_MMAP_THRESHOLD, 256 << 20) == 1;
  const bool trim = mallopt(M_TRIM_THRESHOLD, 1 << 30) == 1;
  const bool pad = mallopt(M_TOP_PAD, 64 << 20) == 1;
  return mmap || trim || pad;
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
