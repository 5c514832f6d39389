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
  # Our internal headers, by folder: `#include "tile/border.hpp"` names the library that owns it.
  # Never installed.
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/src)
endfunction()

# An executable links only the shared libraries it calls: the CLI starts in milliseconds only if
# the dynamic loader is not made to resolve OpenVDB, Embree and Boost for `patchwork --help`.
function(patchwork_executable_defaults target)
  patchwork_target_defaults(${target})
  target_link_options(${target} PRIVATE -Wl,--as-needed)
endfunction()

# A library of ours, declared in its folder's CMakeLists.txt: patchwork_<name> (alias
# patchwork::<name>, exported as <name>) from the folder's SOURCES; PUBLIC_HEADERS are its
# installed headers in include/patchwork/. Every library and executable is recorded for the
# layer check (build/layers.json, scripts/check-layers.py).
function(patchwork_add_library name)
  cmake_parse_arguments(arg "" "" "SOURCES;PUBLIC_HEADERS" ${ARGN})
  set(target patchwork_${name})
  add_library(${target} STATIC ${arg_SOURCES})
  add_library(patchwork::${name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name})
  patchwork_target_defaults(${target})
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
  if(arg_PUBLIC_HEADERS)
    list(TRANSFORM arg_PUBLIC_HEADERS PREPEND ${PROJECT_SOURCE_DIR}/include/patchwork/)
    target_sources(${target} PUBLIC FILE_SET HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR}/include FILES ${arg_PUBLIC_HEADERS})
  endif()
  set_property(GLOBAL APPEND PROPERTY PATCHWORK_TARGETS ${target})
endfunction()

# An executable of ours (the tools, the tests, the benchmarks), recorded for the layer check.
function(patchwork_add_executable target)
  add_executable(${target} ${ARGN})
  patchwork_executable_defaults(${target})
  set_property(GLOBAL APPEND PROPERTY PATCHWORK_TARGETS ${target})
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
if(PATCHWORK_BUILD_CACHE)
  pkg_check_modules(SQLITE3 REQUIRED IMPORTED_TARGET sqlite3)
endif()
if(PATCHWORK_BUILD_SCENE)
  # Debian ships OpenVDB's own Find module beside its library.
  if(CMAKE_LIBRARY_ARCHITECTURE AND EXISTS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/OpenVDB)
    list(APPEND CMAKE_MODULE_PATH /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/OpenVDB)
  endif()
  find_package(OpenVDB REQUIRED)
  find_package(TinyGLTF REQUIRED)
  find_package(meshoptimizer REQUIRED)
  find_package(nlohmann_json REQUIRED)
  find_package(ZLIB REQUIRED)  # gzip of tileset.json and subtrees (tiles3d)
  pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
endif()
if(PATCHWORK_BUILD_APPS)
  find_package(TBB REQUIRED COMPONENTS tbbmalloc_proxy)
  # serve's event loop and HTTP parser: Boost.Asio and Boost.Beast, header-only.
  find_package(Boost 1.74 REQUIRED)
  find_package(Threads REQUIRED)
  # The HTTP client of serve's tests and its load generator: an implementation that is not the
  # server's own.
  pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
  find_package(CLI11 2.1 CONFIG REQUIRED)  # Debian libcli11-dev: every command's options and --help
  if(PATCHWORK_BUILD_RENDERER)
    find_package(embree 3 REQUIRED)
  endif()
  if(PATCHWORK_BUILD_VIEWER)
    find_package(glfw3 REQUIRED)
    pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
    pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
  endif()
endif()

# ---------------------------------------------------------------------------------------------
# The libraries, one folder each, lowest layer first (docs/ARCHITECTURE.md, "Layers"):
#   core <- world <- tile <- {lod, clouds, scene, cache} <- tiles3d <- serve; render,
#   pathtrace, cli, viewer and app above them.
# patchwork::generator (core + world + tile) is the installed generator component.
# ---------------------------------------------------------------------------------------------
add_subdirectory(src/core)
add_subdirectory(src/world)
add_subdirectory(src/tile)
add_library(patchwork_generator INTERFACE)
add_library(patchwork::generator ALIAS patchwork_generator)
set_target_properties(patchwork_generator PROPERTIES EXPORT_NAME generator)
target_link_libraries(patchwork_generator INTERFACE patchwork_core patchwork_world patchwork_tile)
set_property(GLOBAL APPEND PROPERTY PATCHWORK_TARGETS patchwork_generator)
set(patchwork_exported_generator patchwork_core patchwork_world patchwork_tile patchwork_generator)

# The golden content hashes (tests/golden): built with the generator in this project (not as
# a subproject unless its tests are wanted).
if(PATCHWORK_BUILD_TESTS)
  enable_testing()
endif()
if(PROJECT_IS_TOP_LEVEL OR PATCHWORK_BUILD_TESTS)
  add_subdirectory(tests/golden)
endif()

if(NOT PATCHWORK_GENERATOR_ONLY)
  add_subdirectory(src/lod)
endif()
if(PATCHWORK_BUILD_CACHE)
  add_subdirectory(src/cache)
  set(patchwork_exported_cache patchwork_cache)
endif()
if(PATCHWORK_BUILD_SCENE)
  add_subdirectory(src/clouds)
  add_subdirectory(src/scene)
  set(patchwork_exported_clouds patchwork_clouds)
  set(patchwork_exported_scene patchwork_scene)
endif()
if(PATCHWORK_BUILD_APPS)
  add_subdirectory(src/tiles3d)
  add_subdirectory(src/serve)
  add_subdirectory(src/cli)
  if(PATCHWORK_BUILD_RENDERER)
    add_subdirectory(src/pathtrace)
  endif()
  # oneTBB's scalable allocator also replaces malloc in most executables (not under the
  # sanitizers: AddressSanitizer must own malloc). The generator reaches it by itself; the
  # executables also set its huge-page mode (main.cpp), hence tbbmalloc itself.
  set(PATCHWORK_MALLOC_PROXY TBB::tbbmalloc TBB::tbbmalloc_proxy)
  if(PATCHWORK_SANITIZE)
    set(PATCHWORK_MALLOC_PROXY TBB::tbbmalloc)
  endif()
  # The web viewer (web/: three.js and 3d-tiles-renderer from npm) copied into the build tree.
  add_subdirectory(web)
  add_subdirectory(src/app)
  if(PATCHWORK_BUILD_VIEWER)
    add_subdirectory(src/render)
    add_subdirectory(src/viewer)
  endif()
endif()

if(PATCHWORK_BUILD_TESTS)
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(PATCHWORK_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# The layer check's input: every target of ours, its folder, sources, public headers and the
# targets of ours it links (scripts/check-layers.py; the test Layout.* runs it).
if(PROJECT_IS_TOP_LEVEL)
  get_property(patchwork_targets GLOBAL PROPERTY PATCHWORK_TARGETS)
  set(layers_json "{")
  set(sep "")
  foreach(target IN LISTS patchwork_targets)
    get_target_property(dir ${target} SOURCE_DIR)
    get_target_property(type ${target} TYPE)
    get_target_property(sources ${target} SOURCES)
    if(type STREQUAL "INTERFACE_LIBRARY")
      get_target_property(links ${target} INTERFACE_LINK_LIBRARIES)
    else()
      get_target_property(links ${target} LINK_LIBRARIES)
      get_target_property(headers ${target} HEADER_SET)
    endif()
    set(entry "\"dir\": \"${dir}\", \"type\": \"${type}\", \"sources\": [")
    set(s2 "")
    if(NOT sources)
      set(sources "")
    endif()
    if(NOT links)
      set(links "")
    endif()
    foreach(src IN LISTS sources)
      if(NOT IS_ABSOLUTE "${src}")
        set(src "${dir}/${src}")
      endif()
      string(APPEND entry "${s2}\"${src}\"")
      set(s2 ", ")
    endforeach()
    string(APPEND entry "], \"links\": [")
    set(s2 "")
    foreach(link IN LISTS links)
      string(REGEX REPLACE "^patchwork::" "patchwork_" link "${link}")
      if(TARGET "${link}")
        string(APPEND entry "${s2}\"${link}\"")
        set(s2 ", ")
      endif()
    endforeach()
    string(APPEND entry "], \"public_headers\": [")
    set(s2 "")
    if(headers AND NOT type STREQUAL "INTERFACE_LIBRARY")
      foreach(h IN LISTS headers)
        string(APPEND entry "${s2}\"${h}\"")
        set(s2 ", ")
      endforeach()
    endif()
    string(APPEND entry "]")
    string(APPEND layers_json "${sep}\n  \"${target}\": {${entry}}")
    set(sep ",")
  endforeach()
  string(APPEND layers_json "\n}\n")
  file(WRITE ${CMAKE_BINARY_DIR}/layers.json "${layers_json}")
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
  # others' dependencies (SQLite, OpenVDB) installed. Only the public headers each library
  # declares are installed (its FILE_SET HEADERS); internal headers never are.
  set(PATCHWORK_INSTALLED_COMPONENTS "")
  foreach(component IN ITEMS generator clouds scene cache)
    if(NOT patchwork_exported_${component})
      continue()
    endif()
    list(APPEND PATCHWORK_INSTALLED_COMPONENTS ${component})
    install(TARGETS ${patchwork_exported_${component}} EXPORT patchwork-${component}-targets
            ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
            FILE_SET HEADERS DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
    install(EXPORT patchwork-${component}-targets NAMESPACE patchwork:: DESTINATION ${patchwork_cmake_dir})
  endforeach()
  configure_package_config_file(cmake/patchworkConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/patchworkConfig.cmake
                                INSTALL_DESTINATION ${patchwork_cmake_dir})
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/patchworkConfigVersion.cmake
                                   COMPATIBILITY SameMinorVersion)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/patchworkConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/patchworkConfigVersion.cmake
          DESTINATION ${patchwork_cmake_dir})
endif()
