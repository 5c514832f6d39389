// Things placed in the world: instances of the procedural models (src/scene/models.cpp; clouds:
// src/clouds), each owned by exactly one tile, the one whose half-open square holds its anchor
// point (DESIGN.md §2).
#pragma once

#include <glm/vec3.hpp>

#include <cstdint>
#include <vector>

namespace patchwork {

/// Clouds come in this many shapes (a cloud's Instance::variant is in [0, kCloudShapes)), so a
/// renderer can draw every cloud to the horizon as instances of a few meshes (make_cloud).
inline constexpr uint32_t kCloudShapes = 32;

enum class ModelKind : uint8_t { HedgerowTree, RoundTree, Conifer, Sheep, Cloud, Count };

/// Lower-case model name ("hedgerow_tree", "round_tree", "conifer", "sheep", "cloud").
const char* model_name(ModelKind kind);

struct Instance {
    ModelKind kind = ModelKind::RoundTree;
    glm::vec3 position{0.0f};  ///< anchor on the ground, metres relative to the tile origin
    glm::vec3 up{0.0f, 1.0f, 0.0f};  ///< the model's up axis (unit): the surface normal for sheep, +y for trees
    float yaw = 0.0f;          ///< rotation about `up`, radians in [0, 2π)
    float scale = 1.0f;        ///< uniform scale of the model
    uint32_t variant = 0;      ///< clouds: the shape's seed (make_cloud); 0 for the other kinds
};

struct Instances {
    std::vector<Instance> items;  ///< sorted by kind, then in placement order
    uint32_t count(ModelKind kind) const {
        uint32_t n = 0;
        for (const Instance& i : items) n += i.kind == kind;
        return n;
    }
};

} // namespace patchwork
