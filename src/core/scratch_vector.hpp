// ScratchVector: the vector type of the pipeline's scratch buffers.
//
// Fresh memory is slow where first touch is slow (this project's VM: about 2x on a tile's
// triangulation), and glibc's malloc hands large freed blocks back to the kernel. oneTBB's
// scalable allocator keeps them per thread instead. The generator allocates its scratch through
// it directly, so a program that embeds the library gets the fast path without replacing
// malloc (tbbmalloc_proxy) in the whole process.
//
// Every block the scratch allocator hands out is counted per thread (scratch_allocations), so
// the benchmarks can report how many allocations a warm tile makes (none on the hot path once a
// scratch's buffers have grown).
#pragma once

#include <tbb/scalable_allocator.h>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace patchwork {

/// Blocks the scratch allocator has handed out on this thread since it started. A counter the
/// benchmarks read (allocations per warm tile), thread-local so that counting takes no lock and
/// threads do not share a cache line; nothing reads it to decide anything.
inline thread_local uint64_t scratch_allocations = 0;

/// oneTBB's scalable allocator, counting what it hands out (scratch_allocations).
template <class T>
struct ScratchAllocator : tbb::scalable_allocator<T> {
    using value_type = T;
    template <class U>
    struct rebind {
        using other = ScratchAllocator<U>;
    };
    ScratchAllocator() = default;
    template <class U>
    ScratchAllocator(const ScratchAllocator<U>&) noexcept {}
    T* allocate(std::size_t n) {
        ++scratch_allocations;
        return tbb::scalable_allocator<T>::allocate(n);
    }
    friend bool operator==(const ScratchAllocator&, const ScratchAllocator&) { return true; }
    friend bool operator!=(const ScratchAllocator&, const ScratchAllocator&) { return false; }
};

template <class T>
using ScratchVector = std::vector<T, ScratchAllocator<T>>;

} // namespace patchwork
