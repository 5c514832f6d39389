cmake_minimum_required(VERSION 3.25)
project(patchwork VERSION 0.1.0 LANGUAGES CXX)

# ---------------------------------------------------------------------------------------------
# Build settings. Determinism (DESIGN.md §2) needs -ffp-contract=off and no fast-math: FMA
# contraction would let two builds of the same source round differently.
# ---------------------------------------------------------------------------------------------
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
add_compile_options(-ffp-contract=off -fno-fast-math -Wall -Wextra -Wno-unused-parameter)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

option(PATCHWORK_BUILD_TESTS "Build the GoogleTest suite" ON)
option(PATCHWORK_BUILD_BENCH "Build the Google Benchmark programs" ON)
# scripts/sanitize.sh: the whole suite under AddressSanitizer and UndefinedBehaviorSanitizer,
# with assertions on (no NDEBUG), every UB report fatal.
option(PATCHWORK_SANITIZE "Build with -fsanitize=address,undefined and assertions" OFF)
if(PATCHWORK_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g -UNDEBUG)
  add_link_options(-fsanitize=address,undefined)
endif()

# ---------------------------------------------------------------------------------------------
# Dependencies: all from Debian packages (scripts/setup.sh installs them).
# ---------------------------------------------------------------------------------------------
# The generator alone (world, tiles) needs CGAL, GLM, oneTBB and toml++; with
# PATCHWORK_GENERATOR_ONLY nothing else is looked for or built (scripts/golden-arm64.sh
# cross-builds it for arm64 that way).
option(PATCHWORK_GENERATOR_ONLY "Build only the generator libraries and patchwork-golden" OFF)
find_package(CGAL REQUIRED)
find_package(glm REQUIRED)
find_package(TBB REQUIRED COMPONENTS tbb)
find_package(tomlplusplus REQUIRED)

# ---------------------------------------------------------------------------------------------
# Libraries, one per layer of DESIGN.md §3. Arrows point down: core <- world <- tile <- io <- app.
# ---------------------------------------------------------------------------------------------
add_library(patchwork_core STATIC
  src/core/hash.cpp
  src/core/det_math.cpp
)
target_include_directories(patchwork_core PUBLIC include)
target_link_libraries(patchwork_core PUBLIC glm::glm)

add_library(patchwork_world STATIC
  src/world/world_params.cpp
  src/world/world_params_toml.cpp
  src/world/noise.cpp
  src/world/terrain.cpp
  src/world/field_map.cpp
)
target_link_libraries(patchwork_world PUBLIC patchwork_core PRIVATE tomlplusplus::tomlplusplus)

# CGAL is included by src/tile/triangulate.cpp and src/tile/greedy_mesher.cpp only.
add_library(patchwork_tile STATIC
  src/tile/build_context.cpp
  src/tile/height_grid.cpp
  src/tile/fields.cpp
  src/tile/border.cpp
  src/tile/point_selection.cpp
  src/tile/triangulate.cpp
  src/tile/greedy_mesher.cpp
  src/tile/adaptive_mesh.cpp
  src/tile/color_mapper.cpp
  src/tile/shade.cpp
  src/tile/water.cpp
  src/tile/lod_stitch.cpp
  src/tile/terrain_stages.cpp
  src/tile/scatter.cpp
  src/tile/mesh_error.cpp
  src/tile/tile.cpp
  src/tile/build_tile.cpp
  src/tile/region.cpp
  src/tile/build_tiles.cpp
  src/tile/grid_mesh.cpp
  src/tile/image_mesher.cpp
)
target_link_libraries(patchwork_tile PUBLIC patchwork_world TBB::tbb PRIVATE CGAL::CGAL)

# The golden content hashes (tests/golden): built whenever the generator is.
if(PATCHWORK_BUILD_TESTS)
  enable_testing()
endif()
add_subdirectory(tests/golden)
if(PATCHWORK_GENERATOR_ONLY)
  return()
endif()

find_package(TBB REQUIRED COMPONENTS tbb tbbmalloc tbbmalloc_proxy)
find_package(TinyGLTF REQUIRED)
# Debian ships OpenVDB's own Find module beside its library.
list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
find_package(OpenVDB REQUIRED)
find_package(embree 3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
pkg_check_modules(SQLITE3 REQUIRED IMPORTED_TARGET sqlite3)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)

# Procedural models. OpenVDB is included by src/assets/cloud_model.cpp only.
add_library(patchwork_assets STATIC
  src/assets/models.cpp
  src/assets/cloud_model.cpp
)
target_link_libraries(patchwork_assets PUBLIC patchwork_tile PRIVATE OpenVDB::openvdb)

add_library(patchwork_io STATIC
  src/io/atomic_file.cpp
  src/io/color_space.cpp
  src/io/obj.cpp
  src/io/image_heightfield.cpp
  src/io/stl.cpp
  src/io/scene_file.cpp
  src/io/glb_builder.cpp
  src/io/gltf_scene.cpp
  src/io/tile_glb.cpp
  src/io/tile_codec.cpp
)
target_link_libraries(patchwork_io PUBLIC patchwork_assets PRIVATE PkgConfig::STB TinyGLTF::TinyGLTF PkgConfig::ZSTD PkgConfig::XXHASH)

# Offscreen renders and the path tracer. Embree is included by src/pathtrace/scene_render.cpp only.
add_library(patchwork_pathtrace STATIC src/pathtrace/scene_render.cpp)
target_link_libraries(patchwork_pathtrace PUBLIC patchwork_io PRIVATE embree TBB::tbb)

# Level-of-detail selection and the sky's clouds (src/stream: no GL).
add_library(patchwork_stream STATIC src/stream/lod_selection.cpp src/stream/cloud_sky.cpp)
target_link_libraries(patchwork_stream PUBLIC patchwork_tile)

# The SQLite tile cache and the bake driver.
add_library(patchwork_cache STATIC src/cache/tile_cache.cpp src/cache/bake_request.cpp src/cache/bake.cpp)
target_link_libraries(patchwork_cache PUBLIC patchwork_io PRIVATE PkgConfig::SQLITE3)

# The world as a 3D Tiles 1.1 tileset (implicit tiling), and the HTTP server that streams it
# (cpp-httplib, Debian's compiled library: its pkg-config flags must match the ones it was built with).
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(nlohmann_json REQUIRED)
add_library(patchwork_tiles3d STATIC src/tiles3d/implicit_tileset.cpp)
target_link_libraries(patchwork_tiles3d PUBLIC patchwork_tile PRIVATE nlohmann_json::nlohmann_json)
add_library(patchwork_serve STATIC src/serve/request_path.cpp src/serve/tile_source.cpp src/serve/tile_server.cpp)
target_link_libraries(patchwork_serve PUBLIC patchwork_tiles3d patchwork_cache PRIVATE PkgConfig::HTTPLIB)

# The web viewer (web/: three.js and 3d-tiles-renderer from npm) copied into the build tree.
add_subdirectory(web)

# The command-line tool. oneTBB's scalable allocator replaces malloc in the executables: fresh
# memory is slow on this VM, and tbbmalloc reuses it per thread (measured ~2x on triangulation).
add_executable(patchwork
  src/app/main.cpp
  src/app/cli_args.cpp
  src/app/cmd_tile.cpp
  src/app/cmd_export.cpp
  src/app/cmd_heightfield.cpp
  src/app/cmd_mesh_image.cpp
  src/app/cmd_models.cpp
  src/app/cmd_bake.cpp
  src/app/cmd_cache.cpp
  src/app/cmd_bench.cpp
  src/app/cmd_render.cpp
  src/app/cmd_serve.cpp
  src/app/export_3dtiles.cpp
  src/app/stitched_view.cpp
)
# (Not under the sanitizers: AddressSanitizer must own malloc.)
set(PATCHWORK_MALLOC_PROXY TBB::tbbmalloc_proxy)
if(PATCHWORK_SANITIZE)
  set(PATCHWORK_MALLOC_PROXY "")
endif()
target_link_libraries(patchwork PRIVATE patchwork_cache patchwork_serve patchwork_pathtrace patchwork_stream PkgConfig::STB ${PATCHWORK_MALLOC_PROXY})
target_compile_definitions(patchwork PRIVATE
  PATCHWORK_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data-files"
  PATCHWORK_WEB_DIR="${PATCHWORK_WEB_DIR}")

# The viewer: GLFW + OpenGL (through libepoxy) + Dear ImGui. GL is included by src/render only.
# Debian's libimgui-dev ships the GLFW and OpenGL3 backends as sources; they are compiled from
# there, not copied into this repository.
find_package(glfw3 REQUIRED)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
set(IMGUI_BACKEND_DIR /usr/share/doc/libimgui-dev/examples/backends)
add_library(imgui_backends STATIC ${IMGUI_BACKEND_DIR}/imgui_impl_glfw.cpp ${IMGUI_BACKEND_DIR}/imgui_impl_opengl3.cpp)
target_include_directories(imgui_backends PUBLIC /usr/include/imgui/backends)
target_link_libraries(imgui_backends PUBLIC PkgConfig::IMGUI glfw)
target_compile_options(imgui_backends PRIVATE -w)
if(PATCHWORK_SANITIZE)
  # Dear ImGui's bundled GL loader (imgui_impl_opengl3_loader.h, Debian's copy) indexes one past
  # its function table by design of its union; it is not our code to change.
  target_compile_options(imgui_backends PRIVATE -fno-sanitize=all)
endif()

add_library(patchwork_render STATIC src/render/gl_objects.cpp src/render/renderer.cpp src/stream/viewer_tile.cpp)
target_link_libraries(patchwork_render PUBLIC patchwork_assets patchwork_io PkgConfig::EPOXY)

add_executable(patchwork-viewer src/app/viewer_main.cpp src/app/cli_args.cpp)
target_link_libraries(patchwork-viewer PRIVATE patchwork_render patchwork_cache patchwork_stream imgui_backends glfw PkgConfig::STB ${PATCHWORK_MALLOC_PROXY})
target_compile_definitions(patchwork-viewer PRIVATE PATCHWORK_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
# Shaders are found next to the binary (or in the source tree, or $PATCHWORK_SHADER_DIR).
add_custom_command(TARGET patchwork-viewer POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E copy_directory ${CMAKE_CURRENT_SOURCE_DIR}/shaders $<TARGET_FILE_DIR:patchwork-viewer>/shaders)

if(PATCHWORK_BUILD_TESTS)
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(PATCHWORK_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
