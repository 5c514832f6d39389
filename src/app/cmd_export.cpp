// patchwork export: a region of tiles as OBJ/MTL files.
#include "app/commands.hpp"
#include "app/delivery_options.hpp"
#include "app/export_3dtiles.hpp"
#include "lod/stitched_view.hpp"

#include "patchwork/atomic_file.hpp"
#include "patchwork/cloud_model.hpp"
#include "patchwork/gltf_scene.hpp"
#include "tiles3d/implicit_tileset.hpp"
#include "patchwork/models.hpp"
#include "patchwork/obj.hpp"
#include "patchwork/region.hpp"
#include "patchwork/scene_file.hpp"

#include <cinttypes>
#include <cmath>
#include <fstream>
#include <cstdio>
#include <filesystem>
#include <memory>

namespace patchwork::cli {

namespace {

constexpr uint64_t kMaxExportTiles = 4096;

struct ObjPair {
    std::unique_ptr<AtomicFile> obj, mtl;
    ObjWriteResult result;
};

// Every file of an export appears together or not at all (AtomicFile::commit_all).
void commit_outputs(std::vector<ObjPair>& outputs, AtomicFile& index) {
    std::vector<AtomicFile*> files;
    for (ObjPair& p : outputs) files.push_back(p.obj.get()), files.push_back(p.mtl.get());
    files.push_back(&index);
    AtomicFile::commit_all(files);
}

ObjPair write_pair(const std::filesystem::path& dir, const std::string& stem, std::span<const PlacedMesh> meshes, bool glossy) {
    ObjPair p;
    p.obj = std::make_unique<AtomicFile>((dir / (stem + ".obj")).string());
    p.mtl = std::make_unique<AtomicFile>((dir / (stem + ".mtl")).string());
    ObjWriteOptions opt;
    opt.mtl_file_name = stem + ".mtl";
    opt.material_prefix = glossy ? "water_" : "c_";
    opt.glossy = glossy;
    p.result = write_obj(p.obj->stream(), p.mtl->stream(), meshes, opt);
    return p;
}

// export --view: the level-of-detail cut for a camera, each tile stitched to its neighbours
// exactly as the viewer draws it, one OBJ per tile in metres relative to the camera's x, z.
// What the view export was asked for.
struct ViewExport {
    LodView view;
    glm::dvec3 look_at{0.0};
    glm::ivec2 size{1280, 720};
    std::filesystem::path dir;
    int threads = 0;
};

int export_view(const ViewExport& e, const WorldParams& params) {
    LodView view = e.view;
    const glm::dvec3 look_at = e.look_at;
    const glm::ivec2 size = e.size;
    const std::filesystem::path& dir = e.dir;
    const int threads = e.threads;
    view.direction = look_at - view.camera;
    if (!(glm::length(view.direction) > 0.0)) throw UsageError("--look-at must differ from --view");
    view.viewport_height_px = size.y;
    view.aspect = static_cast<double>(size.x) / size.y;
    check_in_world("view", view.camera, params.tile.size_m);
    check_in_world("look-at", look_at, params.tile.size_m);
    const Terrain terrain(params);
    // The camera must be above the ground it stands on.
    {
        const double ground = terrain.height_at_m(view.camera.x, view.camera.z);
        if (view.camera.y < ground)
            throw UsageError("--view: the camera is below the ground (" + std::to_string(ground) + " m there)");
    }
    const StitchedView sv = build_stitched_view(params, terrain, view, kMaxExportTiles, "export writes", threads);
    OutputDirectory out_dir(dir);
    const LodCut& cut = sv.cut;
    const std::vector<Tile>& tiles = sv.tiles;
    const std::vector<TileMesh>& drawn = sv.drawn;
    const StitchReport& report = sv.report;

    std::vector<ObjPair> outputs;
    size_t triangles = 0;
    for (size_t k = 0; k < tiles.size(); ++k) {
        const Tile& t = tiles[k];
        const glm::dvec3 offset(static_cast<double>(t.key.x) * t.size_m - view.camera.x, 0.0,
                                static_cast<double>(t.key.z) * t.size_m - view.camera.z);
        const PlacedMesh terrain_mesh{&drawn[k], offset};
        outputs.push_back(write_pair(dir, "tile_L" + std::to_string(t.key.level) + "_" + std::to_string(t.key.x) + "_" + std::to_string(t.key.z),
                                     {&terrain_mesh, 1}, false));
        triangles += drawn[k].triangle_count();
    }
    AtomicFile selection((dir / "selection.json").string());
    {
        std::ostream& o = selection.stream();
        o.precision(17);
        o << "{\n  \"camera\": [" << view.camera.x << ", " << view.camera.y << ", " << view.camera.z << "],\n"
          << "  \"look_at\": [" << look_at.x << ", " << look_at.y << ", " << look_at.z << "],\n"
          << "  \"fov_deg\": " << view.fov_y_deg << ",\n  \"size\": [" << size.x << ", " << size.y << "],\n"
          << "  \"pixel_error\": " << view.pixel_error << ",\n  \"view_distance_m\": " << view.view_distance_m << ",\n"
          << "  \"positions\": \"metres; x and z relative to the camera's x and z, y as in the world\",\n  \"tiles\": [";
        for (size_t k = 0; k < tiles.size(); ++k)
            o << (k ? ",\n" : "\n") << "    {\"level\": " << tiles[k].key.level << ", \"x\": " << tiles[k].key.x << ", \"z\": "
              << tiles[k].key.z << ", \"triangles\": " << drawn[k].triangle_count() << ", \"visible\": "
              << (cut.tiles[k].visible ? "true" : "false") << "}";
        o << "\n  ]\n}\n";
    }
    commit_outputs(outputs, selection);
    out_dir.keep();
    int levels_lo = kMaxLevel, levels_hi = 0;
    for (const Tile& t : tiles) levels_lo = std::min(levels_lo, t.key.level), levels_hi = std::max(levels_hi, t.key.level);
    std::printf("exported the view's %zu tiles (levels %d..%d, %zu triangles as drawn; %" PRIu64 " border vertices lowered, %" PRIu64
                " inserted) of world %016" PRIx64 "\n",
                tiles.size(), levels_lo, levels_hi, triangles, report.vertices_lowered, report.vertices_inserted, params_hash(params));
    std::printf("wrote %zu files to %s\n", outputs.size() * 2 + 1, std::filesystem::absolute(dir).string().c_str());
    return 0;
}

// The options each format, and --view, take.
void check_export_options(const CommandLine& cl, const std::string& format, bool per_tile) {
    if (cl.given("instancing") && format != "gltf") throw UsageError("--instancing applies to --format gltf only");
    if (cl.given("quantize") && format != "gltf") throw UsageError("--quantize applies to --format gltf only");
    if (cl.given("compression") && format == "obj") throw UsageError("--compression applies to --format gltf and 3dtiles only");
    if (format == "3dtiles") {
        for (const char* other : {"per-tile", "view"})
            if (cl.given(other)) throw UsageError(std::string("--") + other + " does not apply to --format 3dtiles");
    } else {
        for (const char* tileset_only : {"levels", "root-level", "no-viewer", "georeference", "gzip", "shard", "from-cache", "quiet"})
            if (cl.given(tileset_only)) throw UsageError(std::string("--") + tileset_only + " applies to --format 3dtiles only");
    }
    if (cl.given("view")) {
        if (cl.given("region")) throw UsageError("--view and --region exclude each other");
        if (!per_tile) throw UsageError("--view writes one file per tile: add --per-tile");
        if (format != "obj") throw UsageError("--view writes OBJ files only");
        if (!cl.given("look-at")) throw UsageError("'export' needs --look-at");
    } else {
        for (const char* view_only : {"look-at", "fov", "size", "pixel-error", "view-distance"})
            if (cl.given(view_only)) throw UsageError(std::string("--") + view_only + " applies to --view exports only");
        if (!cl.given("region")) throw UsageError("'export' needs --region");
    }
}

// Offsets of the tiles from the region's minimum corner, metres.
glm::dvec3 offset_in(const TileRegion& region, const Tile& t) {
    return glm::dvec3(static_cast<double>(t.key.x - region.x0) * t.size_m, 0.0, static_cast<double>(t.key.z - region.z0) * t.size_m);
}

void export_gltf(const std::vector<Tile>& tiles, const TileRegion& region, const std::filesystem::path& dir, GltfInstancing instancing,
                 bool quantize, TileCompression compression, const WorldParams& params, size_t triangles, size_t objects) {
    AtomicFile glb((dir / "scene.glb").string());
    const GltfSummary g = write_scene_glb(glb.stream(), tiles, region, instancing, quantize,
                                          [](uint32_t variant) { return make_cloud(variant); }, compression);
    glb.commit();
    std::printf("exported %" PRIu64 " tiles (%zu terrain triangles, %zu objects) of world %016" PRIx64 "\n",
                region.tile_count(), triangles, objects, params_hash(params));
    std::printf("  %s  (%zu meshes, %zu nodes, %zu instances, %zu triangles)\n", glb.path().c_str(), g.meshes, g.nodes,
                g.instances, g.triangles);
    std::printf("wrote 1 file to %s\n", std::filesystem::absolute(dir).string().c_str());
}

// The terrain and water as OBJ/MTL pairs: one for the region, or one per tile.
std::vector<ObjPair> mesh_outputs(const std::vector<Tile>& tiles, const TileRegion& region, const std::filesystem::path& dir, bool per_tile) {
    std::vector<ObjPair> outputs;
    if (per_tile) {
        for (const Tile& t : tiles) {
            const std::string suffix = std::to_string(t.key.x) + "_" + std::to_string(t.key.z);
            const PlacedMesh terrain{&t.terrain, offset_in(region, t)};
            outputs.push_back(write_pair(dir, "tile_" + suffix, {&terrain, 1}, false));
            if (!t.water.positions.empty()) {
                const PlacedMesh water{&t.water, offset_in(region, t)};
                outputs.push_back(write_pair(dir, "water_" + suffix, {&water, 1}, true));
            }
        }
        return outputs;
    }
    std::vector<PlacedMesh> terrain, water;
    for (const Tile& t : tiles) {
        terrain.push_back({&t.terrain, offset_in(region, t)});
        water.push_back({&t.water, offset_in(region, t)});
    }
    outputs.push_back(write_pair(dir, "heightfield", terrain, false));
    outputs.push_back(write_pair(dir, "water", water, true));
    return outputs;
}

// The placed objects: `scene` (the paper's SceneFile) gets every tree, sheep and cloud, and the
// models it names are written under models/ (one per kind, one per cloud shape) into `outputs`.
void scene_outputs(const std::vector<Tile>& tiles, const TileRegion& region, const std::filesystem::path& dir, SceneFile& scene,
                   std::vector<ObjPair>& outputs) {
    std::vector<TileMesh> model_meshes;
    std::vector<std::pair<std::string, size_t>> model_files;  // file stem, index into model_meshes
    for (int k = 0; k < static_cast<int>(ModelKind::Cloud); ++k) {
        const ModelKind kind = static_cast<ModelKind>(k);
        scene.add_model(model_name(kind), std::string("models/") + model_name(kind) + ".obj");
        model_meshes.push_back(make_model(kind));
        model_files.emplace_back(std::string("models/") + model_name(kind), model_meshes.size() - 1);
    }
    for (const Tile& t : tiles)
        for (const Instance& i : t.objects.items) {
            const glm::dvec3 p = offset_in(region, t) + glm::dvec3(i.position);
            const glm::quat r = instance_rotation(i);
            if (i.kind == ModelKind::Sheep) scene.add_sheep(p, r, i.scale);
            else if (i.kind == ModelKind::Cloud) {
                const std::string name = "cloud_" + std::to_string(i.variant);
                scene.add_model(name, "models/" + name + ".obj");
                model_meshes.push_back(make_cloud(i.variant));
                model_files.emplace_back("models/" + name, model_meshes.size() - 1);
                scene.add_cloud(name, p, r, i.scale);
            } else scene.add_tree(model_name(i.kind), p, r, i.scale);
        }
    for (const auto& [stem, index] : model_files) {
        const PlacedMesh pm{&model_meshes[index], glm::dvec3(0.0)};
        ObjPair pair;
        pair.obj = std::make_unique<AtomicFile>((dir / (stem + ".obj")).string());
        pair.mtl = std::make_unique<AtomicFile>((dir / (stem + ".mtl")).string());
        ObjWriteOptions opt;
        opt.mtl_file_name = std::filesystem::path(stem).filename().string() + ".mtl";
        pair.result = write_obj(pair.obj->stream(), pair.mtl->stream(), {&pm, 1}, opt);
        outputs.push_back(std::move(pair));
    }
}

// Everything is written to temporary names first and renamed only once all files are complete,
// so a failure leaves no half-written file (and no mix of old and new files).
void export_obj(const std::vector<Tile>& tiles, const TileRegion& region, const std::filesystem::path& dir, bool per_tile,
                OutputDirectory& out_dir, const WorldParams& params) {
    size_t vertices = 0, triangles = 0, objects = 0;
    for (const Tile& t : tiles) vertices += t.stats.vertices, triangles += t.stats.triangles, objects += t.objects.items.size();
    std::vector<ObjPair> outputs = mesh_outputs(tiles, region, dir, per_tile);
    out_dir.sub("models");
    SceneFile scene;
    scene_outputs(tiles, region, dir, scene, outputs);
    AtomicFile scene_json((dir / "scene.json").string());
    scene.write(scene_json.stream());
    commit_outputs(outputs, scene_json);
    out_dir.keep();
    std::printf("exported %" PRIu64 " tiles (%zu vertices, %zu triangles, %zu objects) of world %016" PRIx64 "\n",
                region.tile_count(), vertices, triangles, objects, params_hash(params));
    for (const ObjPair& p : outputs)
        std::printf("  %s  (%zu vertices, %zu triangles, %zu materials)\n", p.obj->path().c_str(),
                    p.result.vertices, p.result.triangles, p.result.materials);
    std::printf("  %s  (%zu objects)\n", scene_json.path().c_str(), scene.entities().size());
    std::printf("wrote %zu files to %s\n", outputs.size() * 2 + 1, std::filesystem::absolute(dir).string().c_str());
}

// --verify DIR [--regenerate N|all] [--threads N]: nothing else applies.
int verify_export(const CommandLine& cl, const std::string& dir, const std::string& regenerate, int threads) {
    for (const char* other : {"region", "out", "format", "per-tile", "instancing", "quantize", "compression", "levels", "root-level",
                              "no-viewer", "georeference", "gzip", "shard", "from-cache", "quiet", "view", "look-at", "fov", "size",
                              "pixel-error", "view-distance", "world", "set", "seed"})
        if (cl.given(other)) throw UsageError(std::string("--") + other + " does not apply to --verify (the export's record says what it is)");
    TilesetVerify v;
    v.dir = dir, v.threads = threads;
    if (regenerate == "all") v.regenerate = UINT64_MAX;
    else v.regenerate = static_cast<uint64_t>(CommandLine::parse_integer("regenerate", regenerate, 0, int64_t{1} << 40));
    return verify_3dtiles(v);
}

} // namespace

int run_export(const std::vector<std::string>& argv) {
    CommandLine cl("patchwork", "export",
                   "Writes the tiles X0..X1 x Z0..Z1 (inclusive) into DIR (created if missing), in metres relative to\n"
                   "the region's minimum corner.\n"
                   "  obj (default): heightfield.obj/.mtl and water.obj/.mtl (with --per-tile, one tile_<x>_<z>.obj\n"
                   "       and water_<x>_<z>.obj per tile instead), scene.json with every tree, sheep and cloud and the\n"
                   "       sun, and the models it names in models/.\n"
                   "  gltf: one binary glTF 2.0 file, scene.glb: terrain, water, instanced models, clouds, sun. Meshes\n"
                   "       are indexed and ordered for the GPU's caches (meshoptimizer).\n"
                   "  3dtiles: the tileset 'patchwork serve' streams, as static files for any web server: the tiles of\n"
                   "       the levels overlapping the region, under a root centred on the origin: tileset.json,\n"
                   "       subtrees/, tiles/ (one .glb per tile, the bytes serve sends), the web viewer (index.html)\n"
                   "       and manifests/ (what was exported and written). Any number of tiles; --shard K/N writes one\n"
                   "       of N slices, and the N shards into one directory give the files of one run. DIR must be new,\n"
                   "       empty, or hold this same export, which is then continued (a killed run resumes).\n"
                   "       SIGINT or SIGTERM stops it with the tiles in flight written; it exits 130 or 143.\n"
                   "At most 4096 tiles per obj or gltf export.\n"
                   "\n"
                   "With --view: the level-of-detail cut a camera at --view looking at --look-at selects (the same\n"
                   "selection as the viewer), each tile exactly as drawn, stitched to its neighbours:\n"
                   "tile_L<level>_<x>_<z>.obj, positions in metres with x and z relative to the camera's x and z, and\n"
                   "selection.json with the camera and every {level, x, z, triangles}.\n"
                   "\n"
                   "With --verify DIR: checks a 3dtiles export against its manifests (every file present, every\n"
                   "hash right, nothing stray); exits 1 naming what is missing or wrong. --regenerate N also\n"
                   "builds N tiles (or all) again and compares them.\n");
    cl.set_usage({"--region X0:X1,Z0:Z1 --out DIR [--format obj|gltf|3dtiles] [--per-tile] [--instancing gpu|nodes] "
                  "[--quantize] [--compression meshopt|none] [--levels A:B] [--root-level K] [--no-viewer] [--georeference LAT,LON[,H]] "
                  "[--gzip] [--threads N] [world options]",
                  "--view X,Y,Z --look-at X,Y,Z [--fov DEG] [--size WxH] [--pixel-error PX] [--view-distance M] --per-tile "
                  "--out DIR [--threads N] [world options]",
                  "--verify DIR [--regenerate N|all] [--threads N]"});
    TileRegion region;
    std::string dir_name, format = "obj", instancing_name = "gpu";
    bool per_tile = false, quantize = false, no_viewer = false;
    int threads = 0;
    TilesetExport tileset;
    ViewExport view;
    view.view.fov_y_deg = 60.0, view.view.pixel_error = 2.0, view.view.view_distance_m = 30000.0;
    cl.value("region", region, [](const std::string& t) { return parse_region_option("region", t); }, "X0:X1,Z0:Z1",
             "the level-0 tiles X0..X1 x Z0..Z1, inclusive");
    cl.text("out", dir_name, "DIR", "the directory to write");
    cl.choice("format", format, {"obj", "gltf", "3dtiles"}, "the files to write (above)");
    cl.flag("per-tile", per_tile, "obj: one file per tile instead of one for the region");
    cl.choice("instancing", instancing_name, {"gpu", "nodes"},
              "gltf: trees and sheep through EXT_mesh_gpu_instancing (three.js, CesiumJS, Babylon.js), or one node per "
              "instance, for clients without it (Blender)");
    cl.flag("quantize", quantize, "gltf: KHR_mesh_quantization (smaller; terrain positions in steps of 1/65535 of the region)");
    cl.value("levels", tileset.scope.levels, parse_levels, "A:B", "3dtiles: the levels to write", "0:0");
    cl.integer("root-level", tileset.scope.root_level, ImplicitTileset::kMinRootLevel, ImplicitTileset::kMaxRootLevel, "K",
               "3dtiles: the root is 2^K x 2^K level-0 tiles centred on the origin");
    cl.flag("no-viewer", no_viewer, "3dtiles: leave out the web viewer");
    add_delivery_options(cl, tileset.scope.delivery, "meshopt for 3dtiles, none for gltf");
    cl.flag("gzip", tileset.scope.gzip, "3dtiles: also write tileset.json.gz and each subtree's .gz, for servers that serve them (gzip_static)");
    cl.value("view", view.view.camera, [](const std::string& t) { return parse_vec3("view", t); }, "X,Y,Z",
             "the camera of a view export, world metres");
    cl.value("look-at", view.look_at, [](const std::string& t) { return parse_vec3("look-at", t); }, "X,Y,Z",
             "the point it looks at, world metres");
    cl.number("fov", view.view.fov_y_deg, 0.0, 179.0, "DEG", "its vertical field of view, degrees");
    cl.value("size", view.size, parse_size, "WxH", "its viewport, pixels", "1280x720");
    cl.number("pixel-error", view.view.pixel_error, 0.0, 1000.0, "PX", "the largest error of a tile on screen, pixels");
    cl.number("view-distance", view.view.view_distance_m, 0.0, 1e7, "M", "how far the world is selected, metres");
    cl.value("shard", tileset.shard, parse_shard, "K/N", "3dtiles: write only the K-th of N slices (0 <= K < N)", "0/1");
    cl.text("from-cache", tileset.from_cache, "FILE", "3dtiles: take tiles from this baked cache where it has them");
    cl.flag("quiet", tileset.quiet, "3dtiles: no progress display");
    std::string verify_dir, regenerate = "0";
    cl.text("verify", verify_dir, "DIR", "check the 3dtiles export in DIR against its manifests");
    cl.text("regenerate", regenerate, "N|all", "with --verify: build N tiles (spread over the export), or all, again and compare");
    cl.integer("threads", threads, 1, 1024, "N", "worker threads").default_text("one per core ($SLURM_CPUS_PER_TASK for 3dtiles under Slurm)");
    cl.add_world_options();
    if (!cl.parse(argv)) return 0;

    if (cl.given("verify")) return verify_export(cl, verify_dir, regenerate, threads);
    if (cl.given("regenerate")) throw UsageError("--regenerate applies to --verify only");

    check_export_options(cl, format, per_tile);
    if (!cl.given("out")) throw UsageError("'export' needs --out");
    const std::filesystem::path dir = dir_name;
    const WorldParams params = cl.world();
    if (format == "3dtiles") {
        tileset.scope.region = region, tileset.dir = dir, tileset.scope.viewer = !no_viewer;
        tileset.threads = cl.given("threads") ? threads : slurm_task_threads();
        return export_3dtiles(tileset, params);
    }
    if (cl.given("view")) {
        view.dir = dir, view.threads = threads;
        return export_view(view, params);
    }
    const GltfInstancing instancing = instancing_name == "nodes" ? GltfInstancing::Nodes : GltfInstancing::Gpu;
    if (region.tile_count() > kMaxExportTiles)
        throw Error("region " + to_string(region) + " has " + std::to_string(region.tile_count()) + " tiles; export writes at most " +
                    std::to_string(kMaxExportTiles) + " at once");

    OutputDirectory out_dir(dir);
    const std::vector<Tile> tiles = build_tiles(params, region.coords(), threads);
    if (format == "gltf") {
        size_t triangles = 0, objects = 0;
        for (const Tile& t : tiles) triangles += t.stats.triangles, objects += t.objects.items.size();
        const TileCompression compression = cl.given("compression") ? tileset.scope.delivery.compression : TileCompression::None;
        export_gltf(tiles, region, dir, instancing, quantize, compression, params, triangles, objects);
        out_dir.keep();
        return 0;
    }
    export_obj(tiles, region, dir, per_tile, out_dir, params);
    return 0;
}

} // namespace patchwork::cli
