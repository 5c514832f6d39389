# The tests: one GoogleTest executable per library (tests/<library>/), linking that library and
# what it links, nothing above it — the generator's tests (core, world, tile) need no GLFW,
# Embree, SQLite or OpenVDB, and neither they nor the level-of-detail tests run a program. The
# tests of the libraries behind a command (cache, scene, pathtrace) also run that command where
# its messages and files are what is tested; tests/app holds the command line's own tests and the
# abuse suite. Scripted checks (Node, Python, shell) run the programs from CTest too.
include(GoogleTest)

# Helpers every test executable may use (small worlds, temporary directories, every instruction
# set in turn, running the patchwork binary), and the watertightness check of a union of tile
# meshes for the tests of the tile and above.
add_library(patchwork_test_support STATIC support/test_support.cpp)
patchwork_target_defaults(patchwork_test_support)
target_include_directories(patchwork_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(patchwork_test_support PUBLIC patchwork_world)
target_compile_definitions(patchwork_test_support PRIVATE PATCHWORK_BINARY="${CMAKE_BINARY_DIR}/patchwork")
add_library(patchwork_test_watertight STATIC support/watertight.cpp)
patchwork_target_defaults(patchwork_test_watertight)
target_link_libraries(patchwork_test_watertight PUBLIC patchwork_tile patchwork_test_support)
set_property(GLOBAL APPEND PROPERTY PATCHWORK_TARGETS patchwork_test_support patchwork_test_watertight)

# <library>_tests from tests/<library>/*.cpp, linking LINKS. A hung test fails after 10 minutes
# instead of holding CI to its limit (the longest, the viewer under ASan, takes 2).
function(patchwork_add_tests library)
  cmake_parse_arguments(arg "" "" "LINKS;NEEDS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${library}/*.cpp)
  set(target ${library}_tests)
  patchwork_add_executable(${target} ${sources})
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${target} PRIVATE ${arg_LINKS} patchwork_test_support GTest::gtest_main)
  target_compile_definitions(${target} PRIVATE PATCHWORK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                               PATCHWORK_BINARY="${CMAKE_BINARY_DIR}/patchwork")
  if(arg_NEEDS)
    add_dependencies(${target} ${arg_NEEDS})
  endif()
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

patchwork_add_tests(core LINKS patchwork_core)
patchwork_add_tests(world LINKS patchwork_world)
patchwork_add_tests(tile LINKS patchwork_tile patchwork_test_watertight PkgConfig::ZSTD PkgConfig::XXHASH)
patchwork_add_tests(lod LINKS patchwork_lod patchwork_test_watertight)
patchwork_add_tests(clouds LINKS patchwork_clouds patchwork_test_watertight)
patchwork_add_tests(scene LINKS patchwork_scene patchwork_test_watertight PkgConfig::STB TinyGLTF::TinyGLTF NEEDS patchwork)
patchwork_add_tests(cache LINKS patchwork_cache NEEDS patchwork)
patchwork_add_tests(tiles3d LINKS patchwork_tiles3d TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json meshoptimizer::meshoptimizer)
patchwork_add_tests(serve LINKS patchwork_serve PkgConfig::HTTPLIB nlohmann_json::nlohmann_json ZLIB::ZLIB NEEDS patchwork)
patchwork_add_tests(pathtrace LINKS patchwork_pathtrace NEEDS patchwork)
patchwork_add_tests(viewer LINKS patchwork_world PkgConfig::STB NEEDS patchwork-viewer)
target_compile_definitions(viewer_tests PRIVATE PATCHWORK_VIEWER="$<TARGET_FILE:patchwork-viewer>")
patchwork_add_tests(app LINKS patchwork_cache patchwork_scene patchwork_tile PkgConfig::STB nlohmann_json::nlohmann_json
                    NEEDS patchwork patchwork-viewer)
target_compile_definitions(app_tests PRIVATE PATCHWORK_VIEWER="$<TARGET_FILE:patchwork-viewer>")

# The Slurm recipes of docs/caches.md and docs/static-export.md on a one-node cluster the test
# starts and stops (tests/slurm).
add_test(NAME Slurm.TheDocumentedRecipesBakeAndExportCancelResumeAndMatchOneRun
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/test_slurm_recipes.sh $<TARGET_FILE:patchwork>)
set_tests_properties(Slurm.TheDocumentedRecipesBakeAndExportCancelResumeAndMatchOneRun PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600 RUN_SERIAL TRUE)

# Real faults in a private mount namespace: a read-only cache, a full disk, kill -9 of serve,
# SIGINT and SIGTERM during bake and export (tests/faults).
add_test(NAME Faults.AReadOnlyCacheAFullDiskKillAndSignalsLoseNothing
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/faults/run_fault_checks.sh $<TARGET_FILE:patchwork>)
set_tests_properties(Faults.AReadOnlyCacheAFullDiskKillAndSignalsLoseNothing PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)

# 64 clients asking serve for random tiles across levels for 60 s with a small memory cache
# (bench/soak_serve.py; its 10-minute run is in docs/performance.md).
add_test(NAME Soak.SixtyFourClientsForAMinuteGetOnly200Or503WithAStableP99AndFlatMemory
         COMMAND python3 ${PROJECT_SOURCE_DIR}/bench/soak_serve.py --build ${CMAKE_BINARY_DIR} --seconds 60 --memory-mb 8)
set_tests_properties(Soak.SixtyFourClientsForAMinuteGetOnly200Or503WithAStableP99AndFlatMemory PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE)

# The web viewer's view links on their own, in Node (web/view_link.js).
add_test(NAME Browser.AViewLinkReadsBackAsItsViewAndAMalformedOneIsNamed
         COMMAND sh -c "command -v node >/dev/null || { echo 'skipped: node is not installed (scripts/setup.sh)'; exit 77; }; exec node \"$0\""
                 ${CMAKE_CURRENT_SOURCE_DIR}/browser/view_link_check.mjs)
set_tests_properties(Browser.AViewLinkReadsBackAsItsViewAndAMalformedOneIsNamed PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 30)

# The web viewer in headless chromium, served live and from a static 3D Tiles export: the world, the
# ground under the eye, walking, links, level colours and touch (tests/browser).
add_test(NAME Browser.TheWebViewerShowsTheWorldAndTheGroundHoldsItsEyeLiveAndFromAStaticExport
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/browser/run_browser_checks.sh $<TARGET_FILE:patchwork> ${CMAKE_BINARY_DIR}/test-out)
set_tests_properties(Browser.TheWebViewerShowsTheWorldAndTheGroundHoldsItsEyeLiveAndFromAStaticExport PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 400)

# patchwork serve and export --format 3dtiles against the 3D Tiles 1.1 rules, the glTF
# validator, abuse and 64 concurrent clients (tests/tiles3d, Node).
add_test(NAME Tiles3d.TheServerPassesTheSpecAbuseAndLoadChecks
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tiles3d/run_serve_checks.sh $<TARGET_FILE:patchwork>)
add_test(NAME Tiles3d.AStaticExportPassesTheSpecChecks
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tiles3d/run_export_checks.sh $<TARGET_FILE:patchwork>)
set_tests_properties(Tiles3d.TheServerPassesTheSpecAbuseAndLoadChecks Tiles3d.AStaticExportPassesTheSpecChecks
                     PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 400)
# docs/nginx-static.conf hosting a static export on loopback: media types, gzip, CORS, caching.
add_test(NAME Tiles3d.TheDocumentedNginxServesAStaticExportWithItsTypesGzipCorsAndCaching
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tiles3d/nginx_static.sh $<TARGET_FILE:patchwork>)
set_tests_properties(Tiles3d.TheDocumentedNginxServesAStaticExportWithItsTypesGzipCorsAndCaching PROPERTIES TIMEOUT 120)

# docs/nginx-serve.conf in front of patchwork serve on loopback: TLS, HTTP/2, the proxy cache,
# gzip, the client's address passed on (tests/serve).
add_test(NAME Serve.TheDocumentedNginxFrontServesTilesOverHttpsAndHttp2
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/serve/nginx_front.sh $<TARGET_FILE:patchwork>)
set_tests_properties(Serve.TheDocumentedNginxFrontServesTilesOverHttpsAndHttp2 PROPERTIES TIMEOUT 120)

# The installed CMake package, consumed by examples/embed built with g++ and clang at
# -O0 -ffp-contract=fast: its tile hashes must equal patchwork tile's (tests/embed).
add_test(NAME Embed.AConsumerOfTheInstalledPackageBuildsTheSameTilesWithGccAndClang
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/embed/run_embed_check.sh $<TARGET_FILE:patchwork>
                 ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-out $<BOOL:${PATCHWORK_SANITIZE}>)
set_tests_properties(Embed.AConsumerOfTheInstalledPackageBuildsTheSameTilesWithGccAndClang PROPERTIES TIMEOUT 600)

# scene.json against docs/scene.schema.json, and every tree and sheep upright (tests/scene).
add_test(NAME Scene.SceneJsonFollowsItsSchemaAndKeepsEveryTreeUpright
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/scene/check_scene_schema.py $<TARGET_FILE:patchwork>
                 ${PROJECT_SOURCE_DIR}/docs/scene.schema.json ${CMAKE_BINARY_DIR}/test-out)

# The include lines agree with the link graph: no library includes a header of one it does not
# link, so no lower layer includes a higher one (scripts/check-layers.py, build/layers.json).
add_test(NAME Layout.NoLibraryIncludesALibraryItDoesNotLink
         COMMAND python3 ${PROJECT_SOURCE_DIR}/scripts/check-layers.py ${CMAKE_BINARY_DIR}/layers.json)

# The documents: every link resolves inside the repository, no page reads as a diary, the README
# keeps its two commands (scripts/check-docs.py); docs/performance.md's tables are what
# bench/results/*.csv hold (scripts/perf-table.py --check).
add_test(NAME Docs.EveryLinkResolvesInsideTheRepositoryAndNoPageIsADiary
         COMMAND python3 ${PROJECT_SOURCE_DIR}/scripts/check-docs.py)
add_test(NAME Docs.ThePerformanceTablesAreTheResultsFiles
         COMMAND python3 ${PROJECT_SOURCE_DIR}/scripts/perf-table.py --check)

# No function in src/ is longer than 150 lines (scripts/check-function-length.py, with
# Universal Ctags).
add_test(NAME Layout.NoFunctionInSrcIsLongerThan150Lines
         COMMAND python3 ${PROJECT_SOURCE_DIR}/scripts/check-function-length.py)
