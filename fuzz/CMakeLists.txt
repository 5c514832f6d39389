# libFuzzer targets (clang's -fsanitize=fuzzer, with AddressSanitizer and UBSan), a project of
# its own so that only the sources each target needs are compiled with clang: scripts/fuzz.sh
# configures it in build-fuzz/ with CXX=clang++-14.
cmake_minimum_required(VERSION 3.25)
project(patchwork_fuzz LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "the fuzz targets need clang (libFuzzer): configure with CXX=clang++-14")
endif()
set(SRC ${CMAKE_CURRENT_SOURCE_DIR}/../src)
add_compile_options(-g -O1 -ffp-contract=off -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
add_link_options(-fsanitize=fuzzer,address,undefined)
include_directories(${CMAKE_CURRENT_SOURCE_DIR}/../include ${CMAKE_CURRENT_SOURCE_DIR}/../src)

find_package(glm REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(TBB REQUIRED COMPONENTS tbbmalloc)  # the generator's scratch buffers (scratch_vector.hpp)
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)

add_library(fuzz_core STATIC ${SRC}/core/hash.cpp ${SRC}/core/det_math.cpp ${SRC}/world/world_params.cpp ${SRC}/world/world_params_toml.cpp)
target_link_libraries(fuzz_core PUBLIC glm::glm TBB::tbbmalloc PRIVATE tomlplusplus::tomlplusplus)

add_executable(fuzz_tile_decoder fuzz_tile_decoder.cpp ${SRC}/tile/tile_codec.cpp ${SRC}/tile/tile.cpp ${SRC}/tile/face_normal.cpp)
target_link_libraries(fuzz_tile_decoder PRIVATE fuzz_core PkgConfig::ZSTD PkgConfig::XXHASH)
add_executable(fuzz_world_toml fuzz_world_toml.cpp)
target_link_libraries(fuzz_world_toml PRIVATE fuzz_core)
add_executable(fuzz_png_heightmap fuzz_png_heightmap.cpp ${SRC}/scene/image_heightfield.cpp)
target_link_libraries(fuzz_png_heightmap PRIVATE fuzz_core PkgConfig::STB)

# patchwork serve's router, over a real tileset (the default world, root level 9).
find_package(nlohmann_json REQUIRED)
add_executable(fuzz_request_path fuzz_request_path.cpp ${SRC}/serve/request_path.cpp ${SRC}/tiles3d/implicit_tileset.cpp
  ${SRC}/tiles3d/georeference.cpp ${SRC}/scene/tile_compression.cpp
  ${SRC}/tile/region.cpp ${SRC}/world/noise.cpp ${SRC}/world/terrain.cpp ${SRC}/world/field_map.cpp
  ${SRC}/core/simd_level.cpp ${SRC}/world/shape_kernel.cpp)
target_link_libraries(fuzz_request_path PRIVATE fuzz_core nlohmann_json::nlohmann_json)

# patchwork serve's whole request handling in memory: HttpConnection (Beast's parser, limits,
# pipelining) and StaticAnswers (the router and every answer but a tile's content).
find_package(Boost REQUIRED)
find_package(ZLIB REQUIRED)
add_executable(fuzz_http_request fuzz_http_request.cpp ${SRC}/serve/http_connection.cpp ${SRC}/serve/http_message.cpp
  ${SRC}/serve/request_path.cpp ${SRC}/serve/static_answers.cpp ${SRC}/serve/ground_heights.cpp ${SRC}/tiles3d/implicit_tileset.cpp ${SRC}/tiles3d/georeference.cpp
  ${SRC}/tiles3d/gzip.cpp ${SRC}/scene/tile_compression.cpp ${SRC}/tile/region.cpp ${SRC}/world/noise.cpp ${SRC}/world/terrain.cpp
  ${SRC}/world/field_map.cpp ${SRC}/core/simd_level.cpp ${SRC}/world/shape_kernel.cpp)
target_link_libraries(fuzz_http_request PRIVATE fuzz_core nlohmann_json::nlohmann_json Boost::headers ZLIB::ZLIB)
