# The benchmarks (bench/README.md): Google Benchmark programs over the pipeline's stages, the
# mesher on the reference heightmaps, the cache; the HTTP load generator; one tile repeated.
patchwork_add_executable(patchwork_bench bench_tile.cpp bench_noise.cpp bench_mesher.cpp bench_cache.cpp allocation_counter.cpp)
target_link_libraries(patchwork_bench PRIVATE patchwork_cache patchwork_scene patchwork_lod patchwork_tiles3d benchmark::benchmark_main
                                              TBB::tbbmalloc_proxy PkgConfig::STB)
target_compile_definitions(patchwork_bench PRIVATE PATCHWORK_HEIGHTMAPS="${PROJECT_SOURCE_DIR}/data-files/heightmaps")

# The HTTP load generator for bench/serve_bench.sh (patchwork serve's figures).
patchwork_add_executable(serve_load serve_load.cpp)
target_link_libraries(serve_load PRIVATE PkgConfig::HTTPLIB)

# One tile built N times: bench/tile_instructions.sh counts its instructions under cachegrind.
patchwork_add_executable(tile_repeat tile_repeat.cpp)
target_link_libraries(tile_repeat PRIVATE patchwork_generator)
