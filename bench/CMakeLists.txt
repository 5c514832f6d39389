add_executable(patchwork_bench bench_tile.cpp bench_noise.cpp)
target_link_libraries(patchwork_bench PRIVATE patchwork_tile benchmark::benchmark_main TBB::tbbmalloc_proxy)
