#include "tiles3d/implicit_tileset.hpp"

#include "patchwork/error.hpp"
#include "patchwork/hash.hpp"
#include "lod/lod_world.hpp"
#include "patchwork/scene_file.hpp"
#include "patchwork/world_params.hpp"

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>

namespace patchwork {

namespace {

// Trees stand at most this far above the ground they grow on (the tallest conifer at its
// largest scale is about 16 m); the boxes reach this far above the highest ground.
constexpr double kObjectHeadroomM = 40.0;

// A tree stands in the tile its trunk stands in, and near a border its canopy leans over the
// neighbour's square (by up to 2.6 m, measured over the test exports; canopy radius × the
// largest scale is under 3 m). The boxes the subtrees give (TILE_BOUNDING_BOX) are wider by
// this much, so every tile's volume holds all of its content; the implicit boxes cannot be.
constexpr double kCanopyOverhangM = 4.0;

// Splits a quadtree Morton index into its x (even bits) and y (odd bits) halves, the order
// the spec's availability bitstreams use.
uint64_t even_bits(uint64_t m) {
    uint64_t v = 0;
    for (int b = 0; b < 32; ++b) v |= ((m >> (2 * b)) & 1u) << b;
    return v;
}

// The descendant `levels` below `t` with Morton index `m` among that level's 4^levels tiles.
ImplicitTile descendant(ImplicitTile t, int levels, uint64_t m) {
    return {t.depth + levels, (t.x << levels) + even_bits(m), (t.y << levels) + even_bits(m >> 1)};
}

// One availability object of a subtree: a constant when every bit is equal, else a bitstream
// (bit i in byte i/8, least significant bit first) in its own 8-byte aligned bufferView.
struct Bitstream {
    std::vector<uint8_t> bytes;
    uint64_t bits = 0, ones = 0;
    void push(bool b) {
        if (bits % 8 == 0) bytes.push_back(0);
        if (b) bytes.back() |= static_cast<uint8_t>(1u << (bits % 8)), ++ones;
        ++bits;
    }
};

class SubtreeWriter {
public:
    nlohmann::ordered_json availability(const Bitstream& s) {
        nlohmann::ordered_json a;
        if (s.ones == 0 || s.ones == s.bits) {
            a["constant"] = s.ones == 0 ? 0 : 1;
            return a;
        }
        a["bitstream"] = view(s.bytes.data(), s.bytes.size());
        a["availableCount"] = s.ones;
        return a;
    }
    // An 8-byte aligned bufferView over a copy of `bytes` (little-endian on every machine we
    // build for: x86-64 and arm64); returns its index.
    size_t view(const void* data, size_t bytes) {
        while (binary_.size() % 8) binary_.push_back(0);
        nlohmann::ordered_json v;
        v["buffer"] = 0;
        v["byteOffset"] = binary_.size();
        v["byteLength"] = bytes;
        binary_.insert(binary_.end(), static_cast<const uint8_t*>(data), static_cast<const uint8_t*>(data) + bytes);
        views_.push_back(std::move(v));
        return views_.size() - 1;
    }
    std::vector<uint8_t> file(nlohmann::ordered_json json) {
        while (binary_.size() % 8) binary_.push_back(0);
        if (!views_.empty()) {
            json["buffers"] = nlohmann::ordered_json::array({{{"byteLength", binary_.size()}}});
            json["bufferViews"] = std::move(views_);
        }
        std::string text = json.dump();
        while (text.size() % 8) text.push_back(' ');
        std::vector<uint8_t> out;
        out.reserve(24 + text.size() + binary_.size());
        const auto put = [&](uint64_t v, int bytes) {
            for (int k = 0; k < bytes; ++k) out.push_back(static_cast<uint8_t>(v >> (8 * k)));
        };
        for (const char c : {'s', 'u', 'b', 't'}) out.push_back(static_cast<uint8_t>(c));
        put(1, 4);  // version
        put(text.size(), 8);
        put(binary_.size(), 8);
        out.insert(out.end(), text.begin(), text.end());
        out.insert(out.end(), binary_.begin(), binary_.end());
        return out;
    }

private:
    std::vector<uint8_t> binary_;
    nlohmann::ordered_json views_ = nlohmann::ordered_json::array();
};

bool overlaps(const TileRegion& a, const TileRegion& b) {
    return a.x0 <= b.x1 && b.x0 <= a.x1 && a.z0 <= b.z1 && b.z0 <= a.z1;
}

} // namespace

ImplicitTileset::ImplicitTileset(const Terrain& terrain, int root_level, const TilesetDelivery& delivery)
    : terrain_(terrain), root_level_(root_level), delivery_(delivery) {
    if (root_level < kMinRootLevel || root_level > kMaxRootLevel)
        throw Error("root level " + std::to_string(root_level) + " is outside " + std::to_string(kMinRootLevel) + ".." +
                    std::to_string(kMaxRootLevel));
    coverage_ = {0, root_level - 1, root_region()};

    const LodWorld lw = lod_world(terrain);
    mesh_error_m_ = lw.geometric_error_m;
    for (int d = 1; d <= root_level_; ++d)
        root_error_m_ = std::max(root_error_m_, lw.geometric_error_m[static_cast<size_t>(root_level_ - d)] * std::ldexp(1.0, d));
    const double water = terrain.params().water.level_m;
    z_min_m_ = std::min(lw.height_min_m, water) - 1.0;
    z_max_m_ = std::max(lw.height_max_m, water) + kObjectHeadroomM;
    name_urls();
}

ImplicitTileset::ImplicitTileset(const Terrain& terrain, int root_level, const TilesetCoverage& coverage, const TilesetDelivery& delivery)
    : ImplicitTileset(terrain, root_level, delivery) {
    const TileRegion root = root_region();
    const TileRegion& r = coverage.region;
    if (r.x0 < root.x0 || r.x1 > root.x1 || r.z0 < root.z0 || r.z1 > root.z1)
        throw Error("region " + to_string(r) + " leaves the tileset's root " + to_string(root) + " (root level " +
                    std::to_string(root_level) + "; a larger root level covers more)");
    if (coverage.level_min < 0 || coverage.level_min > coverage.level_max || coverage.level_max > root_level - 1)
        throw Error("levels " + std::to_string(coverage.level_min) + ":" + std::to_string(coverage.level_max) +
                    " are not within 0:" + std::to_string(root_level - 1) + " (the levels under root level " +
                    std::to_string(root_level) + ")");
    coverage_ = coverage;
    name_urls();
}

TileRegion ImplicitTileset::root_region_of(int root_level) {
    const int64_t half = int64_t{1} << (root_level - 1);
    return {-half, half - 1, -half, half - 1};
}

bool ImplicitTileset::in_tree(ImplicitTile t) const {
    if (t.depth < 0 || t.depth > root_level_) return false;
    const uint64_t n = uint64_t{1} << t.depth;
    return t.x < n && t.y < n;
}

TileKey ImplicitTileset::world_key(ImplicitTile t) const {
    const int64_t half = int64_t{1} << (t.depth - 1);
    return {root_level_ - t.depth, static_cast<int64_t>(t.x) - half, half - 1 - static_cast<int64_t>(t.y)};
}

ImplicitTile ImplicitTileset::implicit_tile(TileKey key) const {
    const int depth = root_level_ - key.level;
    const int64_t half = int64_t{1} << (depth - 1);
    return {depth, static_cast<uint64_t>(key.x + half), static_cast<uint64_t>(half - 1 - key.z)};
}

bool ImplicitTileset::tile_available(ImplicitTile t) const {
    if (!in_tree(t) || root_level_ - t.depth < coverage_.level_min) return false;
    if (t.depth == 0) return overlaps(root_region(), coverage_.region);
    const TileKey k = world_key(t);
    const TileCoord lo = k.first_level0();
    const int64_t span = k.span();
    return overlaps({lo.x, lo.x + span - 1, lo.z, lo.z + span - 1}, coverage_.region);
}

bool ImplicitTileset::content_available(ImplicitTile t) const {
    return t.depth >= 1 && root_level_ - t.depth <= coverage_.level_max && tile_available(t);
}

std::vector<uint8_t> ImplicitTileset::subtree_file(ImplicitTile root) const {
    if (!is_subtree_root(root) || !tile_available(root)) throw Error("no subtree at " + describe(*this, root));
    // Every subtree has all kSubtreeLevels levels of bits (the spec fixes the bitstreams'
    // lengths); depths below the deepest level are simply unavailable.
    // Tile metadata: each available tile's box, in the order of its bit in tileAvailability
    // (level by level, Morton order within a level), as the schema in tileset.json declares.
    Bitstream tiles, content, children;
    std::vector<double> boxes;
    for (int l = 0; l < kSubtreeLevels; ++l)
        for (uint64_t m = 0; m < (uint64_t{1} << (2 * l)); ++m) {
            const ImplicitTile t = descendant(root, l, m);
            const bool available = tile_available(t);
            tiles.push(available);
            content.push(available && content_available(t));
            if (!available) continue;
            const std::array<double, 12> b = tile_volume(t);
            boxes.insert(boxes.end(), b.begin(), b.end());
        }
    const bool deeper = root.depth + kSubtreeLevels <= root_level_;
    for (uint64_t m = 0; m < (uint64_t{1} << (2 * kSubtreeLevels)); ++m)
        children.push(deeper && tile_available(descendant(root, kSubtreeLevels, m)));
    SubtreeWriter w;
    nlohmann::ordered_json json;
    json["tileAvailability"] = w.availability(tiles);
    json["contentAvailability"] = nlohmann::ordered_json::array({w.availability(content)});
    json["childSubtreeAvailability"] = w.availability(children);
    nlohmann::ordered_json table;
    table["class"] = "tile";
    table["count"] = boxes.size() / 12;
    table["properties"] = {{"boundingBox", {{"values", w.view(boxes.data(), boxes.size() * sizeof(double))}}}};
    json["propertyTables"] = nlohmann::ordered_json::array({table});
    json["tileMetadata"] = 0;
    return w.file(std::move(json));
}

std::vector<ImplicitTile> ImplicitTileset::content_tiles() const {
    std::vector<ImplicitTile> out;
    for (int level = coverage_.level_max; level >= coverage_.level_min; --level) {
        const TileRegion& r = coverage_.region;
        const int64_t x0 = TileKey::floor_shift(r.x0, level), x1 = TileKey::floor_shift(r.x1, level);
        const int64_t z0 = TileKey::floor_shift(r.z0, level), z1 = TileKey::floor_shift(r.z1, level);
        const size_t first = out.size();
        for (int64_t z = z0; z <= z1; ++z)
            for (int64_t x = x0; x <= x1; ++x) out.push_back(implicit_tile({level, x, z}));
        std::sort(out.begin() + static_cast<std::ptrdiff_t>(first), out.end());
    }
    return out;
}

std::vector<ImplicitTile> ImplicitTileset::subtree_roots() const {
    // Breadth first from the root through child-subtree availability, as a client finds them.
    std::vector<ImplicitTile> out;
    if (tile_available({0, 0, 0})) out.push_back({0, 0, 0});
    for (size_t k = 0; k < out.size(); ++k) {
        const ImplicitTile r = out[k];
        if (r.depth + kSubtreeLevels > root_level_) continue;
        for (uint64_t m = 0; m < (uint64_t{1} << (2 * kSubtreeLevels)); ++m) {
            const ImplicitTile c = descendant(r, kSubtreeLevels, m);
            if (tile_available(c)) out.push_back(c);
        }
    }
    std::sort(out.begin(), out.end());
    return out;
}

double ImplicitTileset::geometric_error(int depth) const { return std::ldexp(root_error_m_, -depth); }

std::array<double, 12> ImplicitTileset::bounding_box(ImplicitTile t) const {
    // World square of the tile, then (X, Z) -> tileset (X, -Z); heights are the tileset's z.
    const double s = terrain_.params().tile.size_m;
    const double half_root = std::ldexp(s, root_level_ - 1);
    const double edge = std::ldexp(s, root_level_ - t.depth);
    const double cx = -half_root + (static_cast<double>(t.x) + 0.5) * edge;
    const double cy = -half_root + (static_cast<double>(t.y) + 0.5) * edge;
    const double h = 0.5 * edge;
    const double cz = 0.5 * (z_min_m_ + z_max_m_), hz = 0.5 * (z_max_m_ - z_min_m_);
    return {cx, cy, cz, h, 0, 0, 0, h, 0, 0, 0, hz};
}

std::array<double, 12> ImplicitTileset::tile_volume(ImplicitTile t) const {
    std::array<double, 12> b = bounding_box(t);
    b[3] += kCanopyOverhangM;
    b[7] += kCanopyOverhangM;
    return b;
}

TileGlbOptions ImplicitTileset::content_options(int level, TileCompression c) const {
    TileGlbOptions o;
    o.skirt_depth_m = 4.0 * mesh_error_m_[static_cast<size_t>(level)] + 2.0;
    o.skirt_floor_m = z_min_m_;
    o.compression = c;
    o.height_min_m = z_min_m_;
    o.height_max_m = z_max_m_;
    return o;
}

// The ids of content_id and subtree_id, made once (a server routes every request by them).
void ImplicitTileset::name_urls() {
    const std::string prefix = hash_hex(params_hash(terrain_.params())) + "-g" + std::to_string(kGeneratorVersion) + "-r" + std::to_string(root_level_) + "-";
    content_ids_ = {prefix + encoding_name(TileCompression::Meshopt), prefix + encoding_name(TileCompression::None)};
    const bool all = coverage_.region == root_region() && coverage_.level_min == 0 && coverage_.level_max == root_level_ - 1;
    const int64_t bounds[6] = {coverage_.region.x0, coverage_.region.x1, coverage_.region.z0, coverage_.region.z1, coverage_.level_min,
                               coverage_.level_max};
    subtree_id_ = prefix + (all ? std::string("all") : hash_hex(hash_bytes(bounds, sizeof bounds)));
}

namespace {

std::string implicit_path(const char* folder, const std::string& id, ImplicitTile t, const char* ext) {
    return std::string(folder) + "/" + id + "/" + std::to_string(t.depth) + "/" + std::to_string(t.x) + "/" + std::to_string(t.y) + ext;
}

} // namespace

std::string ImplicitTileset::content_path(ImplicitTile t, TileCompression c) const { return implicit_path("tiles", content_id(c), t, ".glb"); }

std::string ImplicitTileset::subtree_path(ImplicitTile root) const { return implicit_path("subtrees", subtree_id(), root, ".subtree"); }

std::string ImplicitTileset::tileset_json() const {
    using json = nlohmann::ordered_json;
    const WorldParams& p = terrain_.params();
    const LodWorld lw = lod_world(terrain_);

    // A starting view like the native viewer's: 80 m above the ground near the origin, looking
    // out over the land and slightly down.
    const double sx = 128.0, sz = 128.0;
    const double ground = terrain_.height_at_m(sx, sz);
    const double eye_y = std::max(ground, p.water.level_m) + 80.0;
    const glm::dvec3 eye(sx, eye_y, sz), forward(0.80, -0.25, 0.55);
    const glm::dvec3 look = eye + 300.0 * glm::normalize(forward);
    const glm::dvec3 to_sun = -glm::normalize(glm::dvec3(SceneFile::Sun{}.direction));

    json extras;
    extras["world_hash"] = hash_hex(params_hash(p));
    extras["generator_version"] = kGeneratorVersion;
    extras["root_level"] = root_level_;
    extras["level_min"] = coverage_.level_min;
    extras["level_max"] = coverage_.level_max;
    // The level-0 tiles covered, inclusive: a viewer asks for no tile outside them.
    const TileRegion& r = coverage_.region;
    extras["region"] = {{"x0", r.x0}, {"x1", r.x1}, {"z0", r.z0}, {"z1", r.z1}};
    extras["tile_size_m"] = p.tile.size_m;
    extras["sea_level_m"] = p.water.level_m;
    extras["height_min_m"] = lw.height_min_m;
    extras["height_max_m"] = lw.height_max_m;
    extras["sun_direction"] = {to_sun.x, to_sun.y, to_sun.z};
    extras["camera"] = {{"position", {eye.x, eye.y, eye.z}}, {"look_at", {look.x, look.y, look.z}}};
    extras["view_distance_m"] = 30000.0;
    extras["frame"] = "world metres, y up; tileset frame (x, -z, y)";
    if (const auto& g = delivery_.georeference)
        extras["georeference"] = {{"latitude_deg", g->latitude_deg}, {"longitude_deg", g->longitude_deg}, {"height_m", g->height_m},
                                  {"frame", "the root transform is east-north-up at this point (WGS84)"}};
    else
        extras["georeference"] = nullptr;

    json root;
    const std::array<double, 12> box = bounding_box({0, 0, 0});
    root["boundingVolume"] = {{"box", box}};
    root["geometricError"] = root_error_m_;
    root["refine"] = "REPLACE";
    if (delivery_.georeference) root["transform"] = east_north_up_to_ecef(*delivery_.georeference);
    root["content"] = {{"uri", "tiles/" + content_id(delivery_.compression) + "/{level}/{x}/{y}.glb"}};
    root["implicitTiling"] = {{"subdivisionScheme", "QUADTREE"},
                              {"subtreeLevels", kSubtreeLevels},
                              {"availableLevels", available_levels()},
                              {"subtrees", {{"uri", "subtrees/" + subtree_id() + "/{level}/{x}/{y}.subtree"}}}};

    // The class of the subtrees' tile metadata: each tile's volume (TILE_BOUNDING_BOX), which
    // replaces its implicit box (see tile_volume).
    json box_property = {{"type", "SCALAR"}, {"componentType", "FLOAT64"}, {"array", true}, {"count", 12},
                         {"semantic", "TILE_BOUNDING_BOX"}};
    json schema = {{"id", "patchwork"}, {"classes", {{"tile", {{"properties", {{"boundingBox", box_property}}}}}}}};

    json t;
    t["asset"] = {{"version", "1.1"}, {"generator", "Patchwork"}, {"extras", {{"patchwork", extras}}}};
    t["schema"] = std::move(schema);
    t["geometricError"] = 2.0 * root_error_m_;
    t["root"] = std::move(root);
    return t.dump(1) + "\n";
}

std::string describe(const ImplicitTileset& tileset, ImplicitTile t) {
    std::string s = std::to_string(t.depth) + "/" + std::to_string(t.x) + "/" + std::to_string(t.y);
    if (t.depth < 1 || !tileset.in_tree(t)) return s;
    std::string d = describe(tileset.world_key(t));
    d.append(" (").append(s).append(")");
    return d;
}

} // namespace patchwork
