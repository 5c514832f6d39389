cmake_minimum_required(VERSION 3.25)
project(patchwork VERSION 0.1.0 LANGUAGES CXX)

# ---------------------------------------------------------------------------------------------
# Options. As a top-level project everything is built; under add_subdirectory only the
# libraries are, and nothing here touches the parent's flags, build type or compiler launcher.
# ---------------------------------------------------------------------------------------------
option(PATCHWORK_BUILD_CACHE "Build the SQLite tile cache component (patchwork::cache)" ON)
option(PATCHWORK_BUILD_SCENE "Build the scene export (patchwork::scene) and clouds (patchwork::clouds, OpenVDB)" ON)
option(PATCHWORK_BUILD_APPS "Build the patchwork command-line tool, its server and the web viewer" ${PROJECT_IS_TOP_LEVEL})
option(PATCHWORK_BUILD_RENDERER "Build the offscreen renderer and path tracer (Embree; 'patchwork render')" ON)
option(PATCHWORK_BUILD_VIEWER "Build patchwork-viewer (GLFW, OpenGL, Dear ImGui)" ON)
option(PATCHWORK_BUILD_TESTS "Build the GoogleTest suite" ${PROJECT_IS_TOP_LEVEL})
option(PATCHWORK_BUILD_BENCH "Build the Google Benchmark programs" ${PROJECT_IS_TOP_LEVEL})
option(PATCHWORK_INSTALL "Generate the install rules and the CMake package" ${PROJECT_IS_TOP_LEVEL})
# The generator alone (world, tiles, codec): scripts/golden-arm64.sh cross-builds it this way.
option(PATCHWORK_GENERATOR_ONLY "Build only patchwork::generator and patchwork-golden" OFF)
# scripts/sanitize.sh: the whole suite under AddressSanitizer and UndefinedBehaviorSanitizer,
# with assertions on (no NDEBUG), every UB report fatal.
option(PATCHWORK_SANITIZE "Build with -fsanitize=address,undefined and assertions" OFF)

if(PATCHWORK_GENERATOR_ONLY)
  foreach(part CACHE SCENE APPS RENDERER VIEWER TESTS BENCH)
    set(PATCHWORK_BUILD_${part} OFF)
  endforeach()
endif()
if(NOT PATCHWORK_BUILD_CACHE OR NOT PATCHWORK_BUILD_SCENE)
  set(PATCHWORK_BUILD_APPS OFF)
endif()
if(NOT PATCHWORK_BUILD_APPS)
  set(PATCHWORK_BUILD_RENDERER OFF)
  set(PATCHWORK_BUILD_VIEWER OFF)
endif()
if(PATCHWORK_BUILD_TESTS AND NOT (PATCHWORK_BUILD_APPS AND PATCHWORK_BUILD_RENDERER AND PATCHWORK_BUILD_VIEWER))
  message(FATAL_ERROR "PATCHWORK_BUILD_TESTS needs the apps, the renderer and the viewer "
                      "(PATCHWORK_BUILD_APPS, PATCHWORK_BUILD_RENDERER, PATCHWORK_BUILD_VIEWER)")
endif()
if(PATCHWORK_BUILD_BENCH AND NOT PATCHWORK_BUILD_APPS)
  message(FATAL_ERROR "PATCHWORK_BUILD_BENCH needs PATCHWORK_BUILD_APPS")
endif()

if(PROJECT_IS_TOP_LEVEL)
  if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
  endif()
  set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
  find_program(CCACHE_PROGRAM ccache)
  if(CCACHE_PROGRAM AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
    set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
  endif()
endif()

# Every target of ours gets these, and nothing else does. Determinism (DESIGN.md §2) needs
# -ffp-contract=off and no fast-math: FMA contraction would let two builds of the same source
# round differently. The flags are PRIVATE: no content-deciding arithmetic is inline in an
# installed header, so a consumer compiled with any flags gets the same tiles.
function(patchwork_target_defaults target)
  target_compile_features(${target} PUBLIC cxx_std_20)
  set_target_properties(${target} PROPERTIES CXX_EXTENSIONS OFF)
  target_compile_options(${target} PRIVATE -ffp-contract=off -fno-fast-math -Wall -Wextra -Wno-unused-parameter)
  if(PATCHWORK_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-sanitize-recover=undefined
                                             -fno-omit-frame-pointer -g -UNDEBUG)
    # PUBLIC: an instrumented static library needs the sanitizer runtime wherever it is linked
    # (the tests, and the installed package's consumers in tests/embed).
    target_link_options(${target} PUBLIC -fsanitize=address,undefined)
  endif()
  # Ours and the headers of our own layers (src/internal: never installed).
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/src/internal ${PROJECT_SOURCE_DIR}/src)
endfunction()

# An executable links only the shared libraries it calls: the CLI starts in milliseconds only if
# the dynamic loader is not made to resolve OpenVDB, Embree and Boost for `patchwork --help`.
function(patchwork_executable_defaults target)
  patchwork_target_defaults(${target})
  target_link_options(${target} PRIVATE -Wl,--as-needed)
endfunction()

# ---------------------------------------------------------------------------------------------
# Dependencies: all from Debian packages (scripts/setup.sh installs them).
# ---------------------------------------------------------------------------------------------
find_package(CGAL REQUIRED)
find_package(glm REQUIRED)
find_package(TBB REQUIRED COMPONENTS tbb tbbmalloc)
find_package(tomlplusplus REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)

# ---------------------------------------------------------------------------------------------
# patchwork::generator: world parameters, the terrain, the tile pipeline, the tile codec.
# Internally layered as DESIGN.md §3 says (core <- world <- tile <- codec); one library outside.
# CGAL is included by src/tile/triangulate.cpp and src/tile/greedy_mesher.cpp only.
# ---------------------------------------------------------------------------------------------
add_library(patchwork_generator STATIC
  src/core/hash.cpp
  src/core/det_math.cpp
  src/world/world_params.cpp
  src/world/world_params_toml.cpp
  src/world/noise.cpp
  src/world/simd_level.cpp
  src/world/shape_kernel.cpp
  src/world/terrain.cpp
  src/world/field_map.cpp
  src/tile/build_context.cpp
  src/tile/height_grid.cpp
  src/tile/fields.cpp
  src/tile/border.cpp
  src/tile/point_selection.cpp
  src/tile/triangulate.cpp
  src/tile/greedy_mesher.cpp
  src/tile/triangle_scan.cpp
  src/tile/adaptive_mesh.cpp
  src/tile/color_mapper.cpp
  src/tile/shade.cpp
  src/tile/face_normal.cpp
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
  src/io/tile_codec.cpp
)
add_library(patchwork::generator ALIAS patchwork_generator)
set_target_properties(patchwork_generator PROPERTIES EXPORT_NAME generator)
patchwork_target_defaults(patchwork_generator)
# Only the public headers travel with the target: our own targets reach src/internal through
# patchwork_target_defaults, a parent project under add_subdirectory does not.
target_include_directories(patchwork_generator PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
# tbbmalloc: the scratch buffers and the triangulation allocate through oneTBB's scalable
# allocator themselves, so embedders get the fast path without linking tbbmalloc_proxy.
target_link_libraries(patchwork_generator
  PUBLIC glm::glm TBB::tbb
  PRIVATE TBB::tbbmalloc CGAL::CGAL tomlplusplus::tomlplusplus PkgConfig::ZSTD PkgConfig::XXHASH)
set(patchwork_exported patchwork_generator)

# The golden content hashes (tests/golden): built with the generator in this project (not as
# a subproject unless its tests are wanted).
if(PATCHWORK_BUILD_TESTS)
  enable_testing()
endif()
if(PROJECT_IS_TOP_LEVEL OR PATCHWORK_BUILD_TESTS)
  add_subdirectory(tests/golden)
endif()

# ---------------------------------------------------------------------------------------------
# patchwork::cache: the SQLite tile cache and the bake driver.
# ---------------------------------------------------------------------------------------------
if(PATCHWORK_BUILD_CACHE)
  pkg_check_modules(SQLITE3 REQUIRED IMPORTED_TARGET sqlite3)
  add_library(patchwork_cache STATIC src/cache/tile_cache.cpp src/cache/bake_request.cpp src/cache/bake.cpp)
  add_library(patchwork::cache ALIAS patchwork_cache)
set_target_properties(patchwork_cache PROPERTIES EXPORT_NAME cache)
  patchwork_target_defaults(patchwork_cache)
  target_link_libraries(patchwork_cache PUBLIC patchwork_generator PRIVATE PkgConfig::SQLITE3)
  list(APPEND patchwork_exported patchwork_cache)
endif()

# ---------------------------------------------------------------------------------------------
# patchwork::clouds (OpenVDB: src/assets/cloud_model.cpp only) and patchwork::scene: the
# procedural models, OBJ/MTL, STL, scene.json, glTF (scene.glb and per-tile GLB), images.
# ---------------------------------------------------------------------------------------------
if(PATCHWORK_BUILD_SCENE)
  # Debian ships OpenVDB's own Find module beside its library.
  if(CMAKE_LIBRARY_ARCHITECTURE AND EXISTS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/OpenVDB)
    list(APPEND CMAKE_MODULE_PATH /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/OpenVDB)
  endif()
  find_package(OpenVDB REQUIRED)
  find_package(TinyGLTF REQUIRED)
  find_package(meshoptimizer REQUIRED)
  pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)

  add_library(patchwork_clouds STATIC src/assets/cloud_model.cpp src/stream/cloud_sky.cpp)
  add_library(patchwork::clouds ALIAS patchwork_clouds)
set_target_properties(patchwork_clouds PROPERTIES EXPORT_NAME clouds)
  patchwork_target_defaults(patchwork_clouds)
  target_link_libraries(patchwork_clouds PUBLIC patchwork_generator PRIVATE OpenVDB::openvdb)

  add_library(patchwork_scene STATIC
    src/assets/models.cpp
    src/io/atomic_file.cpp
    src/io/color_space.cpp
    src/io/obj.cpp
    src/io/image_heightfield.cpp
    src/io/stl.cpp
    src/io/scene_file.cpp
    src/io/glb_builder.cpp
    src/io/gltf_scene.cpp
    src/io/tile_glb.cpp
  )
  add_library(patchwork::scene ALIAS patchwork_scene)
set_target_properties(patchwork_scene PROPERTIES EXPORT_NAME scene)
  patchwork_target_defaults(patchwork_scene)
  target_link_libraries(patchwork_scene PUBLIC patchwork_generator patchwork_clouds
                                        PRIVATE PkgConfig::STB TinyGLTF::TinyGLTF meshoptimizer::meshoptimizer)
  list(APPEND patchwork_exported patchwork_clouds patchwork_scene)
endif()

if(PATCHWORK_BUILD_APPS)
  # Found here rather than in src/app so that the tests and benchmarks see the imported targets.
  find_package(TBB REQUIRED COMPONENTS tbbmalloc_proxy)
  pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
  find_package(nlohmann_json REQUIRED)
  find_package(CLI11 2.1 CONFIG REQUIRED)  # Debian libcli11-dev: every command's options and --help
  if(PATCHWORK_BUILD_RENDERER)
    find_package(embree 3 REQUIRED)
  endif()
  if(PATCHWORK_BUILD_VIEWER)
    find_package(glfw3 REQUIRED)
    pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
    pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
  endif()
  add_subdirectory(src/app)
endif()

if(PATCHWORK_BUILD_TESTS)
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(PATCHWORK_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# ---------------------------------------------------------------------------------------------
# Install: static libraries, the public headers and a CMake package,
#   find_package(patchwork CONFIG REQUIRED COMPONENTS generator cache scene clouds)
# ---------------------------------------------------------------------------------------------
if(PATCHWORK_INSTALL)
  include(GNUInstallDirs)
  include(CMakePackageConfigHelpers)
  set(patchwork_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/patchwork)
  # One export set per component, so a consumer of the generator alone needs none of the
  # others' dependencies (SQLite, OpenVDB) installed.
  set(PATCHWORK_INSTALLED_COMPONENTS "")
  foreach(target IN LISTS patchwork_exported)
    get_target_property(component ${target} EXPORT_NAME)
    list(APPEND PATCHWORK_INSTALLED_COMPONENTS ${component})
    install(TARGETS ${target} EXPORT patchwork-${component}-targets
            ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
    install(EXPORT patchwork-${component}-targets NAMESPACE patchwork:: DESTINATION ${patchwork_cmake_dir})
  endforeach()
  install(DIRECTORY include/patchwork DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  configure_package_config_file(cmake/patchworkConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/patchworkConfig.cmake
                                INSTALL_DESTINATION ${patchwork_cmake_dir})
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/patchworkConfigVersion.cmake
                                   COMPATIBILITY SameMinorVersion)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/patchworkConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/patchworkConfigVersion.cmake
          DESTINATION ${patchwork_cmake_dir})
endif()
