# patchwork::tile: the tile pipeline (DESIGN.md §1) — each stage in its own file, build_tile the
# one driver — regions built on oneTBB workers, the tile and its codec (zstd, xxHash), and the
# greedy mesher that mesh-image shares. CGAL is included by triangulate.cpp and greedy_mesher.cpp
# only, through cgal_cdt.hpp.
patchwork_add_library(tile
  SOURCES
    build_context.cpp height_grid.cpp fields.cpp border.cpp point_selection.cpp triangulate.cpp
    greedy_mesher.cpp triangle_scan.cpp adaptive_mesh.cpp color_mapper.cpp shade.cpp face_normal.cpp
    water.cpp terrain_stages.cpp scatter.cpp mesh_error.cpp tile.cpp tile_codec.cpp build_tile.cpp
    region.cpp build_tiles.cpp grid_mesh.cpp image_mesher.cpp
  PUBLIC_HEADERS
    patchwork.hpp build_context.hpp build_tile.hpp region.hpp tile.hpp tile_mesh.hpp instances.hpp tile_codec.hpp)
target_link_libraries(patchwork_tile
  PUBLIC patchwork_world TBB::tbb
  PRIVATE CGAL::CGAL PkgConfig::ZSTD PkgConfig::XXHASH)
