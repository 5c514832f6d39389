// ScratchVector: the vector type of the pipeline's scratch buffers.
//
// Fresh memory is slow where first touch is slow (this project's VM: about 2x on a tile's
// triangulation), and glibc's malloc hands large freed blocks back to the kernel. oneTBB's
// scalable allocator keeps them per thread instead. The generator allocates its scratch through
// it directly, so a program that embeds the library gets the fast path without replacing
// malloc (tbbmalloc_proxy) in the whole process.
#pragma once

#include <tbb/scalable_allocator.h>

#include <vector>

namespace patchwork {

template <class T>
using ScratchVector = std::vector<T, tbb::scalable_allocator<T>>;

} // namespace patchwork
