add_executable(patchwork_tests
  test_world_params.cpp
  test_noise.cpp
  test_determinism.cpp
  test_seams.cpp
  test_triangulation.cpp
  test_io.cpp
  test_cli.cpp
  test_adaptive.cpp
  test_fields.cpp
  test_objects.cpp
  test_scene.cpp
  test_streamer.cpp
  test_viewer.cpp
  test_cache.cpp
  test_lod.cpp
  test_lod_selection.cpp
  test_render.cpp
  test_abuse.cpp
  test_tiles3d.cpp
  test_support.cpp
)
patchwork_executable_defaults(patchwork_tests)
target_link_libraries(patchwork_tests PRIVATE patchwork_cache patchwork_serve patchwork_pathtrace patchwork_stream GTest::gtest_main
  PkgConfig::STB PkgConfig::SQLITE3 PkgConfig::HTTPLIB PkgConfig::ZSTD PkgConfig::XXHASH TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json)
target_compile_definitions(patchwork_tests PRIVATE
  PATCHWORK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  PATCHWORK_BINARY="$<TARGET_FILE:patchwork>"
  PATCHWORK_VIEWER="$<TARGET_FILE:patchwork-viewer>")
add_dependencies(patchwork_tests patchwork patchwork-viewer)
include(GoogleTest)
# A hung test fails after 10 minutes instead of holding CI to its limit (the longest, the
# viewer under ASan, takes 2).
gtest_discover_tests(patchwork_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# The README's Slurm recipe on a one-node cluster the test starts and stops (tests/slurm).
add_test(NAME Slurm.TheReadmeRecipeBakesCancelsResumesAndMerges
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/test_slurm_bake.sh $<TARGET_FILE:patchwork>)
set_tests_properties(Slurm.TheReadmeRecipeBakesCancelsResumesAndMerges PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600 RUN_SERIAL TRUE)

# The web viewer in headless chromium, served live and from a static 3D Tiles export (tests/browser).
add_test(NAME Browser.TheWebViewerShowsSkyAboveLandLiveAndFromAStaticExport
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/browser/run_browser_checks.sh $<TARGET_FILE:patchwork> ${CMAKE_BINARY_DIR}/test-out)
set_tests_properties(Browser.TheWebViewerShowsSkyAboveLandLiveAndFromAStaticExport PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 400)

# patchwork serve and export --format 3dtiles against the 3D Tiles 1.1 rules, the glTF
# validator, abuse and 64 concurrent clients (tests/tiles3d, Node).
add_test(NAME Tiles3d.TheServerPassesTheSpecAbuseAndLoadChecks
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tiles3d/run_serve_checks.sh $<TARGET_FILE:patchwork>)
add_test(NAME Tiles3d.AStaticExportPassesTheSpecChecks
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tiles3d/run_export_checks.sh $<TARGET_FILE:patchwork>)
set_tests_properties(Tiles3d.TheServerPassesTheSpecAbuseAndLoadChecks Tiles3d.AStaticExportPassesTheSpecChecks
                     PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 400)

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
