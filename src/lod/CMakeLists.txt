# patchwork_lod: levels of detail in one place (DESIGN.md §8) — the selection of a camera's
# quadtree cut, the tiles to draw while some are loading, the stitching of a drawn set, the
# scheduling of restitches as the drawn set changes, the tile streamer and the stitched view of a
# camera (export --view, render). No GL.
patchwork_add_library(lod
  SOURCES lod_selection.cpp lod_stitch.cpp stitch_scheduler.cpp tile_streamer.cpp stitched_view.cpp)
target_link_libraries(patchwork_lod PUBLIC patchwork_tile TBB::tbb)
