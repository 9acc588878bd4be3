// How this process takes memory from the kernel. A run's large arrays (a solver's particle records,
// neighbour lists, pair fluxes) are allocated, freed and allocated again between its set-up and its
// steps; glibc serves each array above its mmap threshold (at most 32 MB) with fresh pages and
// returns them to the kernel on free, so every such array costs a page fault per 4 KiB page on first
// write. On this project's VMs a fault costs several microseconds: an interval's first tick of
// individual time steps, which sets up about 200 MB of arrays the global step never needs, spent a
// fifth of mfm's sedov_thesis 64^3 run in them (docs/mfm.md). Production codes take their memory once
// (GADGET-2's and GIZMO's allocator reserves one block at start-up); keeping what was freed for the
// next allocation does the same here without an allocator of our own.
#pragma once

namespace hb {

// Every allocation from the heap, never from its own mapping, and freed memory kept for reuse, not
// trimmed back to the kernel (glibc's mallopt M_MMAP_MAX = 0, M_TRIM_THRESHOLD = the largest value).
// Called first thing in main(), before the run allocates; a no-op where mallopt is not glibc's.
void keep_freed_memory();

}  // namespace hb
