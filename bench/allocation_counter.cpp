#include "allocation_counter.hpp"

#include "core/scratch_vector.hpp"

#include <tbb/scalable_allocator.h>

#include <cstdlib>
#include <new>

namespace {

thread_local uint64_t operator_new_calls = 0;

void* counted_allocate(std::size_t size) {
    ++operator_new_calls;
    if (void* p = scalable_malloc(size ? size : 1)) return p;
    throw std::bad_alloc();
}

void* counted_allocate(std::size_t size, std::align_val_t align) {
    ++operator_new_calls;
    if (void* p = scalable_aligned_malloc(size ? size : 1, static_cast<std::size_t>(align))) return p;
    throw std::bad_alloc();
}

} // namespace

// The replaceable global allocation functions ([new.delete]); the nothrow and array forms
// forward to these.
void* operator new(std::size_t size) { return counted_allocate(size); }
void* operator new[](std::size_t size) { return counted_allocate(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
    try { return counted_allocate(size); } catch (...) { return nullptr; }
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
    try { return counted_allocate(size); } catch (...) { return nullptr; }
}
void* operator new(std::size_t size, std::align_val_t align) { return counted_allocate(size, align); }
void* operator new[](std::size_t size, std::align_val_t align) { return counted_allocate(size, align); }
void operator delete(void* p) noexcept { scalable_free(p); }
void operator delete[](void* p) noexcept { scalable_free(p); }
void operator delete(void* p, std::size_t) noexcept { scalable_free(p); }
void operator delete[](void* p, std::size_t) noexcept { scalable_free(p); }
void operator delete(void* p, std::align_val_t) noexcept { scalable_aligned_free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { scalable_aligned_free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { scalable_aligned_free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { scalable_aligned_free(p); }

namespace patchwork::bench {

uint64_t allocations_on_this_thread() { return operator_new_calls + scratch_allocations; }

} // namespace patchwork::bench
