// patchwork mesh-image: mesh a standalone heightmap to an error bound, the way hmm does, so
// users can compare the two directly.
#include "cli/option_values.hpp"
#include "app/commands.hpp"
#include "cli/json_output.hpp"
#include "app/scheduler_head_start.hpp"

#include "patchwork/atomic_file.hpp"
#include "scene/image_heightfield.hpp"
#include "tile/image_mesher.hpp"
#include "tile/mesh_error.hpp"
#include "patchwork/stl.hpp"

#include <tbb/parallel_invoke.h>

#include <charconv>
#include <cmath>
#include <cstdio>

namespace patchwork::cli {

int run_mesh_image(const std::vector<std::string>& argv) {
    CommandLine cl("patchwork", "mesh-image",
                   "Meshes a greyscale heightmap the way hmm does: heights are pixel/65535 (16-bit) or pixel/255\n"
                   "(8-bit) and pixel (x, y) becomes the vertex (x, H-1-y, h). Greedy insertion (Garland & Heckbert)\n"
                   "until every pixel is within the error, or the triangle budget is reached. Prints triangles,\n"
                   "vertices, the max and RMS error over every pixel (checked independently) and the meshing time.\n");
    std::string path, out;
    double max_error = 0.001;
    uint64_t max_triangles = 0;
    bool json = false;
    cl.text("image", path, "FILE.png", "the heightmap").required();
    cl.value("max-error", max_error,
             [](const std::string& t) {
                 double e = 0.0;
                 const auto res = std::from_chars(t.data(), t.data() + t.size(), e);
                 if (res.ec != std::errc() || res.ptr != t.data() + t.size() || !(e >= 0.0 && e <= 1.0))
                     throw UsageError("--max-error " + t + ": expected a number in [0, 1] (pixel/65535 or pixel/255 units)");
                 return e + 0.0;  // −0 is 0: the mesher's queue keys on the bound's bits
             },
             "E", "the largest vertical error, in height units (pixel/65535 or pixel/255)", "0.001");
    cl.integer("max-triangles", max_triangles, 0, INT64_MAX, "N", "stop at N triangles").default_text("unlimited");
    cl.text("out", out, "FILE.stl", "write the mesh as a binary STL");
    cl.flag("json", json, "print one JSON object: triangles, vertices, max_error, rms_error and mesh_ms");
    cl.add_world_options();
    if (!cl.parse(argv)) return 0;
    (void)cl.world();  // world options do not apply here, but bad ones are still reported
    if (cl.given("out")) check_output_file("out", out);

    // The scheduler starts on the other core while the image decodes (scheduler_head_start.hpp);
    // the meshing, the check and the STL run in its arena.
    SchedulerHeadStart head_start;
    const ImageHeightfield img = load_heightfield_image(path);
    return head_start.arena().execute([&] {
        const ImageMesh m = mesh_image(img.view(), max_error, max_triangles);

        // The true error, from an independent check of every pixel (not the mesher's own queue).
        std::vector<glm::vec3> in_grid(m.positions.size());
        for (size_t k = 0; k < m.positions.size(); ++k)
            in_grid[k] = glm::vec3(m.positions[k].x, m.positions[k].z, static_cast<float>(img.height - 1) - m.positions[k].y);
        // The independent check and the STL are independent work: one on each core.
        MeshError err;
        tbb::parallel_invoke([&] { err = measure_grid_error(img.view(), in_grid, m.indices); },
                             [&] {
                                 if (!cl.given("out")) return;
                                 AtomicFile stl(out);
                                 write_binary_stl(stl.stream(), m.positions, m.indices);
                                 stl.commit();
                             });
        const size_t triangles = m.indices.size() / 3;
        if (json) {
            JsonObject j;
            j["image"] = path, j["width"] = img.width, j["height"] = img.height;
            j["triangles"] = triangles, j["vertices"] = m.positions.size();
            j["max_error"] = significant(err.max_m, 8), j["rms_error"] = significant(err.rms_m, 8);
            j["mesh_ms"] = decimals(m.mesh_ms, 3);
            j["budget_reached"] = m.budget_reached;
            print_json(j);
        } else {
            std::printf("%s: %dx%d, %d-bit\n", path.c_str(), img.width, img.height, img.bit_depth);
            std::printf("  triangles   %zu\n  vertices    %zu (%zu on the border)\n", triangles, m.positions.size(), m.border_vertices);
            std::printf("  max error   %.6f%s\n  rms error   %.6f\n  mesh time   %.2f ms\n", err.max_m,
                        m.budget_reached ? "  (stopped by --max-triangles)" : "", err.rms_m, m.mesh_ms);
            if (cl.given("out")) std::printf("  wrote       %s\n", out.c_str());
        }
        return 0;
    });
}

} // namespace patchwork::cli
