# The command-line tool, as three executables so that each command loads only the shared
# libraries it calls (the dynamic loader's work was most of a short command's time):
#   patchwork        tile, heightfield, mesh-image, bake, cache, bench (the generator, the cache, files)
#   patchwork-scene  export, models, render (OpenVDB, Embree, tinygltf)
#   patchwork-serve  serve (the HTTP server: Boost.Asio and Beast, its own threads)
# `patchwork` is the one entry point: it runs the helper that holds a command in its place
# (commands.hpp). They land in the top of the build tree (build/patchwork), where the scripts,
# the tests and the README look for them.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

patchwork_add_executable(patchwork
  main.cpp runners_main.cpp
  cmd_tile.cpp cmd_heightfield.cpp cmd_mesh_image.cpp scheduler_head_start.cpp cmd_bake.cpp cmd_cache.cpp cmd_bench.cpp)
# No tbbmalloc_proxy here: the generator allocates its scratch through tbbmalloc itself, and
# without the proxy `patchwork` loads one library less and measured the same or faster (bench
# 224 against 224 tiles/s on one thread, bake 276-286 against 278-283 tiles/s, tile and
# mesh-image 0.5-1.5 ms less).
target_link_libraries(patchwork PRIVATE patchwork_cli patchwork_cache patchwork_scene patchwork_tiles3d PkgConfig::STB TBB::tbbmalloc)

patchwork_add_executable(patchwork-serve main.cpp runners_serve.cpp cmd_serve.cpp delivery_options.cpp)
# No tbbmalloc_proxy: with glibc's malloc the server used 3% less CPU for uncached tiles.
target_link_libraries(patchwork-serve PRIVATE patchwork_cli patchwork_serve)
target_compile_definitions(patchwork-serve PRIVATE PATCHWORK_WEB_DIR="${PATCHWORK_WEB_DIR}")

patchwork_add_executable(patchwork-scene main.cpp runners_scene.cpp cmd_export.cpp cmd_models.cpp delivery_options.cpp
  export_plan.cpp export_record.cpp export_manifest.cpp export_3dtiles.cpp export_verify.cpp)
target_link_libraries(patchwork-scene PRIVATE patchwork_cli patchwork_cache patchwork_tiles3d patchwork_scene patchwork_clouds
                                              patchwork_lod TBB::tbb nlohmann_json::nlohmann_json ${PATCHWORK_MALLOC_PROXY})
target_compile_definitions(patchwork-scene PRIVATE PATCHWORK_WEB_DIR="${PATCHWORK_WEB_DIR}")
if(PATCHWORK_BUILD_RENDERER)
  target_sources(patchwork-scene PRIVATE cmd_render.cpp)
  target_link_libraries(patchwork-scene PRIVATE patchwork_pathtrace PkgConfig::STB)
  target_compile_definitions(patchwork-scene PRIVATE PATCHWORK_WITH_RENDERER=1)
endif()
add_dependencies(patchwork patchwork-scene patchwork-serve)
