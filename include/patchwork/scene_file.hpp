// SceneFile: the paper's scene description, as JSON (scene.json): every placed object with its
// model, position, rotation and scale in the export's frame, the models' files, and the sun.
// Built with one add helper per kind, as in the paper; read back for checks and other tools.
#pragma once

#include "patchwork/instances.hpp"

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include <map>
#include <string>
#include <vector>

namespace patchwork {

class SceneFile {
public:
    struct Entity {
        std::string model;        ///< a key of models()
        glm::dvec3 position{0.0}; ///< metres in the export frame, y up
        glm::quat rotation{1, 0, 0, 0};  ///< unit quaternion (w, x, y, z)
        float scale = 1.0f;
    };
    struct Sun {
        glm::vec3 direction{-0.4f, -0.8f, -0.45f};  ///< the way the light travels (unit)
        glm::vec3 color{1.0f, 0.96f, 0.88f};        ///< linear RGB
        float intensity = 3.0f;                     ///< lux, as in KHR_lights_punctual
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
