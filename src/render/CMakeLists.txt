# patchwork_render: the native viewer's OpenGL renderer (GL is included here only, through
# libepoxy) and the packing of tiles into GPU vertex and instance arrays on worker threads.
patchwork_add_library(render
  SOURCES gl_objects.cpp renderer.cpp viewer_tile.cpp)
target_link_libraries(patchwork_render PUBLIC patchwork_scene patchwork_clouds PkgConfig::EPOXY)
