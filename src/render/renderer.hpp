// The viewer's OpenGL renderer: one set of GPU buffers per resident tile (terrain, water,
// instances per model kind, clouds), drawn with a sky gradient, a sun and distance fog, in the
// paper's view modes. Only the main thread calls it. GL lives in src/render only.
#pragma once

#include "render/gl_objects.hpp"

#include "patchwork/instances.hpp"
#include "patchwork/tile_coord.hpp"
#include "patchwork/tile_mesh.hpp"
#include "render/viewer_tile.hpp"

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include <map>
#include <memory>
#include <string>
#include <vector>

namespace patchwork::render {

enum class ViewMode : int { Final = 0, Normal = 1, Height = 2, Fields = 3, Level = 4 };

struct View {
    glm::dvec3 eye{0.0};           ///< world metres
    glm::vec3 forward{1, 0, 0};    ///< unit
    float fov_deg = 60.0f;
    int width = 1280, height = 720;
    ViewMode mode = ViewMode::Final;
    bool wireframe = false;
    float time_s = 0.0f;
    float fog_end_m = 1200.0f;     ///< fully fogged here (the edge of the drawn world); the far plane lies just beyond
    float near_m = 0.5f;           ///< near plane: raise it with altitude to keep depth precision at 30 km
    float object_fade_end_m = 1e9f;  ///< trees and sheep shrink to nothing between 70% of this and this
    float cloud_fade_end_m = 12000.0f;  ///< the sky's clouds shrink away between 80% of this and this
    float min_height_m = -30.0f, max_height_m = 560.0f;  ///< grey-by-height range
};

class Renderer {
public:
    /// Loads the shaders from `shader_dir`; throws patchwork::Error with the GL log on failure.
    explicit Renderer(const std::string& shader_dir);

    /// Uploads a tile (replacing one at the same coordinate); returns the bytes sent.
    size_t upload(const ViewerTile& tile);
    /// Replaces an uploaded tile's terrain (its stitched form, lod_stitch.hpp); returns the bytes
    /// sent, 0 when the tile is not uploaded.
    size_t replace_terrain(TileKey key, const std::vector<PackedVertex>& terrain);
    /// Whether a tile is uploaded.
    bool has(TileKey key) const { return tiles_.count(key) > 0; }
    /// Frees a tile's GPU buffers.
    void drop(TileKey key);
    void clear() { tiles_.clear(); }
    size_t tile_count() const { return tiles_.size(); }
    /// Bytes of buffer storage held now (tiles, models, the sky's clouds): on a GPU, its memory;
    /// under a software renderer such as llvmpipe, part of the process's resident memory.
    size_t buffer_bytes() const;

    /// The sky's clouds (cloud_sky.hpp): per shape, near (detailed mesh) and far (coarse mesh)
    /// instances, positions relative to the camera; drawn until the next call. Returns the
    /// bytes sent.
    size_t set_sky_clouds(const std::array<std::vector<float>, kCloudShapes>& near,
                          const std::array<std::vector<float>, kCloudShapes>& far);

    /// Shows a standalone mesh (the heightfield-from-image mode) at the world origin instead of
    /// the tiles, or nothing with nullptr.
    void set_standalone(const TileMesh* mesh);

    /// Draws the uploaded tiles listed in `drawn` (all uploaded tiles when null), and returns
    /// the terrain triangles drawn.
    size_t draw(const View& view, const std::vector<TileKey>* drawn = nullptr);

    /// The back buffer's `width` × `height` pixels as RGB bytes, rows from the top (as an image
    /// file holds them): a screenshot of what was drawn, before the buffers are swapped.
    std::vector<unsigned char> read_pixels(int width, int height) const;

private:
    struct Mesh {
        GlVertexArray vao;
        GlBuffer vbo;
        GLsizei vertices = 0;
        size_t bytes = 0;  // the buffer's storage
    };
    struct Instanced {
        GlVertexArray vao;
        GlBuffer instances;
        GLsizei count = 0;
        size_t bytes = 0;  // the instance buffer's storage (the model's is counted once, in models_)
    };
    struct TileGpu {
        glm::dvec3 origin;
        Mesh terrain, water;
        std::vector<std::pair<ModelKind, Instanced>> objects;
    };

    Mesh make_mesh(const std::vector<PackedVertex>& flat_vertices);
    // An instanced draw of `model` (its vertex buffer) with per-instance data (8 floats each).
    Instanced make_instanced(const Mesh& model, const std::vector<float>& instances);

    GlProgram world_, sky_;
    GlVertexArray empty_vao_;
    std::vector<Mesh> models_;          // by ModelKind, for the instanced kinds
    std::vector<GlBuffer> model_vbos_;  // kept alive for the per-tile VAOs
    std::map<TileKey, std::unique_ptr<TileGpu>> tiles_;
    std::vector<Mesh> cloud_shapes_near_, cloud_shapes_far_;  // by shape
    std::vector<Instanced> sky_near_, sky_far_;
    std::unique_ptr<Mesh> standalone_;
};

} // namespace patchwork::render
