// Allocator tuning for processes that run many small interior-point solves.
//
// Why: MUMPS (under Ipopt) allocates and frees its work arrays at every factorisation. With
// glibc's default thresholds each free of a large block at the top of the heap returns the
// memory to the kernel (brk/munmap), and the next factorisation faults it in again: measured
// on `isac montecarlo --method direct`, the kernel took ~30% and malloc ~23% of the samples,
// and the system time fell from 1.6 s to 0.4 s (wall 8.6 s -> 4.5 s) with larger thresholds.
//
// What: tune_allocator_for_solvers() sets glibc's M_MMAP_THRESHOLD (256 MiB: work arrays come
// from the heap, not from fresh mappings), M_TRIM_THRESHOLD (1 GiB: freed memory stays in the
// process for the next factorisation) and M_TOP_PAD (64 MiB: the heap grows in large steps).
// The cost is memory: the process keeps its peak heap (a few MiB for the stage problems).
// It does nothing when the user tuned malloc already (any MALLOC_*_ variable or
// GLIBC_TUNABLES in the environment), on a C library other than glibc, or after the first
// call. IpoptSolver calls it before its first solve; programs may call it earlier.
#pragma once

namespace isac {

// Returns true when it changed the allocator's settings (the first call, when allowed).
bool tune_allocator_for_solvers();

}  // namespace isac
