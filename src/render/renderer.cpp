#include "render/renderer.hpp"

#include "patchwork/cloud_model.hpp"
#include "patchwork/models.hpp"
#include "patchwork/scene_file.hpp"

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <cmath>
#include <cstddef>
#include <cstring>

namespace patchwork::render {

namespace {

constexpr glm::vec3 kHorizon{0.78f, 0.86f, 0.93f};
constexpr glm::vec3 kZenith{0.30f, 0.52f, 0.85f};

// PackedVertex: position floats, normal 10:10:10:2, colour bytes (both normalised).
void vertex_layout() {
    constexpr GLsizei stride = sizeof(PackedVertex);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<const void*>(offsetof(PackedVertex, x)));
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 4, GL_INT_2_10_10_10_REV, GL_TRUE, stride, reinterpret_cast<const void*>(offsetof(PackedVertex, normal)));
    glEnableVertexAttribArray(2);
    glVertexAttribPointer(2, 4, GL_UNSIGNED_BYTE, GL_TRUE, stride, reinterpret_cast<const void*>(offsetof(PackedVertex, r)));
}

} // namespace

Renderer::Renderer(const std::string& dir)
    : world_(GlProgram::from_files(dir + "/world.vert", dir + "/world.frag")),
      sky_(GlProgram::from_files(dir + "/sky.vert", dir + "/sky.frag")), empty_vao_(make_vertex_array()) {
    for (int k = 0; k < static_cast<int>(ModelKind::Cloud); ++k)
        models_.push_back(make_mesh(pack_flat_vertices(make_model(static_cast<ModelKind>(k)))));
    // The cloud shapes, close-up (2 m facets) and far (6 m: a tenth of the triangles).
    for (uint32_t k = 0; k < kCloudShapes; ++k) {
        cloud_shapes_near_.push_back(make_mesh(pack_flat_vertices(make_cloud(k, 2.0f))));
        cloud_shapes_far_.push_back(make_mesh(pack_flat_vertices(make_cloud(k, 6.0f))));
    }
    sky_near_.resize(kCloudShapes);
    sky_far_.resize(kCloudShapes);
}

Renderer::Instanced Renderer::make_instanced(const Mesh& model, const std::vector<float>& inst) {
    Instanced in;
    in.count = static_cast<GLsizei>(inst.size() / 8);
    if (inst.empty() || model.vertices == 0) return in;
    in.vao = make_vertex_array();
    in.instances = make_buffer();
    glBindVertexArray(in.vao.id());
    glBindBuffer(GL_ARRAY_BUFFER, model.vbo.id());
    vertex_layout();
    glBindBuffer(GL_ARRAY_BUFFER, in.instances.id());
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(inst.size() * sizeof(float)), inst.data(), GL_STATIC_DRAW);
    for (GLuint a = 3; a < 5; ++a) {
        glEnableVertexAttribArray(a);
        glVertexAttribPointer(a, 4, GL_FLOAT, GL_FALSE, 8 * sizeof(float), reinterpret_cast<const void*>(static_cast<uintptr_t>((a - 3) * 4 * sizeof(float))));
        glVertexAttribDivisor(a, 1);
    }
    glBindVertexArray(0);
    in.bytes = inst.size() * sizeof(float);
    return in;
}

size_t Renderer::set_sky_clouds(const std::array<std::vector<float>, kCloudShapes>& near,
                                const std::array<std::vector<float>, kCloudShapes>& far) {
    // Called every frame: refill each shape's instance buffer in place (no new GL objects).
    size_t bytes = 0;
    const auto refill = [&](Instanced& in, const Mesh& shape, const std::vector<float>& inst) {
        if (in.vao.id() == 0) {
            if (inst.empty()) return;
            in = make_instanced(shape, inst);
        } else {
            in.count = static_cast<GLsizei>(inst.size() / 8);
            if (inst.empty()) return;
            glBindBuffer(GL_ARRAY_BUFFER, in.instances.id());
            glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(inst.size() * sizeof(float)), inst.data(), GL_STREAM_DRAW);
            glBindBuffer(GL_ARRAY_BUFFER, 0);
            in.bytes = inst.size() * sizeof(float);
        }
        bytes += in.bytes;
    };
    for (uint32_t k = 0; k < kCloudShapes; ++k) {
        refill(sky_near_[k], cloud_shapes_near_[k], near[k]);
        refill(sky_far_[k], cloud_shapes_far_[k], far[k]);
    }
    return bytes;
}

Renderer::Mesh Renderer::make_mesh(const std::vector<PackedVertex>& v) {
    Mesh out;
    out.vertices = static_cast<GLsizei>(v.size());
    if (v.empty()) return out;
    out.vao = make_vertex_array();
    out.vbo = make_buffer();
    glBindVertexArray(out.vao.id());
    glBindBuffer(GL_ARRAY_BUFFER, out.vbo.id());
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(v.size() * sizeof(PackedVertex)), v.data(), GL_STATIC_DRAW);
    vertex_layout();
    glBindVertexArray(0);
    out.bytes = v.size() * sizeof(PackedVertex);
    return out;
}

size_t Renderer::upload(const ViewerTile& vt) {
    const Tile& t = vt.tile;
    auto gpu = std::make_unique<TileGpu>();
    gpu->origin = glm::dvec3(static_cast<double>(t.key.x) * t.size_m, 0.0, static_cast<double>(t.key.z) * t.size_m);
    gpu->terrain = make_mesh(vt.terrain);
    gpu->water = make_mesh(vt.water);
    size_t bytes = gpu->terrain.bytes + gpu->water.bytes;
    for (int k = 0; k < static_cast<int>(ModelKind::Cloud); ++k) {
        const std::vector<float>& inst = vt.instances[static_cast<size_t>(k)];
        if (inst.empty() || models_[k].vertices == 0) continue;
        gpu->objects.emplace_back(static_cast<ModelKind>(k), make_instanced(models_[k], inst));
        bytes += gpu->objects.back().second.bytes;
    }
    tiles_[t.key] = std::move(gpu);
    return bytes;
}

void Renderer::drop(TileKey k) { tiles_.erase(k); }

size_t Renderer::replace_terrain(TileKey k, const std::vector<PackedVertex>& terrain) {
    auto it = tiles_.find(k);
    if (it == tiles_.end()) return 0;
    Mesh& m = it->second->terrain;
    if (m.vertices == 0 || terrain.empty()) {
        m = make_mesh(terrain);
        return m.bytes;
    }
    // Refill the tile's own buffer (its vertex array keeps pointing at it): no new GL objects.
    glBindBuffer(GL_ARRAY_BUFFER, m.vbo.id());
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(terrain.size() * sizeof(PackedVertex)), terrain.data(), GL_STATIC_DRAW);
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    m.vertices = static_cast<GLsizei>(terrain.size());
    m.bytes = terrain.size() * sizeof(PackedVertex);
    return m.bytes;
}

size_t Renderer::buffer_bytes() const {
    size_t bytes = standalone_ ? standalone_->bytes : 0;
    for (const std::vector<Mesh>* meshes : {&models_, &cloud_shapes_near_, &cloud_shapes_far_})
        for (const Mesh& m : *meshes) bytes += m.bytes;
    for (const std::vector<Instanced>* sky : {&sky_near_, &sky_far_})
        for (const Instanced& in : *sky) bytes += in.bytes;
    for (const auto& [key, t] : tiles_) {
        bytes += t->terrain.bytes + t->water.bytes;
        for (const auto& [kind, in] : t->objects) bytes += in.bytes;
    }
    return bytes;
}

void Renderer::set_standalone(const TileMesh* mesh) {
    if (!mesh) {
        standalone_.reset();
        return;
    }
    standalone_ = std::make_unique<Mesh>(make_mesh(pack_flat_vertices(*mesh)));
}

size_t Renderer::draw(const View& v, const std::vector<TileKey>* drawn) {
    // The tiles to draw, in a stable order.
    std::vector<const TileGpu*> list;
    std::vector<int> levels;
    if (drawn) {
        for (const TileKey& k : *drawn)
            if (auto it = tiles_.find(k); it != tiles_.end()) list.push_back(it->second.get()), levels.push_back(k.level);
    } else {
        for (const auto& [k, t] : tiles_) list.push_back(t.get()), levels.push_back(k.level);
    }
    size_t triangles = 0;
    glViewport(0, 0, v.width, v.height);
    glClearColor(kHorizon.r, kHorizon.g, kHorizon.b, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);

    // Camera-centred frame: the eye at the origin.
    const float aspect = v.height > 0 ? static_cast<float>(v.width) / static_cast<float>(v.height) : 1.0f;
    const glm::mat4 proj = glm::perspective(glm::radians(v.fov_deg), aspect, v.near_m, v.fog_end_m * 1.05f + 2000.0f);
    const glm::mat4 view = glm::lookAt(glm::vec3(0.0f), v.forward, glm::vec3(0, 1, 0));
    const glm::mat4 vp = proj * view;
    const glm::vec3 sun = glm::normalize(SceneFile::Sun{}.direction);

    glDisable(GL_DEPTH_TEST);
    glUseProgram(sky_.id());
    const glm::mat4 inv = glm::inverse(vp);
    glUniformMatrix4fv(sky_.uniform("u_inv_view_proj"), 1, GL_FALSE, glm::value_ptr(inv));
    glUniform3fv(sky_.uniform("u_horizon"), 1, glm::value_ptr(kHorizon));
    glUniform3fv(sky_.uniform("u_zenith"), 1, glm::value_ptr(kZenith));
    glUniform3fv(sky_.uniform("u_sun"), 1, glm::value_ptr(sun));
    glBindVertexArray(empty_vao_.id());
    glDrawArrays(GL_TRIANGLES, 0, 3);

    glEnable(GL_DEPTH_TEST);
    glEnable(GL_CULL_FACE);
    glUseProgram(world_.id());
    glUniformMatrix4fv(world_.uniform("u_view_proj"), 1, GL_FALSE, glm::value_ptr(vp));
    glUniform3fv(world_.uniform("u_sun"), 1, glm::value_ptr(sun));
    glUniform3fv(world_.uniform("u_horizon"), 1, glm::value_ptr(kHorizon));
    // Haze from a tenth of the way out: the near view stays clear, the horizon melts into the sky.
    glUniform2f(world_.uniform("u_fog"), v.fog_end_m * 0.1f, v.fog_end_m);
    glUniform1i(world_.uniform("u_mode"), static_cast<int>(v.mode));
    glUniform2f(world_.uniform("u_height_range"), v.min_height_m, v.max_height_m);
    glUniform1f(world_.uniform("u_time"), v.time_s);
    glUniform1i(world_.uniform("u_lines"), 0);
    glUniform1i(world_.uniform("u_cloud"), 0);
    glUniform1i(world_.uniform("u_level_tile"), 0);
    glUniform2f(world_.uniform("u_object_fade"), 0.7f * v.object_fade_end_m, v.object_fade_end_m);
    const auto offset = [&](const glm::dvec3& origin) {
        const glm::dvec3 d = origin - v.eye;
        glUniform3f(world_.uniform("u_offset"), static_cast<float>(d.x), static_cast<float>(d.y), static_cast<float>(d.z));
    };
    const auto draw_mesh = [&](const Mesh& m) {
        if (m.vertices == 0) return;
        glBindVertexArray(m.vao.id());
        glDrawArrays(GL_TRIANGLES, 0, m.vertices);
    };

    if (standalone_) {
        offset(glm::dvec3(0.0));
        glUniform1i(world_.uniform("u_placement"), 0);
        glUniform1i(world_.uniform("u_water"), 0);
        draw_mesh(*standalone_);
    } else {
        for (size_t k = 0; k < list.size(); ++k) {
            const TileGpu* t = list[k];
            offset(t->origin);
            glUniform1i(world_.uniform("u_placement"), 0);
            glUniform1i(world_.uniform("u_water"), 0);
            // Mode "by level": one hue per level, repeating every six.
            static const glm::vec3 kLevelColors[6] = {{0.90f, 0.30f, 0.25f}, {0.95f, 0.70f, 0.20f}, {0.45f, 0.80f, 0.30f},
                                                      {0.25f, 0.70f, 0.85f}, {0.35f, 0.40f, 0.90f}, {0.80f, 0.40f, 0.85f}};
            glUniform3fv(world_.uniform("u_level_color"), 1, glm::value_ptr(kLevelColors[levels[k] % 6]));
            glUniform1i(world_.uniform("u_level_tile"), 1);
            draw_mesh(t->terrain);
            glUniform1i(world_.uniform("u_level_tile"), 0);
            triangles += static_cast<size_t>(t->terrain.vertices) / 3;
            glUniform1i(world_.uniform("u_placement"), 1);
            for (const auto& [kind, in] : t->objects) {
                glBindVertexArray(in.vao.id());
                glDrawArraysInstanced(GL_TRIANGLES, 0, models_[static_cast<int>(kind)].vertices, in.count);
            }
        }
        // The sky's clouds, instanced per shape, positions relative to the eye.
        offset(v.eye);
        glUniform1i(world_.uniform("u_placement"), 1);
        glUniform1i(world_.uniform("u_cloud"), 1);
        glUniform2f(world_.uniform("u_object_fade"), 0.8f * v.cloud_fade_end_m, v.cloud_fade_end_m);
        for (uint32_t k = 0; k < kCloudShapes; ++k) {
            for (const auto* sky : {&sky_near_, &sky_far_}) {
                const Instanced& in = (*sky)[k];
                if (in.count == 0) continue;
                const Mesh& shape = sky == &sky_near_ ? cloud_shapes_near_[k] : cloud_shapes_far_[k];
                glBindVertexArray(in.vao.id());
                glDrawArraysInstanced(GL_TRIANGLES, 0, shape.vertices, in.count);
            }
        }
        glUniform1i(world_.uniform("u_cloud"), 0);
        glUniform2f(world_.uniform("u_object_fade"), 0.7f * v.object_fade_end_m, v.object_fade_end_m);
        // Water last, over the terrain it covers.
        glUniform1i(world_.uniform("u_placement"), 0);
        glUniform1i(world_.uniform("u_water"), 1);
        for (const TileGpu* t : list) {
            offset(t->origin);
            draw_mesh(t->water);
        }
    }
    if (v.wireframe) {
        // The simplified mesh over the shaded one.
        glUniform1i(world_.uniform("u_lines"), 1);
        glUniform1i(world_.uniform("u_placement"), 0);
        glPolygonMode(GL_FRONT_AND_BACK, GL_LINE);
        glEnable(GL_POLYGON_OFFSET_LINE);
        glPolygonOffset(-1.0f, -1.0f);
        if (standalone_) {
            offset(glm::dvec3(0.0));
            draw_mesh(*standalone_);
        }
        for (const TileGpu* t : list) {
            if (standalone_) break;
            offset(t->origin);
            draw_mesh(t->terrain);
        }
        glDisable(GL_POLYGON_OFFSET_LINE);
        glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);
        glUniform1i(world_.uniform("u_lines"), 0);
    }
    glBindVertexArray(0);
    return triangles;
}

std::vector<unsigned char> Renderer::read_pixels(int width, int height) const {
    const size_t row = static_cast<size_t>(width) * 3;
    std::vector<unsigned char> px(row * static_cast<size_t>(height)), flipped(px.size());
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadBuffer(GL_BACK);
    glReadPixels(0, 0, width, height, GL_RGB, GL_UNSIGNED_BYTE, px.data());
    // GL's rows start at the bottom.
    for (int y = 0; y < height; ++y) std::memcpy(&flipped[static_cast<size_t>(y) * row], &px[static_cast<size_t>(height - 1 - y) * row], row);
    return flipped;
}

} // namespace patchwork::render
