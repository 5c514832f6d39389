# A program that embeds Patchwork's generator: it builds a few tiles and prints their content
# hashes, which must equal `patchwork tile`'s whatever compiler and flags build this program.
#
# Against an installed Patchwork (cmake --install build --prefix P):
#   cmake -S examples/embed -B build-embed -DCMAKE_PREFIX_PATH=P
# Or from the source tree, as a subproject (only the generator is built):
#   cmake -S examples/embed -B build-embed -DPATCHWORK_SOURCE_DIR=/path/to/patchwork
cmake_minimum_required(VERSION 3.25)
project(patchwork_embed LANGUAGES CXX)

set(PATCHWORK_SOURCE_DIR "" CACHE PATH "Patchwork's source tree (empty: use the installed package)")
if(PATCHWORK_SOURCE_DIR)
  set(PATCHWORK_BUILD_CACHE OFF CACHE BOOL "")
  set(PATCHWORK_BUILD_SCENE OFF CACHE BOOL "")
  add_subdirectory(${PATCHWORK_SOURCE_DIR} patchwork)
else()
  find_package(patchwork 0.1 CONFIG REQUIRED COMPONENTS generator)
endif()

add_executable(embed main.cpp)
target_link_libraries(embed PRIVATE patchwork::generator)
