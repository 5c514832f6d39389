// Tile: the output of build_tile, and its canonical encoding and content hash.
#pragma once

#include "patchwork/build_context.hpp"
#include "patchwork/instances.hpp"
#include "patchwork/tile_coord.hpp"
#include "patchwork/tile_mesh.hpp"

#include <array>
#include <span>
#include <cstdint>
#include <vector>

namespace patchwork {

/// Figures about one build. Not part of the content hash (times vary from run to run).
struct TileStats {
    uint32_t vertices = 0;
    uint32_t triangles = 0;
    uint32_t border_vertices = 0;
    uint32_t water_triangles = 0;
    uint32_t fields = 0;           ///< distinct farmland fields painted on this tile
    uint32_t hedgerow_trees = 0;   ///< objects owned by this tile, by kind
    uint32_t trees = 0;            ///< scattered trees, round and conifer
    uint32_t sheep = 0;
    uint32_t clouds = 0;
    double max_error_m = 0.0;      ///< vertical error of the terrain mesh over all samples
    double rms_error_m = 0.0;
    double height_min_m = 0.0;     ///< height range of the tile's samples
    double height_max_m = 0.0;
    double max_error_bound_m = 0.0;  ///< the adaptive mesher's bound (0 in paper mode)
    bool budget_reached = false;     ///< adaptive: max_triangles stopped it before the bound was met
    std::array<double, kStageCount> stage_ms{};  ///< when built with BuildContext::timing
};

struct Tile {
    TileKey key;
    double size_m = 0.0;  ///< the tile's edge (tile.size_m × 2^level); its origin is (key.x*size_m, 0, key.z*size_m)
    TileMesh terrain;     ///< flat-shaded terrain; border chain first
    TileMesh water;       ///< water quads at the water level (may be empty)
    Instances objects;    ///< trees and sheep whose anchors lie in this tile
    TileStats stats;

    /// The canonical little-endian encoding of everything that is tile content: key, size,
    /// both meshes (with the border's coarse heights) and the objects, bit for bit (not the
    /// stats).
    std::vector<uint8_t> canonical_encoding() const;

    /// The cache's form of the same content (tile_codec.hpp): the canonical layout less each
    /// mesh's face normals where all of them are face_normal() of their triangles (the
    /// generator's always are; the decoder recomputes them bit for bit), and with 16-bit indices
    /// where a mesh has at most 65536 vertices. from_compact(compact_encoding()) has this tile's
    /// canonical encoding, whatever the tile holds. About 55% of the canonical size.
    std::vector<uint8_t> compact_encoding() const;

    /// hash_bytes of the canonical encoding: equal tiles have equal hashes on every machine.
    uint64_t content_hash() const;

    /// Fills the counts in `stats` (vertices, triangles, objects by kind) from the contents.
    void count_contents();

    /// Parses a canonical encoding back into a tile (stats: the counts only). Every length and
    /// index is checked against the buffer: malformed bytes throw patchwork::Error, never read
    /// past the end.
    static Tile from_canonical(std::span<const uint8_t> bytes);

    /// Parses a compact encoding, with the same checks.
    static Tile from_compact(std::span<const uint8_t> bytes);
};

} // namespace patchwork
