// SceneFile: the paper's scene description, as JSON (scene.json): every placed object with its
// model, position, rotation and scale in the export's frame, the models' files, and the sun.
// Built with one add helper per kind, as in the paper; read back for checks and other tools.
//
// The file states its own conventions (a "conventions" object: units, axes, the quaternion's
// component order) and follows docs/scene.schema.json (JSON Schema 2020-12). Version 2 writes
// rotations in glTF's order [x, y, z, w]; version 1 wrote [w, x, y, z] and is still read.
#pragma once

#include "patchwork/instances.hpp"

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include <map>
#include <string>
#include <vector>

namespace patchwork {

/// The scene.json format version this code writes.
inline constexpr int kSceneFileVersion = 2;

class SceneFile {
public:
    struct Entity {
        std::string model;        ///< a key of models()
        glm::dvec3 position{0.0}; ///< metres in the export frame, y up
        glm::quat rotation{1, 0, 0, 0};  ///< unit quaternion (glm's constructor order: w, x, y, z)
        float scale = 1.0f;
    };
    struct Sun {
        glm::vec3 direction{-0.4f, -0.8f, -0.45f};  ///< the way the light travels (unit)
        glm::vec3 color{1.0f, 0.96f, 0.88f};        ///< linear RGB
        /// Illuminance in lux, as in KHR_lights_punctual: pi x 683 lx, the sun under which a
        /// white diffuse surface facing it has a radiance of 1 W/(m² sr) (683 lm/W is the
        /// photometric constant the glTF importers use). Under it, in Blender's default view
        /// (glTF import, Filmic, exposure 0), every surface shows about its own colour, which is
        /// the paper's look: checked with tests/blender (3 lx, the old value, rendered black).
        /// A real daylight value (an overcast day); a clear midday sun, ~100,000 lx, clips two
        /// thirds of the frame there. three.js does not divide by 683: set
        /// renderer.toneMappingExposure = 1 / 683 for the same picture.
        float intensity = 2146.0f;
    };

    /// Names a model and the file (relative to scene.json) that holds it.
    void add_model(const std::string& name, const std::string& file) { models_[name] = file; }
    void add_sheep(const glm::dvec3& p, const glm::quat& r, float s) { entities_.push_back({"sheep", p, r, s}); }
    void add_tree(const std::string& model, const glm::dvec3& p, const glm::quat& r, float s) { entities_.push_back({model, p, r, s}); }
    void add_cloud(const std::string& model, const glm::dvec3& p, const glm::quat& r, float s) { entities_.push_back({model, p, r, s}); }
    void set_sun(const Sun& sun) { sun_ = sun; }

    const std::vector<Entity>& entities() const { return entities_; }
    const std::map<std::string, std::string>& models() const { return models_; }
    const Sun& sun() const { return sun_; }

    /// Writes the JSON text.
    void write(std::ostream& out) const;
    /// Parses a scene.json; throws patchwork::Error naming the file and the problem.
    static SceneFile read(const std::string& path);

private:
    std::map<std::string, std::string> models_;
    std::vector<Entity> entities_;
    Sun sun_;
};

/// The rotation of an instance: its model's +y turned onto `up` (shortest arc), after a turn
/// of `yaw` radians about +y.
glm::quat instance_rotation(const Instance& instance);

} // namespace patchwork
