# patchwork_serve: `patchwork serve` — the router (a pure function, fuzzed), the tile source
# (memory cache, tile cache, bounded generation queue, one write-back thread) and the HTTP server
# (cpp-httplib: Debian's compiled library, whose pkg-config flags must match its build).
patchwork_add_library(serve
  SOURCES request_path.cpp tile_source.cpp tile_server.cpp)
target_link_libraries(patchwork_serve PUBLIC patchwork_tiles3d patchwork_cache PRIVATE PkgConfig::HTTPLIB)
