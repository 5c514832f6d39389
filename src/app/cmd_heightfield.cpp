// patchwork heightfield: the paper's first milestone, a heightfield OBJ from a greyscale image.
#include "cli_args.hpp"
#include "commands.hpp"

#include "patchwork/atomic_file.hpp"
#include "patchwork/grid_mesh.hpp"
#include "patchwork/image_heightfield.hpp"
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

glm::dvec3 parse_scale(const std::string& text) {
    glm::dvec3 s;
    const char* p = text.data();
    const char* end = text.data() + text.size();
    for (int k = 0; k < 3; ++k) {
        auto res = std::from_chars(p, end, s[k]);
        if (res.ec != std::errc() || !(s[k] > 0.0) || !(s[k] <= kMaxScale))
            throw UsageError("--scale " + text + ": expected three numbers X,Y,Z in (0, 1e6] metres");
        p = res.ptr;
        if (k < 2) {
            if (p == end || *p != ',') throw UsageError("--scale " + text + ": expected three numbers X,Y,Z in (0, 1e6] metres");
            ++p;
        }
    }
    if (p != end) throw UsageError("--scale " + text + ": expected three numbers X,Y,Z in (0, 1e6] metres");
    return s;
}

} // namespace

int run_heightfield(const std::vector<std::string>& argv) {
    const Args args("heightfield", argv, {{"image"}, {"scale"}, {"out"}, {"color"}});
    const std::string image_path = args.required("image");
    const std::filesystem::path dir = args.required("out");
    const glm::dvec3 scale = parse_scale(args.get("scale").value_or("1,1,1"));
    ColorMode mode;
    try {
        mode = parse_color_mode(args.get("color").value_or("terrain"));
    } catch (const Error& e) {
        throw UsageError(std::string("--color: ") + e.what());
    }
    // The image defines the terrain here; world options are still parsed so that a bad
    // --world/--set is reported rather than silently ignored.
    (void)args.world();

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
