# The applications: the libraries only they use (3D Tiles, the HTTP server, level-of-detail
# selection, the path tracer, the GL renderer) and the executables.
# Their dependencies are found in the top-level CMakeLists.txt, where the tests see them too.
set(SRC ${PROJECT_SOURCE_DIR}/src)
# The executables land in the top of the build tree (build/patchwork), where the scripts,
# the tests and the README look for them.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# The world as a 3D Tiles 1.1 tileset (implicit tiling), and the HTTP server that streams it
# (cpp-httplib, Debian's compiled library: its pkg-config flags must match the ones it was built with).
add_library(patchwork_tiles3d STATIC ${SRC}/tiles3d/implicit_tileset.cpp)
patchwork_target_defaults(patchwork_tiles3d)
target_link_libraries(patchwork_tiles3d PUBLIC patchwork_scene PRIVATE nlohmann_json::nlohmann_json)
add_library(patchwork_serve STATIC ${SRC}/serve/request_path.cpp ${SRC}/serve/tile_source.cpp ${SRC}/serve/tile_server.cpp)
patchwork_target_defaults(patchwork_serve)
target_link_libraries(patchwork_serve PUBLIC patchwork_tiles3d patchwork_cache PRIVATE PkgConfig::HTTPLIB)

# Level-of-detail selection (no GL).
add_library(patchwork_stream STATIC ${SRC}/stream/lod_selection.cpp)
patchwork_target_defaults(patchwork_stream)
target_link_libraries(patchwork_stream PUBLIC patchwork_generator)

# The web viewer (web/: three.js and 3d-tiles-renderer from npm) copied into the build tree.
add_subdirectory(${PROJECT_SOURCE_DIR}/web ${CMAKE_BINARY_DIR}/web)

# The command line of every executable: CommandLine (CLI11, header-only, compiled here once) and
# the option value parsers.
add_library(patchwork_cli STATIC command_line.cpp option_values.cpp)
patchwork_target_defaults(patchwork_cli)
target_link_libraries(patchwork_cli PUBLIC patchwork_generator PRIVATE CLI11::CLI11)

# oneTBB's scalable allocator also replaces malloc in the executables (not under the
# sanitizers: AddressSanitizer must own malloc). The generator reaches it by itself; the
# executables also set its huge-page mode (main.cpp), hence tbbmalloc itself.
set(PATCHWORK_MALLOC_PROXY TBB::tbbmalloc TBB::tbbmalloc_proxy)
if(PATCHWORK_SANITIZE)
  set(PATCHWORK_MALLOC_PROXY TBB::tbbmalloc)
endif()

# `patchwork`: the one entry point. It holds the commands that need only the generator, the
# cache and the file writers; the ones that need OpenVDB or Embree (export, models, render) live
# in patchwork-scene and the server in patchwork-serve, which it runs in its place (execv, same
# arguments), so that `patchwork --help` and `patchwork tile` never load those libraries
# (src/app/commands.hpp).
add_executable(patchwork
  main.cpp
  runners_main.cpp
  progress_bar.cpp
  cmd_tile.cpp
  cmd_heightfield.cpp
  cmd_mesh_image.cpp
  scheduler_head_start.cpp
  cmd_bake.cpp
  cmd_cache.cpp
  cmd_bench.cpp
)
patchwork_executable_defaults(patchwork)
# No tbbmalloc_proxy here: the generator allocates its scratch through tbbmalloc itself, and
# without the proxy `patchwork` loads one library less and measured the same or faster (bench
# 224 against 224 tiles/s on one thread, bake 276-286 against 278-283 tiles/s, tile and
# mesh-image 0.5-1.5 ms less).
target_link_libraries(patchwork PRIVATE patchwork_cli patchwork_cache patchwork_scene PkgConfig::STB nlohmann_json::nlohmann_json TBB::tbbmalloc)

add_executable(patchwork-serve main.cpp runners_serve.cpp cmd_serve.cpp)
patchwork_executable_defaults(patchwork-serve)
target_link_libraries(patchwork-serve PRIVATE patchwork_cli patchwork_serve ${PATCHWORK_MALLOC_PROXY})
target_compile_definitions(patchwork-serve PRIVATE PATCHWORK_WEB_DIR="${PATCHWORK_WEB_DIR}")

add_executable(patchwork-scene
  main.cpp
  runners_scene.cpp
  cmd_export.cpp
  cmd_models.cpp
  export_3dtiles.cpp
  stitched_view.cpp
)
patchwork_executable_defaults(patchwork-scene)
target_link_libraries(patchwork-scene PRIVATE patchwork_cli patchwork_cache patchwork_tiles3d patchwork_scene patchwork_stream ${PATCHWORK_MALLOC_PROXY})
target_compile_definitions(patchwork-scene PRIVATE PATCHWORK_WEB_DIR="${PATCHWORK_WEB_DIR}")
if(PATCHWORK_BUILD_RENDERER)
  # Offscreen renders and the path tracer. Embree is included by src/pathtrace/scene_render.cpp only.
  add_library(patchwork_pathtrace STATIC ${SRC}/pathtrace/scene_render.cpp)
  patchwork_target_defaults(patchwork_pathtrace)
  target_link_libraries(patchwork_pathtrace PUBLIC patchwork_scene PRIVATE embree TBB::tbb)
  target_sources(patchwork-scene PRIVATE cmd_render.cpp progress_bar.cpp)
  target_link_libraries(patchwork-scene PRIVATE patchwork_pathtrace PkgConfig::STB)
  target_compile_definitions(patchwork-scene PRIVATE PATCHWORK_WITH_RENDERER=1)
endif()
add_dependencies(patchwork patchwork-scene patchwork-serve)

if(PATCHWORK_BUILD_VIEWER)
  # The viewer: GLFW + OpenGL (through libepoxy) + Dear ImGui. GL is included by src/render only.
  # Debian's libimgui-dev ships the GLFW and OpenGL3 backends as sources; they are compiled from
  # there, not copied into this repository.
  set(PATCHWORK_IMGUI_BACKEND_DIR /usr/share/doc/libimgui-dev/examples/backends CACHE PATH
      "Dear ImGui's GLFW and OpenGL3 backend sources (Debian's libimgui-dev)")
  add_library(imgui_backends STATIC ${PATCHWORK_IMGUI_BACKEND_DIR}/imgui_impl_glfw.cpp
                                    ${PATCHWORK_IMGUI_BACKEND_DIR}/imgui_impl_opengl3.cpp)
  target_include_directories(imgui_backends PUBLIC /usr/include/imgui/backends)
  target_link_libraries(imgui_backends PUBLIC PkgConfig::IMGUI glfw)
  target_compile_options(imgui_backends PRIVATE -w)
  # (Not under the sanitizers even in scripts/sanitize.sh: Dear ImGui's bundled GL loader,
  # Debian's imgui_impl_opengl3_loader.h, indexes one past its function table by design of its
  # union; it is not our code to change.)

  add_library(patchwork_render STATIC ${SRC}/render/gl_objects.cpp ${SRC}/render/renderer.cpp ${SRC}/stream/viewer_tile.cpp)
  patchwork_target_defaults(patchwork_render)
  target_link_libraries(patchwork_render PUBLIC patchwork_scene PkgConfig::EPOXY)

  add_executable(patchwork-viewer viewer_main.cpp)
  patchwork_executable_defaults(patchwork-viewer)
  target_link_libraries(patchwork-viewer PRIVATE patchwork_cli patchwork_render patchwork_cache patchwork_stream imgui_backends glfw PkgConfig::STB
                                               nlohmann_json::nlohmann_json ${PATCHWORK_MALLOC_PROXY})
  target_compile_definitions(patchwork-viewer PRIVATE PATCHWORK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # Shaders are found next to the binary (or in the source tree, or $PATCHWORK_SHADER_DIR).
  add_custom_command(TARGET patchwork-viewer POST_BUILD
    COMMAND ${CMAKE_COMMAND} -E copy_directory ${PROJECT_SOURCE_DIR}/shaders $<TARGET_FILE_DIR:patchwork-viewer>/shaders)
endif()
