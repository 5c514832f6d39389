# patchwork::world: the world parameters (TOML), gradient noise and fBm, the height function
# h(x, z) with its vectorised shape kernel, and the global field map. toml++ in one file.
patchwork_add_library(world
  SOURCES world_params.cpp world_params_toml.cpp noise.cpp shape_kernel.cpp terrain.cpp field_map.cpp
  PUBLIC_HEADERS world_params.hpp tile_coord.hpp noise.hpp terrain.hpp)
target_link_libraries(patchwork_world PUBLIC patchwork_core PRIVATE tomlplusplus::tomlplusplus)
