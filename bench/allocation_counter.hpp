// Heap allocations counted per thread, for the benchmarks' "allocs/tile" counters (no per-tile
// allocation on the hot path). allocation_counter.cpp replaces the global
// operator new of the benchmark executable, counting each call; the generator's scratch
// buffers and CGAL's blocks come from the scalable allocator directly and are counted by
// ScratchAllocator (scratch_vector.hpp). C libraries' malloc calls (zstd, SQLite) are not
// counted.
#pragma once

#include <cstdint>

namespace patchwork::bench {

/// Allocations this thread has made so far: operator new plus the scratch allocator.
uint64_t allocations_on_this_thread();

} // namespace patchwork::bench
