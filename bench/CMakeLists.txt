add_executable(patchwork_bench bench_tile.cpp bench_noise.cpp bench_mesher.cpp bench_cache.cpp allocation_counter.cpp)
patchwork_executable_defaults(patchwork_bench)
target_link_libraries(patchwork_bench PRIVATE patchwork_cache patchwork_scene patchwork_stream benchmark::benchmark_main TBB::tbbmalloc_proxy PkgConfig::STB)
target_compile_definitions(patchwork_bench PRIVATE PATCHWORK_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data")

# The HTTP load generator for bench/serve_bench.sh (patchwork serve's figures).
add_executable(serve_load serve_load.cpp)
patchwork_executable_defaults(serve_load)
target_link_libraries(serve_load PRIVATE PkgConfig::HTTPLIB)

# One tile built N times: bench/tile_instructions.sh counts its instructions under cachegrind.
add_executable(tile_repeat tile_repeat.cpp)
patchwork_executable_defaults(tile_repeat)
target_link_libraries(tile_repeat PRIVATE patchwork_generator)
