// The world as an OGC 3D Tiles 1.1 tileset with implicit tiling (QUADTREE): the layout that
// `patchwork serve` answers and `export --format 3dtiles` writes.
//
//   tileset.json                               the root, its box, the implicit tiling, the URI templates
//   subtrees/{subtree id}/{level}/{x}/{y}.subtree   availability, kSubtreeLevels levels per file
//   tiles/{content id}/{level}/{x}/{y}.glb     one tile's content (tile_glb.hpp)
//
// URLs name their bytes, so a client or a cache may keep them for good (`immutable`): the
// content id is the world hash, the generator version, the root level, the compression and the
// GLB encoding's version (f7d35d52578bfc82-g2-r9-meshopt4); the subtree id has the world hash,
// the generator version, the root level and what is available ("all", or a hash of the region
// and levels). Another world, version or encoding is another URL.
//
// The root is the square of 2^K × 2^K level-0 tiles centred on the world origin (K = the root
// level). It is not one of the world's tiles (those are aligned to 2^K, the root is not), so it
// has no content: implicit depth d ≥ 1 is world level K − d, and implicit tile (d, x, y) is the
// world tile x_w = x − 2^(d−1), z_w = 2^(d−1) − 1 − y.
//
// Frames. 3D Tiles is z-up and glTF y-up; the spec has clients turn glTF content by +90° about
// x, so a glTF point (X, Y, Z) sits at (X, −Z, Y) in the tileset frame. The boxes are written in
// that frame: the tileset's +y axis is the world's −z, which is why y counts the other way from
// z_w. Without a georeference no transform sits on the root and a globe client puts the world
// at the Earth's centre; with one, the root's transform is the east-north-up frame of that
// point (georeference.hpp). Implicit tiles below the root have none of their own.
//
// Volumes. The implicit boxes subdivide the root exactly, but a tree near a tile's border leans
// over it, so the subtree files give every tile a box 4 m wider (tile metadata with the
// TILE_BOUNDING_BOX semantic, declared by the tileset's schema), which holds all its content.
//
// Geometric error. Implicit tiling fixes each depth's error at the root's / 2^d. The root's is
// the smallest value that keeps every level's claim at or above its mesh error bound
// (lod_world.hpp), so a client never draws a level coarser than its bound allows; with the
// default lod.error_growth = 2 every level's claim equals its bound exactly.
#pragma once

#include "tiles3d/georeference.hpp"

#include "patchwork/region.hpp"
#include "patchwork/terrain.hpp"
#include "patchwork/tile_coord.hpp"
#include "patchwork/tile_glb.hpp"

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace patchwork {

/// A tile of the implicit quadtree: `depth` levels below the root, x and y in [0, 2^depth).
struct ImplicitTile {
    int depth = 0;
    uint64_t x = 0;
    uint64_t y = 0;
    friend auto operator<=>(const ImplicitTile&, const ImplicitTile&) = default;
};

/// The part of the world a tileset offers: every tile of levels [level_min, level_max] that
/// overlaps `region` (level-0 tiles).
struct TilesetCoverage {
    int level_min = 0;
    int level_max = 0;
    TileRegion region;
};

/// How the tileset is delivered: its tiles' compression (the one tileset.json names; a server
/// answers both at their own URLs) and where on the globe it sits.
struct TilesetDelivery {
    TileCompression compression = TileCompression::Meshopt;
    std::optional<Georeference> georeference;
};

class ImplicitTileset {
public:
    /// Levels per subtree file.
    static constexpr int kSubtreeLevels = 5;
    /// Root levels: the root spans 2^K level-0 tiles, so its children are level-(K−1) tiles,
    /// which exist for K − 1 ≤ kMaxLevel.
    static constexpr int kMinRootLevel = 1;
    static constexpr int kMaxRootLevel = kMaxLevel + 1;
    /// 512 level-0 tiles across: 131 km with the default 256 m tiles.
    static constexpr int kDefaultRootLevel = 9;

    /// Every tile of every level under the root (serve). Throws patchwork::Error when
    /// root_level is outside [kMinRootLevel, kMaxRootLevel].
    ImplicitTileset(const Terrain& terrain, int root_level, const TilesetDelivery& delivery = {});
    /// Only `coverage`: throws patchwork::Error naming the problem when the region leaves the
    /// root or the levels are not within [0, root_level − 1].
    ImplicitTileset(const Terrain& terrain, int root_level, const TilesetCoverage& coverage, const TilesetDelivery& delivery = {});

    int root_level() const { return root_level_; }
    /// Depths 0..K.
    int available_levels() const { return root_level_ + 1; }
    const TilesetCoverage& coverage() const { return coverage_; }
    const TilesetDelivery& delivery() const { return delivery_; }
    /// The level-0 tiles under the root: [−2^(K−1), 2^(K−1) − 1] along each axis.
    TileRegion root_region() const { return root_region_of(root_level_); }
    /// The same for root level `root_level` (in [kMinRootLevel, kMaxRootLevel]), without a tileset.
    static TileRegion root_region_of(int root_level);

    /// Whether (depth, x, y) names a tile under the root at all.
    bool in_tree(ImplicitTile t) const;
    /// The world tile of `t` (depth in [1, K]).
    TileKey world_key(ImplicitTile t) const;
    /// The implicit tile of world tile `key`; key must lie under the root.
    ImplicitTile implicit_tile(TileKey key) const;

    /// Availability as the subtree files state it: a tile is available when its level is at
    /// least level_min and it overlaps the region (so every ancestor of a content tile is
    /// available too, as the spec requires); it has content when it is also a world tile
    /// (depth ≥ 1) of level at most level_max.
    bool tile_available(ImplicitTile t) const;
    bool content_available(ImplicitTile t) const;

    /// Whether `t` is the root of a subtree file (depth a multiple of kSubtreeLevels).
    bool is_subtree_root(ImplicitTile t) const { return in_tree(t) && t.depth % kSubtreeLevels == 0; }
    /// The subtree file rooted at `root` (is_subtree_root and tile_available), in the binary
    /// .subtree format (magic "subt", version 1).
    std::vector<uint8_t> subtree_file(ImplicitTile root) const;

    /// Every content tile, ascending by (depth, x, y); for exports (the coverage is bounded).
    std::vector<ImplicitTile> content_tiles() const;
    /// Every subtree root whose tile is available, ascending.
    std::vector<ImplicitTile> subtree_roots() const;

    /// The geometric error clients will assign to depth d: the root's / 2^d.
    double geometric_error(int depth) const;
    /// The world the tileset shows (outlives it, as the constructor requires).
    const Terrain& terrain() const { return terrain_; }
    /// The implicit box (center, then the x, y and z half-axes; tileset frame) of `t`: the
    /// root's, subdivided.
    std::array<double, 12> bounding_box(ImplicitTile t) const;
    /// The volume the subtree files give `t` (tile metadata, semantic TILE_BOUNDING_BOX), which
    /// replaces the implicit box: 4 m wider on each side, since trees near a border lean over
    /// it. Every tile's content lies inside it.
    std::array<double, 12> tile_volume(ImplicitTile t) const;

    /// How a level-`level` tile's GLB is written with compression `c`: skirts four times the
    /// level's mesh error bound deep plus 2 m (neighbouring levels' borders part by about their
    /// mesh bounds plus the detail the coarser one filters out), never below the boxes' floor;
    /// the boxes' heights as the quantization grid's range. A function of the world, the level
    /// and `c` only.
    TileGlbOptions content_options(int level, TileCompression c) const;
    TileGlbOptions content_options(int level) const { return content_options(level, delivery_.compression); }

    /// The content id of compression `c` ("f7d35d52578bfc82-g2-r9-meshopt4"), and the subtree
    /// id ("f7d35d52578bfc82-g2-r9-all"): the URL segments that name the bytes.
    /// Made once: the router compares every request's against them.
    const std::string& content_id(TileCompression c) const { return c == TileCompression::Meshopt ? content_ids_[0] : content_ids_[1]; }
    const std::string& subtree_id() const { return subtree_id_; }
    /// A tile's content path and a subtree's path, relative to tileset.json
    /// ("tiles/{content id}/d/x/y.glb", "subtrees/{subtree id}/d/x/y.subtree").
    std::string content_path(ImplicitTile t, TileCompression c) const;
    std::string subtree_path(ImplicitTile root) const;

    /// tileset.json: the implicit root (with the georeference's transform), and
    /// asset.extras.patchwork with what a viewer needs (world hash, tile size, heights, the sun,
    /// a starting camera in world metres, y up; the georeference, or null).
    std::string tileset_json() const;

private:
    const Terrain& terrain_;
    int root_level_ = kDefaultRootLevel;
    TilesetCoverage coverage_;
    TilesetDelivery delivery_;
    double root_error_m_ = 0.0;
    std::array<double, kMaxLevel + 1> mesh_error_m_{};  // each level's mesh error bound (lod_world)
    std::array<std::string, 2> content_ids_;            // meshopt, none (name_urls)
    std::string subtree_id_;
    void name_urls();
    double z_min_m_ = 0.0, z_max_m_ = 0.0;  // the boxes' vertical extent (world heights)
};

/// "L<level> (x, z)" of the world tile and "d/x/y" of the implicit one, for messages.
std::string describe(const ImplicitTileset& tileset, ImplicitTile t);

} // namespace patchwork
