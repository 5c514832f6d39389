# patchwork::cache: the SQLite tile cache (DESIGN.md §5), what each bake asked for, the bake
# driver (workers and one writer) and decode-or-rebuild, shared by every reader of a cache.
patchwork_add_library(cache
  SOURCES tile_cache.cpp bake_request.cpp bake.cpp cached_tile.cpp
  PUBLIC_HEADERS tile_cache.hpp bake_request.hpp bake.hpp cached_tile.hpp)
target_link_libraries(patchwork_cache PUBLIC patchwork_tile PRIVATE PkgConfig::SQLITE3)
