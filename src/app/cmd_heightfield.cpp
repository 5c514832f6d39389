// patchwork heightfield: the paper's first milestone, a heightfield OBJ from a greyscale image.
#include "cli/option_values.hpp"
#include "app/commands.hpp"

#include "patchwork/atomic_file.hpp"
#include "tile/grid_mesh.hpp"
#include "scene/image_heightfield.hpp"
#include "patchwork/obj.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>

namespace patchwork::cli {

namespace {

// Metres per pixel (x, z) and per unit of height (y). With the image's 16385-pixel limit this
// keeps every coordinate below 2^34 m, finite in the float OBJ.
constexpr double kMaxScale = 1e6;

} // namespace

int run_heightfield(const std::vector<std::string>& argv) {
    CommandLine cl("patchwork", "heightfield",
                   "Reads an 8- or 16-bit greyscale PNG, maps pixel (x, y) of value v in [0, 1] to (x*X, v*Y, y*Z)\n"
                   "metres, and writes DIR/heightfield.obj and heightfield.mtl: two flat-shaded triangles per pixel\n"
                   "cell. The image defines the terrain: world options are checked, not used.\n");
    std::string image_path, dir_name;
    ColorMode mode = ColorMode::Terrain;
    glm::dvec3 scale(1.0);
    cl.text("image", image_path, "FILE.png", "the heightmap").required();
    cl.text("out", dir_name, "DIR", "the directory to write (created if missing)").required();
    cl.value("scale", scale, [](const std::string& t) { return parse_scale("scale", t, kMaxScale); }, "X,Y,Z",
             "metres per pixel along x and z, and per unit of height", "1,1,1");
    cl.value("color", mode, parsed_by("color", parse_color_mode), "terrain|height|normal", "colour by height and slope (the world's bands), by height alone, or by normal", "terrain");
    cl.add_world_options();
    if (!cl.parse(argv)) return 0;
    const std::filesystem::path dir = dir_name;
    (void)cl.world();  // a bad --world or --set is reported rather than silently ignored

    const ImageHeightfield img = load_heightfield_image(image_path);
    float lo = img.values[0], hi = img.values[0];
    for (float v : img.values) lo = std::min(lo, v), hi = std::max(hi, v);
    // An image has no water and no snow line of its own: place sand at the lowest 2% and snow
    // on the top quarter of its height range.
    ColorMapper::Bands bands;
    bands.min_height_m = lo * scale.y;
    bands.max_height_m = hi > lo ? hi * scale.y : lo * scale.y + 1.0;
    const double range = bands.max_height_m - bands.min_height_m;
    bands.water_level_m = bands.min_height_m;
    bands.beach_height_m = 0.02 * range;
    bands.snow_line_m = 0.75 * range;
    const TileMesh mesh = grid_mesh(img.width, img.height, img.values, scale, ColorMapper(mode, bands));

    OutputDirectory out_dir(dir);
    AtomicFile obj((dir / "heightfield.obj").string()), mtl((dir / "heightfield.mtl").string());
    const PlacedMesh placed{&mesh, glm::dvec3(0.0)};
    ObjWriteOptions opt;
    opt.mtl_file_name = "heightfield.mtl";
    const ObjWriteResult r = write_obj(obj.stream(), mtl.stream(), {&placed, 1}, opt);
    AtomicFile* files[] = {&obj, &mtl};
    AtomicFile::commit_all(files);
    out_dir.keep();
    std::printf("heightfield %dx%d (%d-bit) from %s: %zu vertices, %zu triangles, %zu materials\n", img.width,
                img.height, img.bit_depth, image_path.c_str(), r.vertices, r.triangles, r.materials);
    std::printf("wrote %s and %s\n", obj.path().c_str(), mtl.path().c_str());
    return 0;
}

} // namespace patchwork::cli
