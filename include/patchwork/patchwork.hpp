// Patchwork's generator API in one header (the CMake target patchwork::generator):
//
//   #include <patchwork/patchwork.hpp>
//
//   patchwork::WorldParams params;                       // the default world (world_params.hpp)
//   const patchwork::Terrain terrain(params);            // microseconds; share it across threads
//   patchwork::BuildContext ctx;                         // one per thread
//   patchwork::Tile tile = patchwork::build_tile(terrain, patchwork::TileKey{0, 3, -2}, ctx);
//   uint64_t h = tile.content_hash();                    // the same bits on every machine
//   std::vector<uint8_t> row = patchwork::encode_tile(tile);   // the cache's stored form
//
// What each header holds:
//   world_params.hpp  every world parameter with its unit and range; TOML load, validation, hash
//   tile_coord.hpp    TileCoord, TileKey (level, x, z) and their ranges
//   terrain.hpp       the height function h(x, z) and its bounds
//   build_tile.hpp    build_tile: one tile of the world, deterministic, thread-safe
//   region.hpp        regions of tiles and building many tiles on oneTBB workers
//   tile.hpp          the tile: terrain and water meshes, trees, sheep, clouds, figures
//   tile_codec.hpp    encode_tile / decode_tile: versioned, compressed, checksummed
//   hash.hpp          the counter-based hash and content hashes
//   error.hpp         patchwork::Error, thrown for bad input with a message naming it
//
// Units: metres, y up; a level-0 tile is WorldParams::tile.size_m wide. Tile content does not
// depend on the consumer's compiler or flags (FMA contraction, -O0, clang): nothing that decides
// it is inline in these headers.
#pragma once

#include "patchwork/build_context.hpp"
#include "patchwork/build_tile.hpp"
#include "patchwork/error.hpp"
#include "patchwork/hash.hpp"
#include "patchwork/instances.hpp"
#include "patchwork/region.hpp"
#include "patchwork/terrain.hpp"
#include "patchwork/tile.hpp"
#include "patchwork/tile_codec.hpp"
#include "patchwork/tile_coord.hpp"
#include "patchwork/tile_mesh.hpp"
#include "patchwork/world_params.hpp"
