# patchwork_serve: `patchwork serve` — the router (a pure function, fuzzed), the tile source
# (memory cache, tile cache readers, bounded generation queue with a per-client cap, one
# write-back thread), the HTTP/1.1 connection as a state machine without a socket, the
# event-driven listener (Boost.Asio, with Boost.Beast's parser: header-only, from Debian's
# libboost-dev) and the server that joins them, with its access log, metrics and the ground's
# heights.
patchwork_add_library(serve
  SOURCES request_path.cpp http_message.cpp http_connection.cpp http_listener.cpp access_log.cpp static_answers.cpp ground_heights.cpp tile_source.cpp
          tile_server.cpp)
target_link_libraries(patchwork_serve PUBLIC patchwork_tiles3d patchwork_cache PRIVATE Boost::headers Threads::Threads)
