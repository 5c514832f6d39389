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
  test_support.cpp
)
target_link_libraries(patchwork_tests PRIVATE patchwork_cache patchwork_pathtrace patchwork_stream GTest::gtest_main PkgConfig::STB PkgConfig::SQLITE3)
target_compile_definitions(patchwork_tests PRIVATE
  PATCHWORK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  PATCHWORK_BINARY="$<TARGET_FILE:patchwork>"
  PATCHWORK_VIEWER="$<TARGET_FILE:patchwork-viewer>")
add_dependencies(patchwork_tests patchwork patchwork-viewer)
include(GoogleTest)
gtest_discover_tests(patchwork_tests DISCOVERY_TIMEOUT 60)

# The README's Slurm recipe on a one-node cluster the test starts and stops (tests/slurm).
add_test(NAME Slurm.TheReadmeRecipeBakesCancelsResumesAndMerges
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/test_slurm_bake.sh $<TARGET_FILE:patchwork>)
set_tests_properties(Slurm.TheReadmeRecipeBakesCancelsResumesAndMerges PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600 RUN_SERIAL TRUE)
