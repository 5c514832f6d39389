# patchwork_tiles3d: the world as an OGC 3D Tiles 1.1 tileset (implicit QUADTREE): the mapping
# between implicit and world tiles, boxes, geometric errors, subtree files, the URLs that name
# their bytes, the georeference, tileset.json, and gzip for what is served or exported beside it.
patchwork_add_library(tiles3d
  SOURCES georeference.cpp gzip.cpp implicit_tileset.cpp)
target_link_libraries(patchwork_tiles3d PUBLIC patchwork_lod patchwork_scene PRIVATE nlohmann_json::nlohmann_json ZLIB::ZLIB)
