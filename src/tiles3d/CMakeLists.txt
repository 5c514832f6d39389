# patchwork_tiles3d: the world as an OGC 3D Tiles 1.1 tileset (implicit QUADTREE): the mapping
# between implicit and world tiles, boxes, geometric errors, subtree files and tileset.json.
patchwork_add_library(tiles3d
  SOURCES implicit_tileset.cpp)
target_link_libraries(patchwork_tiles3d PUBLIC patchwork_lod patchwork_scene PRIVATE nlohmann_json::nlohmann_json)
