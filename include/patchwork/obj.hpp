// Wavefront OBJ/MTL output (the paper's heightfield.obj / heightfield.mtl and water.obj /
// water.mtl), and a small reader for round-trip checks.
//
// Output conventions:
//  * positions are metres in the frame of the caller's choosing (the region's minimum corner
//    for exports), written in shortest round-trip form: parsing them back as float gives the
//    exact same bits;
//  * flat shading is kept: one `vn` per face, referenced by all three corners (`f a//n b//n c//n`);
//  * colours are materials: one `newmtl c_RRGGBB` per distinct face colour, faces grouped by
//    material in order of first use;
//  * vertices at exactly the same position are welded, so a region is one connected surface.
#pragma once

#include "patchwork/tile_mesh.hpp"

#include <glm/vec3.hpp>

#include <span>
#include <string>
#include <vector>

namespace patchwork {

/// A mesh and the offset (metres) added to its positions in the output frame.
struct PlacedMesh {
    const TileMesh* mesh = nullptr;
    glm::dvec3 offset{0.0};
};

struct ObjWriteOptions {
    std::string mtl_file_name;       ///< written into `mtllib`, e.g. "heightfield.mtl"
    std::string material_prefix = "c_";  ///< material names are prefix + RRGGBB
    bool glossy = false;             ///< add a specular term to every material (water)
};

/// What write_obj wrote.
struct ObjWriteResult {
    size_t vertices = 0;
    size_t triangles = 0;
    size_t materials = 0;
};

/// Writes `meshes` as OBJ text to obj and the matching materials to mtl (the caller owns the
/// streams: pass AtomicFile streams for crash-safe output).
ObjWriteResult write_obj(std::ostream& obj, std::ostream& mtl, std::span<const PlacedMesh> meshes,
                         const ObjWriteOptions& options);

/// An OBJ file read back: triangles only.
struct ObjData {
    std::vector<glm::vec3> positions;
    std::vector<glm::vec3> normals;
    std::vector<uint32_t> indices;         ///< 3 per triangle, into positions
    std::vector<uint32_t> normal_indices;  ///< 3 per triangle, into normals
    std::vector<std::string> face_material;
};

/// Reads an OBJ file written by write_obj (v, vn, f with a//n or plain indices, usemtl).
/// Throws patchwork::Error with the line number on anything it does not understand.
ObjData read_obj(const std::string& path);

} // namespace patchwork
