#include "patchwork/obj.hpp"

#include "patchwork/color_space.hpp"
#include "patchwork/error.hpp"

#include <array>
#include <charconv>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <unordered_map>

namespace patchwork {

namespace {

// Shortest decimal that parses back to the same float (std::to_chars guarantees it).
void put_float(std::string& line, float v) {
    char buf[32];
    auto res = std::to_chars(buf, buf + sizeof buf, v);
    line.append(buf, res.ptr);
}

std::string color_name(const std::string& prefix, glm::u8vec3 c) {
    char buf[8];
    std::snprintf(buf, sizeof buf, "%02x%02x%02x", c.r, c.g, c.b);
    return prefix + buf;
}

struct PositionKey {
    uint32_t x, y, z;
    bool operator==(const PositionKey&) const = default;
};
struct PositionKeyHash {
    size_t operator()(const PositionKey& k) const {
        return (static_cast<size_t>(k.x) * 0x9e3779b97f4a7c15ull) ^ (static_cast<size_t>(k.y) * 0xc2b2ae3d27d4eb4full) ^ k.z;
    }
};

} // namespace

ObjWriteResult write_obj(std::ostream& obj, std::ostream& mtl, std::span<const PlacedMesh> meshes,
                         const ObjWriteOptions& options) {
    // Weld vertices by exact position. The map only answers look-ups; indices are handed out in
    // first-seen order, so the output does not depend on its iteration order.
    std::vector<glm::vec3> positions;
    std::unordered_map<PositionKey, uint32_t, PositionKeyHash> index_of;
    struct Face {
        std::array<uint32_t, 3> v;
        glm::vec3 normal;
        uint32_t material;
    };
    std::vector<Face> faces;
    std::vector<glm::u8vec3> materials;
    std::map<std::array<uint8_t, 3>, uint32_t> material_of;

    for (const PlacedMesh& pm : meshes) {
        const TileMesh& m = *pm.mesh;
        std::vector<uint32_t> remap(m.positions.size());
        for (size_t k = 0; k < m.positions.size(); ++k) {
            const glm::vec3 p(static_cast<float>(pm.offset.x + m.positions[k].x),
                              static_cast<float>(pm.offset.y + m.positions[k].y),
                              static_cast<float>(pm.offset.z + m.positions[k].z));
            PositionKey key;
            std::memcpy(&key.x, &p.x, 4), std::memcpy(&key.y, &p.y, 4), std::memcpy(&key.z, &p.z, 4);
            auto [it, inserted] = index_of.try_emplace(key, static_cast<uint32_t>(positions.size()));
            if (inserted) positions.push_back(p);
            remap[k] = it->second;
        }
        for (size_t t = 0; t < m.triangle_count(); ++t) {
            const glm::u8vec3 c = m.face_colors[t];
            auto [it, inserted] = material_of.try_emplace({c.r, c.g, c.b}, static_cast<uint32_t>(materials.size()));
            if (inserted) materials.push_back(c);
            faces.push_back({{remap[m.indices[3 * t]], remap[m.indices[3 * t + 1]], remap[m.indices[3 * t + 2]]},
                             m.face_normals[t], it->second});
        }
    }

    std::string line;
    obj << "# Patchwork: flat-shaded mesh, metres, y up\n";
    obj << "mtllib " << options.mtl_file_name << "\n";
    for (const glm::vec3& p : positions) {
        line = "v ";
        put_float(line, p.x), line += ' ', put_float(line, p.y), line += ' ', put_float(line, p.z);
        line += '\n';
        obj << line;
    }
    for (const Face& f : faces) {
        line = "vn ";
        put_float(line, f.normal.x), line += ' ', put_float(line, f.normal.y), line += ' ', put_float(line, f.normal.z);
        line += '\n';
        obj << line;
    }
    // Faces grouped by material (materials in order of first use, faces in input order).
    std::vector<std::vector<uint32_t>> by_material(materials.size());
    for (uint32_t k = 0; k < faces.size(); ++k) by_material[faces[k].material].push_back(k);
    for (size_t mi = 0; mi < materials.size(); ++mi) {
        obj << "usemtl " << color_name(options.material_prefix, materials[mi]) << "\n";
        for (uint32_t k : by_material[mi]) {
            const Face& f = faces[k];
            const std::string n = std::to_string(k + 1);
            obj << "f " << f.v[0] + 1 << "//" << n << ' ' << f.v[1] + 1 << "//" << n << ' ' << f.v[2] + 1 << "//" << n << '\n';
        }
    }

    // Kd is linear RGB, as Blender and most OBJ readers take it (an sRGB value there reads
    // paler than the same colour in the glTF); the material's name keeps the sRGB colour.
    mtl << "# Patchwork materials: one per face colour; Kd linear RGB\n";
    for (const glm::u8vec3& c : materials) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "newmtl %s\nKa 0 0 0\nKd %.6f %.6f %.6f\n", color_name(options.material_prefix, c).c_str(),
                      srgb8_to_linear(c.r), srgb8_to_linear(c.g), srgb8_to_linear(c.b));
        mtl << buf;
        mtl << (options.glossy ? "Ks 0.35 0.35 0.35\nNs 80\nillum 2\n\n" : "Ks 0 0 0\nillum 1\n\n");
    }
    return {positions.size(), faces.size(), materials.size()};
}

ObjData read_obj(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw Error("cannot read OBJ file '" + path + "'");
    ObjData d;
    std::string line, material;
    size_t line_no = 0;
    const auto fail = [&](const std::string& why) { throw Error(path + ":" + std::to_string(line_no) + ": " + why); };
    const auto parse_vec3 = [&](std::string_view s) {
        glm::vec3 v;
        const char* p = s.data();
        const char* end = s.data() + s.size();
        for (int k = 0; k < 3; ++k) {
            while (p < end && *p == ' ') ++p;
            auto res = std::from_chars(p, end, v[k]);
            if (res.ec != std::errc()) fail("bad number");
            p = res.ptr;
        }
        return v;
    };
    while (std::getline(in, line)) {
        ++line_no;
        std::string_view s(line);
        if (s.empty() || s[0] == '#') continue;
        if (s.rfind("v ", 0) == 0) d.positions.push_back(parse_vec3(s.substr(2)));
        else if (s.rfind("vn ", 0) == 0) d.normals.push_back(parse_vec3(s.substr(3)));
        else if (s.rfind("usemtl ", 0) == 0) material = std::string(s.substr(7));
        else if (s.rfind("mtllib ", 0) == 0) continue;
        else if (s.rfind("f ", 0) == 0) {
            std::istringstream fs(std::string(s.substr(2)));
            std::string corner;
            int count = 0;
            while (fs >> corner) {
                long vi = 0, ni = 0;
                const size_t slash = corner.find("//");
                try {
                    vi = std::stol(corner.substr(0, slash));
                    if (slash != std::string::npos) ni = std::stol(corner.substr(slash + 2));
                } catch (const std::exception&) {
                    fail("bad face corner '" + corner + "'");
                }
                if (vi < 1 || static_cast<size_t>(vi) > d.positions.size()) fail("vertex index out of range");
                d.indices.push_back(static_cast<uint32_t>(vi - 1));
                d.normal_indices.push_back(ni > 0 ? static_cast<uint32_t>(ni - 1) : 0);
                ++count;
            }
            if (count != 3) fail("only triangles are supported");
            d.face_material.push_back(material);
        } else fail("unsupported OBJ statement");
    }
    return d;
}

} // namespace patchwork
