# patchwork::core: counter-based hashing, deterministic math, scratch vectors and the run-time
# choice of SIMD kernels. Depends on nothing of ours; GLM for vectors, oneTBB's scalable
# allocator for the scratch vectors.
patchwork_add_library(core
  SOURCES hash.cpp det_math.cpp simd_level.cpp
  PUBLIC_HEADERS hash.hpp error.hpp)
# tbbmalloc: the scratch buffers allocate through oneTBB's scalable allocator themselves, so
# embedders get the fast path without linking tbbmalloc_proxy.
target_link_libraries(patchwork_core PUBLIC glm::glm TBB::tbbmalloc)
