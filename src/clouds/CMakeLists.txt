# patchwork::clouds: low-poly cloud meshes made with OpenVDB (cloud_model.cpp is the only file
# that includes it) and the sky's clouds to the horizon, from the tiles' placement rule.
patchwork_add_library(clouds
  SOURCES cloud_model.cpp cloud_sky.cpp
  PUBLIC_HEADERS cloud_model.hpp cloud_sky.hpp)
target_link_libraries(patchwork_clouds PUBLIC patchwork_tile PRIVATE OpenVDB::openvdb)
