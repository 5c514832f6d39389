# patchwork_pathtrace: offscreen ray casting (the paper's correctness views) and the path tracer.
# Embree is included by scene_render.cpp only.
patchwork_add_library(pathtrace
  SOURCES scene_render.cpp)
target_link_libraries(patchwork_pathtrace PUBLIC patchwork_scene patchwork_clouds PRIVATE embree TBB::tbb)
