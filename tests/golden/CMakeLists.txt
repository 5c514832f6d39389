# patchwork-golden: the checked-in content hashes (tile_hashes.txt), checked by CTest on this
# machine and by scripts/golden-arm64.sh under qemu-user on arm64.
patchwork_add_executable(patchwork-golden golden_hashes.cpp)
target_link_libraries(patchwork-golden PRIVATE patchwork_generator)
if(PATCHWORK_BUILD_TESTS)
  add_test(NAME GoldenHashes.EveryTileMatchesTheCheckedInTable
           COMMAND patchwork-golden --check ${CMAKE_CURRENT_SOURCE_DIR}/tile_hashes.txt)
endif()
