// patchwork models: write the procedural models as OBJ/MTL files.
#include "cli/command_line.hpp"
#include "app/commands.hpp"

#include "patchwork/atomic_file.hpp"
#include "patchwork/cloud_model.hpp"
#include "patchwork/models.hpp"
#include "patchwork/obj.hpp"

#include <cstdio>
#include <filesystem>

namespace patchwork::cli {

int run_models(const std::vector<std::string>& argv) {
    CommandLine cl("patchwork", "models",
                   "Writes sheep, round_tree, conifer, hedgerow_tree and an example cloud as OBJ/MTL: metres, y up, the\n"
                   "base at the origin.\n");
    std::string dir_name = "data-files/models";
    cl.text("out", dir_name, "DIR", "the directory to write (created if missing)");
    cl.add_world_options();
    if (!cl.parse(argv)) return 0;
    const std::filesystem::path dir = dir_name;
    (void)cl.world();
    OutputDirectory out_dir(dir);
    std::vector<std::pair<std::string, TileMesh>> models;
    for (int k = 0; k < static_cast<int>(ModelKind::Cloud); ++k)
        models.emplace_back(model_name(static_cast<ModelKind>(k)), make_model(static_cast<ModelKind>(k)));
    models.emplace_back("cloud_example", make_cloud(1));
    for (const auto& [name, mesh] : models) {
        AtomicFile obj((dir / (name + ".obj")).string()), mtl((dir / (name + ".mtl")).string());
        const PlacedMesh pm{&mesh, glm::dvec3(0.0)};
        ObjWriteOptions opt;
        opt.mtl_file_name = name + ".mtl";
        const ObjWriteResult r = write_obj(obj.stream(), mtl.stream(), {&pm, 1}, opt);
        AtomicFile* pair[] = {&obj, &mtl};
        AtomicFile::commit_all(pair);
        std::printf("  %s  (%zu vertices, %zu triangles)\n", obj.path().c_str(), r.vertices, r.triangles);
    }
    out_dir.keep();
    std::printf("wrote %zu models to %s\n", models.size(), std::filesystem::absolute(dir).string().c_str());
    return 0;
}

} // namespace patchwork::cli
